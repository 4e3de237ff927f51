//! `REPORT.md`: every table of a reproduction beside the paper's numbers, the figures inline, and
//! for each experiment what matches and what does not, decided from the numbers themselves.

mod learning;
mod office;
mod paths;
mod protocol;
mod transfer;

use super::evals::figure_path;
use super::plan::Plan;
use super::protocol::Protocol;
use super::results::Claim;
use super::results::Results;
use crate::error::{Result, write_atomic};
use crate::stats::MeanCi;
use office::{baselines, table1, table1_claims};
use protocol::{protocol_summary, protocol_table};
use std::fmt::Write as _;
use std::path::Path;
use transfer::{ablation, table2, wander};

pub(super) fn ci(m: Option<MeanCi>) -> String {
    match m {
        Some(m) if m.n > 1 => format!("{:.0} [{:.0}, {:.0}]", m.mean, m.lo, m.hi),
        Some(m) => format!("{:.0}", m.mean),
        None => "-".into(),
    }
}

pub(super) fn episodes(xs: impl Iterator<Item = Option<u64>>) -> String {
    xs.map(|e| e.map_or_else(|| "never".to_owned(), |e| e.to_string()))
        .collect::<Vec<_>>()
        .join(", ")
}

pub(super) fn mean_of(m: Option<MeanCi>) -> f64 {
    m.map_or(f64::NAN, |m| m.mean)
}

/// The claims a report states, with another block's verdicts beside them when it has them.
pub(super) struct Claims<'a> {
    /// This reproduction's.
    pub mine: &'a [Claim],
    /// The calibration block's, labelled as such, never counted as evidence.
    pub calibration: Option<&'a [Claim]>,
}

impl Claims<'_> {
    /// Writes the claims whose ids start with `prefix`, one line each.
    pub fn write(&self, s: &mut String, prefix: &str) {
        for c in self.mine.iter().filter(|c| c.id.starts_with(prefix)) {
            let beside = self.calibration.map_or_else(String::new, |cal| {
                let v = cal
                    .iter()
                    .find(|x| x.id == c.id)
                    .map_or("not measured", |x| x.verdict.name());
                format!(" (calibration block, not evidence: {v})")
            });
            let _ = writeln!(s, "- {}: **{}**{beside}.", c.text, c.verdict.name());
        }
    }

    /// The table of every claim's verdict on both blocks.
    fn by_block(&self, s: &mut String, mine: &str, cal: &Results) {
        let Some(calibration) = self.calibration else {
            return;
        };
        let _ = writeln!(
            s,
            "## Verdicts by block\n\n| claim | this run: {mine} | calibration block (seeds {}, not evidence) |\n|---|---|---|",
            super::blocks::describe(&cal.settings.seeds)
        );
        for c in self.mine {
            let v = calibration
                .iter()
                .find(|x| x.id == c.id)
                .map_or("not measured", |x| x.verdict.name());
            let _ = writeln!(s, "| `{}` | {} | {v} |", c.id, c.verdict.name());
        }
        let _ = writeln!(s);
    }
}

/// Figures of the cells that are drawn and whose keys start with `prefix`, as Markdown images.
pub(super) fn images(out: &Path, plan: &Plan, prefix: &str) -> String {
    let mut s = String::new();
    for cell in plan
        .evals
        .iter()
        .filter(|c| c.draw && c.key.starts_with(prefix))
    {
        let path = figure_path(out, cell);
        let rel = path
            .strip_prefix(out)
            .unwrap_or(&path)
            .display()
            .to_string();
        let _ = writeln!(
            s,
            "![{}]({rel}) ([PNG]({}))\n",
            cell.key,
            rel.replace(".svg", ".png")
        );
    }
    s
}

/// Other reproductions whose verdicts a report shows beside its own, never as evidence.
#[derive(Clone, Copy)]
pub struct Beside<'a> {
    /// The calibration block with this run's settings.
    pub calibration: Option<&'a super::Calibration>,
    /// The calibration block with one calibrated parameter at another value each.
    pub sensitivity: &'a [super::Calibration],
}

/// Writes `out/REPORT.md` (and the learning-curve figures it shows); `seconds` is this
/// invocation's run time, `command` how to run the reproduction again (the report's first line),
/// `beside` the reproductions whose verdicts are shown beside.
pub fn write(
    r: &Results,
    protocol: &Protocol,
    plan: &Plan,
    out: &Path,
    seconds: f64,
    command: Option<&str>,
    beside: Beside<'_>,
) -> Result<()> {
    let Beside {
        calibration,
        sensitivity,
    } = beside;
    let mut s = String::new();
    let c = &r.settings;
    let claims = Claims {
        mine: &r.claims,
        calibration: calibration.map(|cal| cal.results.claims.as_slice()),
    };
    // Wall-clock seconds each run took, however many invocations it spanned: its timing's, or
    // the summary's in runs of versions that kept the time there.
    let trained_s: f64 = plan
        .trainings
        .iter()
        .filter_map(|t| {
            let dir = t.dir(out);
            if let Ok(Some(timing)) = crate::run::timing::Timing::read(&dir) {
                return Some(timing.wall_time_s);
            }
            let text = std::fs::read_to_string(dir.join(crate::run::config::SUMMARY_FILE)).ok()?;
            serde_json::from_str::<serde_json::Value>(&text).ok()?["wall_time_s"].as_f64()
        })
        .sum();
    let _ = writeln!(
        s,
        "# Reproduction of \"Learning to Behave in Space\", Section 5\n"
    );
    let _ = writeln!(
        s,
        "{}qnav {}: {} training runs and {} evaluations. Each training run took {:.1} minutes \
         on average on its thread, {:.0} thread-minutes in all (the runs' own wall-clock times, over every \
         invocation); this invocation took {:.1} minutes. Everything is deterministic per seed: \
         the same command gives the same `results.json`.\n",
        command.map_or_else(String::new, |c| format!("`{c}`, ")),
        env!("CARGO_PKG_VERSION"),
        plan.trainings.len(),
        plan.evals.len(),
        trained_s / 60.0 / plan.trainings.len().max(1) as f64,
        trained_s / 60.0,
        seconds / 60.0
    );
    let _ = writeln!(
        s,
        "**Training seeds {}** ({} per representation): {}.\n",
        super::blocks::describe(&c.seeds),
        c.seeds.len(),
        r.block.meaning()
    );
    if let Some(cal) = calibration {
        let _ = writeln!(
            s,
            "The calibration block's verdicts come from the reproduction in `{}` (seeds {}, the same settings{}): \
             they are shown beside each claim and in the table below, labelled, and never counted as evidence.\n",
            shown(&cal.dir, out),
            super::blocks::describe(&cal.results.settings.seeds),
            left_out(&c.parts, &cal.results.settings.parts)
        );
        claims.by_block(
            &mut s,
            &format!(
                "{} block (seeds {})",
                r.block.name(),
                super::blocks::describe(&c.seeds)
            ),
            &cal.results,
        );
    }
    sensitivity_table(&mut s, &r.claims, calibration, sensitivity, out);
    if c.quick {
        let _ = writeln!(
            s,
            "**Quick mode**: every experiment with small episode counts, to try the pipeline. None of the figures below is comparable with the paper's.\n"
        );
    }
    let sc = &r.scale;
    let bars = super::claims::Bars::of(protocol)?;
    protocol_summary(&mut s, protocol);
    let _ = writeln!(
        s,
        "## How a claim is decided\n\nEvery claim is a statement about one number per training seed (a colliding share \
         over that seed's evaluation runs, a success share, a count of collisions, an area under the learning curve, \
         ...): the training seed is the unit, and runs of one policy are never counted as independent of each other. \
         A one-sample claim (\"theta > c\") takes the 95 % Student t interval of the mean over the seeds; a claim \
         between two representations (\"mean(A) < k mean(B)\", independent runs: the same seed number is no pair) \
         takes Welch's 95 % interval of mean(A) - k mean(B); a claim of equivalence (\"as fast as\") asks the Welch \
         interval of the difference to lie inside a margin. The claim **holds** when the whole interval is on its \
         side of the bar (inside the margin), **fails** when the whole interval is on the other side (outside), and is \
         **inconclusive** otherwise, or with fewer than 2 seeds. The bars are the protocol's `verdict.` entries, fixed \
         in `docs/preregistration.md` before the confirmation run. Intervals that pool the runs of every seed (Wilson) \
         appear only in columns labelled pooled, never as a verdict.\n"
    );
    if let Some(sets) = &r.table1 {
        let _ = writeln!(s, "## Table 1 and Fig. 5/6: learning in `office`\n");
        for p in super::figures::table1(out, plan)? {
            let rel = p.strip_prefix(out).unwrap_or(&p).display().to_string();
            let _ = writeln!(
                s,
                "![{rel}]({rel}) ([PNG]({}))\n",
                rel.replace(".svg", ".png")
            );
        }
        table1(&mut s, sets);
        let _ = writeln!(s);
        learning::stability(&mut s, sets, bars.instability);
        if let Some(tables) = &r.value_tables {
            learning::value_tables(&mut s, tables);
        }
        table1_claims(&mut s, sets, &claims);
    }
    if let Some(sets) = &r.baselines {
        let _ = writeln!(
            s,
            "## The metric baselines over a sweep of their tilings\n\nThe paper reports the best result of a parameter sweep it does not give for coordinates and color-distance. Table 1's set-ups (8 tilings of 0.5 m and 30 degrees; 8 tilings of 0.5 m over the 7 landmark rays' distances) beside other tilings, and three representations trained from random start poses (tested from the 20 fixed starts):\n"
        );
        baselines(&mut s, sets, &claims);
    }
    if let Some(rows) = &r.table2 {
        let _ = writeln!(
            s,
            "## Table 2 and Fig. 7: other dimensions and angles\n\nTrained {} episodes in `office-transfer`, then greedy in each world.\n",
            sc.transfer_episodes
        );
        let figure = match &r.table2_angles {
            Some(c) => {
                let p = super::figures::table2_angles(out, c, rows, sc.table2_noise_seeds)?;
                Some((c, p.strip_prefix(out).unwrap_or(&p).display().to_string()))
            }
            None => None,
        };
        let curve = figure.as_ref().map(|(c, p)| (*c, p.as_str()));
        table2(&mut s, rows, curve, sc.table2_noise_seeds, &claims);
        s.push_str(&images(out, plan, "table2/"));
    }
    let first = c.seeds.first().copied().unwrap_or_default();
    for (w, fig, id, world) in [
        (&r.fig8, "Fig. 8", "fig8", "`corridors`, the training world"),
        (&r.fig9, "Fig. 9", "fig9", "`unknown`, a world never seen"),
    ] {
        if let Some(w) = w {
            let _ = writeln!(
                s,
                "## {fig}: landmarks off, no goal, in {world}\n\ncolor-GRLPR trained in `corridors`; runs end by collision or after {} basic actions.\n",
                sc.wander_actions
            );
            wander(
                &mut s,
                w,
                id,
                sc.early_episodes,
                sc.corridors_episodes,
                &claims,
            );
            s.push_str(&images(
                out,
                plan,
                &format!("corridors/color-grlpr/seed-{first}/{}", w.world),
            ));
            s.push_str(&images(
                out,
                plan,
                &format!("corridors-early/color-grlpr/seed-{first}/{}", w.world),
            ));
        }
    }
    if let Some(rows) = &r.ablation {
        let _ = writeln!(
            s,
            "## Ablation: only the immediate surroundings (R9..R13)\n\nTrained in `corridors` ({} episodes); landmark-free runs as in Fig. 8.\n",
            sc.corridors_episodes
        );
        learning::ablation_speed(
            &mut s,
            rows,
            &format!(
                "{} consecutive tests with at least {} of 20",
                bars.sustained.tests, bars.sustained.successes
            ),
        );
        ablation(&mut s, rows, &claims);
        s.push_str(&images(
            out,
            plan,
            &format!("corridors/near-grlpr/seed-{first}/"),
        ));
    }
    if r.fig8.is_some() || r.fig9.is_some() || r.ablation.is_some() {
        paths::definitions(&mut s, &plan.measures);
    }
    if let Some(sets) = &r.long {
        let _ = writeln!(
            s,
            "## Sec. 5.1: {} episodes in `office`\n\ncolor-RLPR and color-GRLPR as in Table 1, trained {} episodes; the \
             basic actions of a test are its mean over the 20 starts, taken only at tests where every start reached the \
             goal (a mean over successful runs).\n",
            sc.long_episodes, sc.long_episodes
        );
        let figure = super::figures::long(out, plan)?
            .map(|p| p.strip_prefix(out).unwrap_or(&p).display().to_string());
        learning::long(&mut s, sets, figure.as_deref(), &claims);
    }
    let tables = super::curves::write(out, plan)?;
    learning::curves(&mut s, out, &tables);
    protocol_table(&mut s, protocol);
    let _ = writeln!(
        s,
        "Every number above is in `results.json`; each run's directory under `runs/` has its `curve.csv`, `summary.json` and policies, every run's curve is also in `curves/`, and each evaluation's record is under `evals/`."
    );
    write_atomic(&out.join("REPORT.md"), s.as_bytes())
}

/// What a calibration block left out of this run's experiments, as a clause of the report.
/// A block's directory as the report names it: relative to the report's own directory when it
/// lies inside it, so that the report and its blocks can be moved together (as
/// docs/results/reproduce is, with its blocks/), else as given.
fn shown(dir: &Path, out: &Path) -> String {
    let abs = |p: &Path| std::path::absolute(p).unwrap_or_else(|_| p.to_path_buf());
    match abs(dir).strip_prefix(abs(out)) {
        Ok(inside) if !inside.as_os_str().is_empty() => inside.display().to_string(),
        _ => dir.display().to_string(),
    }
}

fn left_out(mine: &[super::Part], theirs: &[super::Part]) -> String {
    let missing: Vec<&str> = mine
        .iter()
        .filter(|p| !theirs.contains(p))
        .map(|p| p.name())
        .collect();
    if missing.is_empty() {
        String::new()
    } else {
        format!(
            "; it did not run {}, whose claims read \"not measured\" there",
            missing.join(", ")
        )
    }
}

/// The sensitivity table: every claim's verdict on the calibration block with this run's
/// settings and with each variant's (one calibrated parameter at another value), beside this
/// run's; nothing when there are no variants.
fn sensitivity_table(
    s: &mut String,
    mine: &[Claim],
    calibration: Option<&super::Calibration>,
    variants: &[super::Calibration],
    out: &Path,
) {
    if variants.is_empty() {
        return;
    }
    let verdict = |of: &super::Calibration, id: &str| {
        of.results
            .claims
            .iter()
            .find(|x| x.id == id)
            .map_or("not measured", |x| x.verdict.name())
    };
    let _ = writeln!(
        s,
        "## Sensitivity of the calibrated parameters\n\nThe calibration block run again with one of qnav's \
         calibrated parameters at another value (the pre-registration's sensitivity section); like the calibration \
         block, never counted as evidence. Each column's directory:\n"
    );
    for v in variants {
        let _ = writeln!(s, "- `{}`: `{}`", v.variant.join(", "), shown(&v.dir, out));
    }
    let mut head = String::from("\n| claim | this run |");
    let mut rule = String::from("|---|---|");
    if calibration.is_some() {
        head += " calibration block |";
        rule += "---|";
    }
    for v in variants {
        let _ = write!(head, " calibration block, {} |", v.variant.join(", "));
        rule += "---|";
    }
    let _ = writeln!(s, "{head}\n{rule}");
    for c in mine {
        let mut row = format!("| `{}` | {} |", c.id, c.verdict.name());
        if let Some(cal) = calibration {
            let _ = write!(row, " {} |", verdict(cal, &c.id));
        }
        for v in variants {
            let _ = write!(row, " {} |", verdict(v, &c.id));
        }
        let _ = writeln!(s, "{row}");
    }
    let _ = writeln!(s);
}
