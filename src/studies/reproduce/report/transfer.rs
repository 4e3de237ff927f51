//! The transfer sections: Table 2, the landmark-free runs of Fig. 8/9, and the ablation.

use super::{Claims, ci, episodes};
use crate::studies::reproduce::curve::{AngleCurve, SeedShares};
use crate::studies::reproduce::plan::{TABLE2_WORLDS, Which};
use crate::studies::reproduce::results::{AblationRow, Pooled, Table2Row, Wander};
use std::fmt::Write as _;

/// A per-seed share in %, with its t interval over seeds where there are two seeds or more.
fn per_seed_pct(seeds: &[f64], i: Option<crate::stats::Interval>) -> String {
    i.map_or_else(
        || {
            format!(
                "{:.1} %",
                100.0 * seeds.iter().sum::<f64>() / seeds.len().max(1) as f64
            )
        },
        |i| {
            format!(
                "{:.1} % [{:.1}, {:.1}]",
                100.0 * i.estimate,
                100.0 * i.lo,
                100.0 * i.hi
            )
        },
    )
}

fn pooled_cell(p: &Pooled, noise_seeds: u64) -> String {
    let x = SeedShares::of(p, noise_seeds);
    format!(
        "{}; pooled {} ({} collisions)",
        per_seed_pct(&x.success_per_seed, x.success),
        p.success,
        p.collision.k
    )
}

pub(super) fn table2(
    s: &mut String,
    rows: &[Table2Row],
    curve: Option<(&AngleCurve, &str)>,
    noise_seeds: u64,
    claims: &Claims<'_>,
) {
    let _ = write!(s, "| representation | policy |");
    for w in TABLE2_WORLDS {
        let _ = write!(s, " {w} |");
    }
    let _ = writeln!(
        s,
        " paper: dimensions / angles |\n|---|---|---|---|---|---|---|"
    );
    for r in rows {
        let _ = write!(s, "| {} | {} |", r.repr.name(), policy(r.which));
        for (_, p) in &r.worlds {
            let _ = write!(s, " {} |", pooled_cell(p, noise_seeds));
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
        "\nSuccess per training seed (its share over noise seeds x 18 starts), mean with the 95 % t interval over seeds; \
         then pooled over every run of every seed with the 95 % Wilson interval (descriptive, never a verdict). \
         `office-transfer-skewed` (junctions of 63-71 degrees) and `office-transfer-skewed-mild` (76-80) are \
         descriptive rows: their angles vary across the world, so they judge no claim; the claims are judged on the \
         angle family below.\n"
    );
    if let Some((c, figure)) = curve {
        angle_family(s, c, figure);
    }
    claims.write(s, "table2.");
    let _ = writeln!(
        s,
        "\nThe paper's \"deformed corridor angles\" are not given in numbers; its figures (color-RLPR 88 %, color-GRLPR \
         98 %) are drawn across the curve as bands, with Wilson intervals for `table2.paper_runs` runs. color-RLPR is tabular: where a modified world shows it an observation never seen \
         in training, every action is worth 0 and a random tie decides (`qnav inspect` counts those decisions); GRLPR \
         shares what it learnt across landmarks and has no such gaps.\n"
    );
}

fn policy(w: Which) -> &'static str {
    if w == Which::Best {
        "best test's"
    } else {
        "last test's"
    }
}

/// The curve over the angle family: the figure, then one table per policy.
fn angle_family(s: &mut String, c: &AngleCurve, figure: &str) {
    let _ = writeln!(
        s,
        "### Over the junction angle\n\nThe paper gives no angle for its deformed world, so Table 2 is measured over a \
         family of worlds generated from `office-transfer` (`office-transfer-angle-DEG`: the shear x' = x + cot(DEG) y, \
         so that its corridors along y meet those along x at DEG degrees). The claims are judged at **{} degrees**, an \
         angle fixed in `docs/preregistration.md` (2026-12-23) before any run of the family; the whole curve is shown. \
         The 90-degree world is `office-transfer` itself, evaluated with noise of its own.\n\n\
         ![{figure}]({figure}) ([PNG]({}))\n",
        c.judged_deg,
        figure.replace(".svg", ".png")
    );
    let names: Vec<&str> = c
        .rows
        .iter()
        .filter(|r| r.which == Which::Best)
        .map(|r| r.repr.name())
        .collect();
    for which in [Which::Best, Which::Last] {
        let _ = write!(
            s,
            "The {} policies, per training seed (mean, 95 % t interval) and pooled (Wilson, descriptive):\n\n\
             | junction angle | narrowest corridor |",
            policy(which)
        );
        for n in &names {
            let _ = write!(
                s,
                " {n}: success per seed | {n}: colliding per seed | {n}: pooled success |"
            );
        }
        let _ = writeln!(s, "\n|---|---|{}", "---|---|---|".repeat(names.len()));
        for w in &c.worlds {
            let mark = if w.angle_deg == c.judged_deg {
                " (judged)"
            } else {
                ""
            };
            let _ = write!(
                s,
                "| {}{mark} | {} |",
                w.angle_deg,
                w.narrowest_corridor_m
                    .map_or_else(|| "-".into(), |m| format!("{m:.3} m"))
            );
            for r in c.rows.iter().filter(|r| r.which == which) {
                match r.points.iter().find(|p| p.angle_deg == w.angle_deg) {
                    Some(p) => {
                        let _ = write!(
                            s,
                            " {} | {} | {} |",
                            per_seed_pct(&p.seeds.success_per_seed, p.seeds.success),
                            per_seed_pct(&p.seeds.colliding_per_seed, p.seeds.colliding),
                            p.pooled.success
                        );
                    }
                    None => {
                        let _ = write!(s, " - | - | - |");
                    }
                }
            }
            let _ = writeln!(s);
        }
        let _ = writeln!(s);
    }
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

pub(super) fn wander(
    s: &mut String,
    w: &Wander,
    fig: &str,
    early_episodes: u64,
    episodes: u64,
    claims: &Claims<'_>,
) {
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
    let _ = writeln!(s);
    super::paths::table(
        s,
        &[
            (format!("{episodes} episodes, best test's"), &w.paths),
            (format!("{episodes} episodes, last test's"), &w.paths_last),
        ],
    );
    claims.write(s, &format!("{fig}."));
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
    if w.world != "corridors" {
        let _ = writeln!(
            s,
            "- After {early_episodes} episodes, collisions from {:.1} of {} starts on average (the paper gives \
             this for its training world only).",
            crate::studies::reproduce::claims::early_per_cell(&w.early),
            w.early.runs_per_cell
        );
    }
    let _ = writeln!(s);
}

pub(super) fn ablation(s: &mut String, rows: &[AblationRow], claims: &Claims<'_>) {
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
    let _ = writeln!(s);
    // World by world, so that each near- row stands beside its color- one.
    let worlds = rows.first().map_or(0, |r| r.landmark_free.len());
    let rows: Vec<(String, &crate::studies::reproduce::paths::Paths)> = (0..worlds)
        .flat_map(|i| {
            (rows.iter()).filter_map(move |r| {
                let p = r.landmark_free.get(i)?;
                Some((format!("{}, best test's", r.repr.name()), p))
            })
        })
        .collect();
    super::paths::table(s, &rows);
    claims.write(s, "ablation.");
    let _ = writeln!(s);
    let _ = writeln!(
        s,
        "near-rlpr is tabular: with landmarks off every key is new to it, so its landmark-free runs show the tie-breaking, \
         not what it learnt. near-grlpr is the generalising form the paper's argument needs: GRLPR's colour tiling with only \
         the bits of R9..R13.\n"
    );
}
