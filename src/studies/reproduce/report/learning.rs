//! The report's tables of learning-curve and value-table measures: Fig. 5's stability classes,
//! color-RLPR's value tables, the ablation's learning speed, Sec. 5.1's long runs, and where the
//! per-seed curves are.

use super::{Claims, episodes};
use crate::studies::reproduce::curves::CurveTable;
use crate::studies::reproduce::learning::{SUCCESSFUL_SHARE, Stability};
use crate::studies::reproduce::results::{AblationRow, RunSet, ValueTable};
use std::fmt::Write as _;
use std::path::Path;

fn numbers(xs: impl Iterator<Item = Option<f64>>, digits: usize) -> String {
    xs.map(|x| x.map_or_else(|| "-".to_owned(), |x| format!("{x:.digits$}")))
        .collect::<Vec<_>>()
        .join(", ")
}

/// Fig. 5's classes per seed of every representation, against the instability bar `bar`.
pub(super) fn stability(s: &mut String, sets: &[RunSet], bar: f64) {
    let _ = writeln!(
        s,
        "Fig. 5's classes per seed: **extremely unstable** when the mean absolute change of successes between consecutive \
         tests after episode 2,000 is above {bar}; **stable, but unsuccessful** when it is at most {bar} and the mean of the \
         last 10 tests is below {:.0} % of the starts (19 of 20); stable and successful otherwise.\n",
        100.0 * SUCCESSFUL_SHARE
    );
    let _ = write!(s, "| representation |");
    for c in Stability::ALL {
        let _ = write!(s, " {} |", c.name());
    }
    let _ = writeln!(
        s,
        " instability per seed | mean of the last 10 tests per seed |\n|---|---|---|---|---|---|---|"
    );
    for set in sets {
        let _ = write!(s, "| {} |", set.name);
        for c in Stability::ALL {
            let n = (set.runs.iter())
                .filter(|r| Stability::of(r.instability, r.plateau, r.test_starts, bar) == c)
                .count();
            let _ = write!(s, " {n} |");
        }
        let _ = writeln!(
            s,
            " {} | {} |",
            numbers(set.runs.iter().map(|r| r.instability), 2),
            numbers(set.runs.iter().map(|r| Some(r.plateau)), 1)
        );
    }
    let _ = writeln!(s);
}

/// color-RLPR's value tables after Table 1's episodes, one row per seed.
pub(super) fn value_tables(s: &mut String, tables: &[ValueTable]) {
    let _ = writeln!(
        s,
        "color-RLPR's value tables (Sec. 4.2), from each run's last policy: the table holds a row of action values per \
         distinct state met in training (terminal states included); a pair's value moves from 0 only when its action was \
         taken in the state and an update reached it, so the pairs updated are a lower bound on the pairs taken and the \
         states x actions an upper bound (the policy file does not record which pairs were taken).\n\n\
         | seed | episodes | distinct states | actions | pairs updated | states x actions |\n|---|---|---|---|---|---|"
    );
    for t in tables {
        let p = &t.pairs;
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} | {} |",
            t.seed,
            t.episodes,
            p.states,
            p.actions,
            p.updated,
            p.table()
        );
    }
    let _ = writeln!(s);
}

/// The ablation's learning speed per seed.
pub(super) fn ablation_speed(s: &mut String, rows: &[AblationRow], sustained: &str) {
    let _ = writeln!(
        s,
        "| representation | first 20/20, per seed | first of {sustained}, per seed | mean test successes over the first 2,000 \
         episodes, per seed |\n|---|---|---|---|"
    );
    for r in rows {
        let runs = &r.training.runs;
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} |",
            r.repr.name(),
            episodes(runs.iter().map(|x| x.first_full_success)),
            episodes(runs.iter().map(|x| x.sustained_since)),
            numbers(runs.iter().map(|x| Some(x.early_auc)), 1)
        );
    }
    let _ = writeln!(s);
}

/// Sec. 5.1's long runs: the table, the figure and the claims.
pub(super) fn long(s: &mut String, sets: &[RunSet], figure: Option<&str>, claims: &Claims<'_>) {
    let _ = writeln!(
        s,
        "| representation | first 20/20, per seed | tests at 20/20, per seed | slope of basic actions against ln(episode), per seed |\n|---|---|---|---|"
    );
    for set in sets {
        let slope = |r: &crate::studies::reproduce::results::RunFigures| r.actions_slope;
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} |",
            set.name,
            episodes(set.runs.iter().map(|r| r.first_full_success)),
            set.runs
                .iter()
                .map(|r| slope(r).map_or(0, |x| x.tests).to_string())
                .collect::<Vec<_>>()
                .join(", "),
            numbers(
                set.runs
                    .iter()
                    .map(|r| slope(r).and_then(|x| x.per_ln_episode)),
                1
            )
        );
    }
    let _ = writeln!(s);
    if let Some(rel) = figure {
        let _ = writeln!(
            s,
            "![{rel}]({rel}) ([PNG]({}))\n",
            rel.replace(".svg", ".png")
        );
    }
    claims.write(s, "long.");
    let _ = writeln!(s);
}

/// Where every run's learning curve is.
pub(super) fn curves(s: &mut String, out: &Path, tables: &[CurveTable]) {
    let _ = writeln!(
        s,
        "## Per-seed learning curves\n\nEvery training run's `curve.csv`, one file per experiment: each row is one test, \
         with the run's key and seed beside the columns of `curve.csv` (`{}`), runs in the plan's order.\n",
        crate::studies::reproduce::curves::header()
    );
    for t in tables {
        let rel = t
            .path
            .strip_prefix(out)
            .unwrap_or(&t.path)
            .display()
            .to_string();
        let _ = writeln!(
            s,
            "- [`{rel}`]({rel}): {}, {} runs, {} tests",
            t.experiment, t.runs, t.rows
        );
    }
    let _ = writeln!(s);
}
