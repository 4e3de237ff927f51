//! The transfer sections: Table 2, the landmark-free runs of Fig. 8/9, and the ablation.

use super::{ci, episodes, holds};
use crate::repr::ReprKind;
use crate::studies::reproduce::plan::{TABLE2_WORLDS, Which};
use crate::studies::reproduce::results::{AblationRow, Pooled, Table2Row, Wander};
use std::fmt::Write as _;

fn pooled_cell(p: &Pooled) -> String {
    format!("{} ({} collisions)", p.success, p.collision.k)
}

pub(super) fn table2(s: &mut String, rows: &[Table2Row]) {
    let _ = write!(s, "| representation | policy |");
    for w in TABLE2_WORLDS {
        let _ = write!(s, " {w} |");
    }
    let _ = writeln!(
        s,
        " paper: dimensions / angles |\n|---|---|---|---|---|---|---|"
    );
    for r in rows {
        let _ = write!(
            s,
            "| {} | {} |",
            r.repr.name(),
            if r.which == Which::Best {
                "best test's"
            } else {
                "last test's"
            }
        );
        for (_, p) in &r.worlds {
            let _ = write!(s, " {} |", pooled_cell(p));
        }
        let _ = writeln!(
            s,
            " {} |",
            r.paper
                .map_or_else(|| "-".into(), |(a, b)| format!("{a:.0} % / {b:.0} %"))
        );
    }
    let _ = writeln!(
        s,
        "\nSuccess over every run (training seeds x noise seeds x 18 starts), with the 95 % Wilson interval.\n"
    );
    for r in rows.iter().filter(|r| r.which == Which::Best) {
        let Some((dims, angles)) = r.paper else {
            continue;
        };
        let rate = |w: &str| {
            r.worlds
                .iter()
                .find(|x| x.0 == w)
                .map_or(f64::NAN, |x| 100.0 * x.1.success.rate)
        };
        let (sq, sk) = (
            rate("office-transfer-squeezed"),
            rate("office-transfer-skewed"),
        );
        let _ = writeln!(
            s,
            "- {}: {sq:.1} % with other dimensions (paper {dims:.0} %): {}; {sk:.1} % at the sharpest angles (paper {angles:.0} %): {}.",
            r.repr.name(),
            holds(sq >= dims - 2.0),
            holds(sk >= angles - 2.0)
        );
    }
    let _ = writeln!(
        s,
        "\nThe paper's \"deformed corridor angles\" are not given in numbers. `office-transfer-skewed` has junctions of \
         63-71 degrees, `office-transfer-skewed-mild` 76-80; the paper's color-RLPR figure (88 %) lies between them. \
         color-RLPR is tabular: where a modified world shows it an observation never seen in training, every action is \
         worth 0 and a random tie decides (`qnav inspect` counts those decisions); GRLPR shares what it learnt across \
         landmarks and has no such gaps.\n"
    );
}

fn wander_row(s: &mut String, label: &str, p: &Pooled) {
    let _ = writeln!(
        s,
        "| {label} | {} of {} ({:.1} %) | {} | {:.0} % | {:.0} % | {:.3} |",
        p.collision.k,
        p.collision.n,
        100.0 * p.collision.rate,
        p.collisions_per_cell
            .iter()
            .map(u64::to_string)
            .collect::<Vec<_>>()
            .join(", "),
        100.0 * p.explored_per_run,
        100.0 * p.explored_per_cell,
        p.metres_per_basic_action
    );
}

pub(super) fn wander(s: &mut String, w: &Wander, early_episodes: u64, episodes: u64) {
    let _ = writeln!(
        s,
        "| policy | runs that collide | colliding starts of {} per training seed x noise seed | explored per run | explored by all runs of a cell | metres per basic action |\n|---|---|---|---|---|---|",
        w.trained.runs_per_cell
    );
    wander_row(s, &format!("{episodes} episodes, best test's"), &w.trained);
    wander_row(s, &format!("{episodes} episodes, last test's"), &w.last);
    wander_row(
        s,
        &format!("{early_episodes} episodes, last test's"),
        &w.early,
    );
    let _ = writeln!(
        s,
        "\n- Collision-free after {episodes} episodes (the paper: 0 of 20; the bar here: at most 1 of {} in every training \
         seed and noise seed): {}.",
        w.trained.runs_per_cell,
        holds(w.at_most_one_per_cell)
    );
    // Not a claim of the paper: which of the two policies fails the bar, if one does.
    let cells = |p: &Pooled| p.collisions_per_cell.iter().filter(|c| **c > 1).count();
    let _ = writeln!(
        s,
        "- Cells above 1 of {}: {} of {} with the best test's policy, {} with the last test's.",
        w.trained.runs_per_cell,
        cells(&w.trained),
        w.trained.collisions_per_cell.len(),
        cells(&w.last)
    );
    let per_cell = w.early.collision.k as f64 / w.early.collisions_per_cell.len().max(1) as f64;
    if w.world == "corridors" {
        let _ = writeln!(
            s,
            "- After {early_episodes} episodes, collisions from {per_cell:.1} of {} starts on average (the paper: 2 of \
             20; the bar here: within 2 of it): {}.\n",
            w.early.runs_per_cell,
            holds(per_cell <= 4.0)
        );
    } else {
        let _ = writeln!(
            s,
            "- After {early_episodes} episodes, collisions from {per_cell:.1} of {} starts on average (the paper gives \
             this for its training world only).\n",
            w.early.runs_per_cell
        );
    }
}

pub(super) fn ablation(s: &mut String, rows: &[AblationRow]) {
    let _ = writeln!(
        s,
        "| representation | first 20/20 in the goal task, per seed | training collisions, mean | landmarks off: runs that collide | explored per run | metres per basic action |\n|---|---|---|---|---|---|"
    );
    for r in rows {
        let p = &r.landmarks_off;
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} of {} | {:.0} % | {:.3} |",
            r.repr.name(),
            episodes(r.training.runs.iter().map(|x| x.first_full_success)),
            ci(r.training.train_collisions),
            p.collision.k,
            p.collision.n,
            100.0 * p.explored_per_run,
            p.metres_per_basic_action
        );
    }
    let get = |k: ReprKind| rows.iter().find(|r| r.repr == k);
    // Seeds that never reach 20/20 count as the run's length: a lower bound on their episode.
    let first = |r: &AblationRow| {
        let xs: Vec<f64> = r
            .training
            .runs
            .iter()
            .map(|x| x.first_full_success.unwrap_or(r.training_episodes) as f64)
            .collect();
        xs.iter().sum::<f64>() / xs.len().max(1) as f64
    };
    if let (Some(ng), Some(g)) = (get(ReprKind::NearGrlpr), get(ReprKind::ColorGrlpr)) {
        let _ = writeln!(
            s,
            "\n- With only the immediate surroundings the goal task is learnt faster (mean first 20/20 {:.0} against \
             color-GRLPR's {:.0}, a seed that never reached it counted at the run's end): {}.",
            first(ng),
            first(g),
            holds(first(ng) < first(g))
        );
        let worse = ng.landmarks_off.collision.rate > g.landmarks_off.collision.rate
            || ng.landmarks_off.explored_per_run < g.landmarks_off.explored_per_run;
        let _ = writeln!(
            s,
            "- Without landmarks the near-only policy fails where full GRLPR does not (more collisions, or less of the world \
             explored: {:.0} % against {:.0} %): {}.\n",
            100.0 * ng.landmarks_off.explored_per_run,
            100.0 * g.landmarks_off.explored_per_run,
            holds(worse)
        );
    }
    let _ = writeln!(
        s,
        "near-rlpr is tabular: with landmarks off every key is new to it, so its landmark-free runs show the tie-breaking, \
         not what it learnt. near-grlpr is the generalising form the paper's argument needs: GRLPR's colour tiling with only \
         the bits of R9..R13.\n"
    );
}
