//! `REPORT.md`: every table of a reproduction beside the paper's numbers, the figures inline, and
//! for each experiment what matches and what does not, decided from the numbers themselves.

mod office;
mod transfer;

use super::evals::figure_path;
use super::plan::Plan;
use super::results::Results;
use crate::error::{Result, write_atomic};
use crate::stats::MeanCi;
use office::{baselines, table1, table1_claims};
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

pub(super) fn holds(b: bool) -> &'static str {
    if b { "holds" } else { "does not hold" }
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

/// Writes `out/REPORT.md` (and the learning-curve figures it shows); `seconds` is this
/// invocation's run time, `command` how to run the reproduction again (the report's first line).
pub fn write(
    r: &Results,
    plan: &Plan,
    out: &Path,
    seconds: f64,
    command: Option<&str>,
) -> Result<()> {
    let mut s = String::new();
    let c = &r.settings;
    // Wall-clock seconds each run took, however many invocations it spanned (its summary's).
    let trained_s: f64 = plan
        .trainings
        .iter()
        .filter_map(|t| {
            let text =
                std::fs::read_to_string(t.dir(out).join(crate::run::config::SUMMARY_FILE)).ok()?;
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
    if c.quick {
        let _ = writeln!(
            s,
            "**Quick mode**: every experiment with small episode counts, to try the pipeline. None of the figures below is comparable with the paper's.\n"
        );
    }
    let sc = &r.scale;
    let _ = writeln!(
        s,
        "## What the paper does not state (qnav's choices)\n\n\
         The paper gives the episode counts (15,000 in `office`, 40,000 for transfer, 200 for the early test; this run: \
         {}, {} and {}), the 20 starts, the learning parameters and the representations. Everything else is qnav's: the worlds' dimensions and the \
         landmark angles, the robot (`diffbot`) and its action sizes, the depth of the immediate surroundings (1 robot \
         size), GRLPR's tile offsets (Sutton's) and N (from the training world), random tie-breaking, the episode and \
         repeat caps, the action noise of the `paper` dynamics, a test every {} episodes with fresh noise, {} noise seeds \
         per Table 2 cell and {} per goal-free run of {} basic actions, and {} seeds for the baseline sweep and the \
         ablation.\n",
        sc.office_episodes,
        sc.transfer_episodes,
        sc.early_episodes,
        sc.test_every,
        sc.table2_noise_seeds,
        sc.wander_noise_seeds,
        sc.wander_actions,
        c.seeds.min(sc.sweep_seeds)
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
        table1_claims(&mut s, sets);
    }
    if let Some(sets) = &r.baselines {
        let _ = writeln!(
            s,
            "## The metric baselines over a sweep of their tilings\n\nThe paper reports the best result of a parameter sweep it does not give for coordinates and color-distance. Table 1's set-ups (8 tilings of 0.5 m and 30 degrees; 8 tilings of 0.5 m over the 7 landmark rays' distances) beside other tilings, and three representations trained from random start poses (tested from the 20 fixed starts):\n"
        );
        baselines(&mut s, sets);
    }
    if let Some(rows) = &r.table2 {
        let _ = writeln!(
            s,
            "## Table 2 and Fig. 7: other dimensions and angles\n\nTrained {} episodes in `office-transfer`, then greedy in each world.\n",
            sc.transfer_episodes
        );
        table2(&mut s, rows);
        s.push_str(&images(out, plan, "table2/"));
    }
    for (w, fig, world) in [
        (&r.fig8, "Fig. 8", "`corridors`, the training world"),
        (&r.fig9, "Fig. 9", "`unknown`, a world never seen"),
    ] {
        if let Some(w) = w {
            let _ = writeln!(
                s,
                "## {fig}: landmarks off, no goal, in {world}\n\ncolor-GRLPR trained in `corridors`; runs end by collision or after {} basic actions.\n",
                sc.wander_actions
            );
            wander(&mut s, w, sc.early_episodes, sc.transfer_episodes);
            s.push_str(&images(
                out,
                plan,
                &format!("corridors/color-grlpr/seed-0/{}", w.world),
            ));
            s.push_str(&images(
                out,
                plan,
                &format!("corridors-early/color-grlpr/seed-0/{}", w.world),
            ));
        }
    }
    if let Some(rows) = &r.ablation {
        let _ = writeln!(
            s,
            "## Ablation: only the immediate surroundings (R9..R13)\n\nTrained in `corridors` ({} episodes); landmark-free runs as in Fig. 8.\n",
            sc.transfer_episodes
        );
        ablation(&mut s, rows);
        s.push_str(&images(out, plan, "corridors/near-grlpr/seed-0/"));
    }
    let _ = writeln!(
        s,
        "Every number above is in `results.json`; each run's directory under `runs/` has its `curve.csv`, `summary.json` and policies, and each evaluation's record is under `evals/`."
    );
    write_atomic(&out.join("REPORT.md"), s.as_bytes())
}
