//! The paper's claims, each decided from a reproduction's results with the training seed as the
//! unit (`docs/preregistration.md`): one number per training seed, a 95 % Student t interval of
//! its mean against the claim's bar, or Welch's interval of a difference between two
//! representations, or an equivalence margin; holds, fails or inconclusive. Each claim is one
//! line of REPORT.md, kept in `results.json` so that another block's reproduction (the
//! calibration block beside the confirmation one) can be shown claim by claim.

use super::curve::{AngleCurve, SeedShares};
use super::learning::{PairCount, SUCCESSFUL_SHARE, Stability, censored};
use super::paths::{Paths, SeedPaths};
use super::plan::Which;
use super::pooled::seed_shares;
use super::protocol::Protocol;
pub use super::results::Claim;
use super::results::{AblationRow, Pooled, RunFigures, RunSet, Table2Row, ValueTable, Wander};
use crate::error::Result;
use crate::repr::ReprKind;
use crate::stats::{Interval, Side, Verdict, t_interval, welch};

fn claim(id: impl Into<String>, text: impl Into<String>, verdict: Verdict) -> Claim {
    Claim {
        id: id.into(),
        text: text.into(),
        verdict,
    }
}

/// The interval as a report states it, or why there is none.
pub(super) fn show(i: Option<Interval>, digits: usize) -> String {
    i.map_or_else(
        || "no interval (fewer than 2 seeds)".to_owned(),
        |i| format!("{i:.digits$}"),
    )
}

pub(super) fn verdict(i: Option<Interval>, f: impl FnOnce(&Interval) -> Verdict) -> Verdict {
    i.as_ref().map_or(Verdict::Inconclusive, f)
}

/// A two-representation claim: Welch's interval of mean(a) - k mean(b) (`samples` is (a, b, k),
/// one number per training seed each) against 0 on `side`; `text` states it around the
/// interval as shown with `digits`.
pub(super) fn welch_claim(
    id: String,
    text: impl FnOnce(&str) -> String,
    samples: (&[f64], &[f64], f64),
    digits: usize,
    side: Side,
) -> Claim {
    let (a, b, k) = samples;
    let i = welch(a, b, k);
    claim(
        id,
        text(&show(i, digits)),
        verdict(i, |i| i.against(0.0, side)),
    )
}

/// The bars of the pre-registration, from the protocol's `verdict.` entries.
pub struct Bars {
    state_action_pairs: f64,
    state_action_factor: f64,
    pub(super) sustained: super::learning::Sustained,
    pub(super) collision_free: f64,
    /// Fig. 8/9's corridor coverage: the interval's lower end at or above it.
    pub(super) coverage: f64,
    /// Wall following: the nearer wall closer than this share of the corridor width ...
    pub(super) wall_width_frac: f64,
    /// ... in more than this share of basic actions.
    pub(super) wall_follow: f64,
    early_starts: (f64, f64),
    training_factor: f64,
    test_factor: f64,
    stable_share: f64,
    pub(super) instability: f64,
    auc_margin: f64,
    table2_success: f64,
    rlpr_collisions: f64,
    grlpr_collisions: f64,
}

impl Bars {
    /// The bars of `p`.
    pub fn of(p: &Protocol) -> Result<Self> {
        let x = |k: &str| p.number(&[], &format!("verdict.{k}"));
        Ok(Self {
            state_action_pairs: x("state_action_pairs")?,
            state_action_factor: x("state_action_factor")?,
            sustained: super::learning::Sustained::of(p)?,
            collision_free: x("collision_free_share")?,
            coverage: x("coverage_share")?,
            wall_width_frac: x("wall_follow_width_frac")?,
            wall_follow: x("wall_follow_share")?,
            early_starts: (
                x("early_colliding_starts_min")?,
                x("early_colliding_starts_max")?,
            ),
            training_factor: x("training_factor")?,
            test_factor: x("test_factor")?,
            stable_share: x("stable_share")?,
            instability: x("instability")?,
            auc_margin: x("auc_margin")?,
            table2_success: x("table2_success")?,
            rlpr_collisions: x("table2_rlpr_collision_share")?,
            grlpr_collisions: x("table2_grlpr_collision_share")?,
        })
    }
}

fn find(sets: &[RunSet], k: ReprKind) -> Option<&RunSet> {
    sets.iter().find(|x| x.name == k.name())
}

fn per_seed(sets: &[RunSet], k: ReprKind, f: fn(&RunFigures) -> f64) -> Vec<f64> {
    find(sets, k).map_or_else(Vec::new, |x| x.runs.iter().map(f).collect())
}

fn train(r: &RunFigures) -> f64 {
    r.train_collisions as f64
}

fn test(r: &RunFigures) -> f64 {
    r.test_collisions as f64
}

/// Table 1 and Fig. 5/6.
pub fn table1(sets: &[RunSet], b: &Bars) -> Vec<Claim> {
    use ReprKind::*;
    let mut v = Vec::new();
    let shares = per_seed(sets, ColorRlpr, |r| r.full_share_after_first.unwrap_or(0.0));
    let i = t_interval(&shares);
    v.push(claim(
        "table1.rlpr-stable",
        format!(
            "color-RLPR reaches the goal and keeps a stable success rate: share of tests at 20/20 after the first \
             20/20 per seed (0 for a seed that never reached it) {}, bar > {}",
            show(i, 2),
            b.stable_share
        ),
        verdict(i, |i| i.against(b.stable_share, Side::Above)),
    ));
    for (what, f, factor, label) in [
        (
            "training",
            train as fn(&RunFigures) -> f64,
            b.training_factor,
            "more than 10 % less",
        ),
        ("test", test, b.test_factor, "about 50 % less"),
    ] {
        for k in [Coordinates, ColorDistance] {
            v.push(welch_claim(
                format!("table1.rlpr-below-{}-{what}", k.name()),
                |i| {
                    format!(
                        "color-RLPR collides {label} than {} in {what}: mean(color-RLPR) - {factor} mean({}) = {i} \
                         collisions per seed (Welch), bar < 0",
                        k.name(),
                        k.name(),
                    )
                },
                (&per_seed(sets, ColorRlpr, f), &per_seed(sets, k, f), factor),
                0,
                Side::Below,
            ));
        }
        v.push(welch_claim(
            format!("table1.grlpr-below-rlpr-{what}"),
            |i| {
                format!(
                    "color-GRLPR collides less than color-RLPR in {what}: mean difference {i} collisions per seed \
                     (Welch), bar < 0"
                )
            },
            (
                &per_seed(sets, ColorGrlpr, f),
                &per_seed(sets, ColorRlpr, f),
                1.0,
            ),
            0,
            Side::Below,
        ));
        let only = per_seed(sets, ColorOnly, f);
        let others = [Coordinates, ColorDistance, ColorRlpr, ColorGrlpr];
        let parts: Vec<(ReprKind, Option<Interval>)> = others
            .iter()
            .map(|&k| (k, welch(&per_seed(sets, k, f), &only, 1.0)))
            .collect();
        v.push(claim(
            format!("table1.color-only-most-{what}"),
            format!(
                "color-only collides most in {what}: mean(other) - mean(color-only) per seed (Welch), each < 0: {}",
                parts
                    .iter()
                    .map(|(k, i)| format!("{} {}", k.name(), show(*i, 0)))
                    .collect::<Vec<_>>()
                    .join("; ")
            ),
            Verdict::all(
                parts
                    .iter()
                    .map(|(_, i)| verdict(*i, |i| i.against(0.0, Side::Below))),
            ),
        ));
    }
    for (k, figure) in [
        (Coordinates, "Fig. 5: \"extremely unstable\""),
        (ColorOnly, "Fig. 6: \"comparably unstable\""),
    ] {
        // A seed with fewer than two tests after episode 2,000 has no instability: left out.
        let inst: Vec<f64> = find(sets, k).map_or_else(Vec::new, |x| {
            x.runs.iter().filter_map(|r| r.instability).collect()
        });
        let i = t_interval(&inst);
        v.push(claim(
            format!("table1.{}-unstable", k.name()),
            format!(
                "{} is unstable ({figure}): mean absolute change of successes between consecutive tests after episode \
                 2,000, per seed, {}, bar > {}",
                k.name(),
                show(i, 2),
                b.instability
            ),
            verdict(i, |i| i.against(b.instability, Side::Above)),
        ));
    }
    let auc = |r: &RunFigures| r.early_auc;
    for (a, other, id) in [
        (ColorGrlpr, ColorRlpr, "grlpr-faster-than-rlpr"),
        (ColorGrlpr, ColorOnly, "grlpr-faster-than-color-only"),
        (ColorOnly, ColorRlpr, "color-only-faster-than-rlpr"),
    ] {
        v.push(welch_claim(
            format!("table1.{id}-early"),
            |i| {
                format!(
                    "Fig. 6: {} learns faster than {} in the beginning: mean test successes over the first 2,000 \
                     episodes, difference {i} (Welch), bar > 0",
                    a.name(),
                    other.name(),
                )
            },
            (&per_seed(sets, a, auc), &per_seed(sets, other, auc), 1.0),
            2,
            Side::Above,
        ));
    }
    let i = welch(
        &per_seed(sets, ColorOnly, auc),
        &per_seed(sets, Coordinates, auc),
        1.0,
    );
    v.push(claim(
        "table1.color-only-as-fast-as-coordinates-early",
        format!(
            "Fig. 6: color-only learns as fast as coordinates in the beginning: difference of mean test successes over \
             the first 2,000 episodes {} (Welch), within +-{}",
            show(i, 2),
            b.auc_margin
        ),
        verdict(i, |i| i.within(-b.auc_margin, b.auc_margin)),
    ));
    v
}

/// The metric baselines' sweep: the paper's ranking against their best set-up.
pub fn baselines(sets: &[RunSet]) -> Vec<Claim> {
    let mut v = Vec::new();
    let fixed = |k: ReprKind| {
        sets.iter()
            .filter(move |x| x.repr == k && !x.name.ends_with("random-starts"))
    };
    let runs = |name: &str| {
        sets.iter()
            .find(|x| x.name == name)
            .map_or_else(Vec::new, |x| x.runs.iter().map(train).collect::<Vec<_>>())
    };
    let rlpr = runs(ReprKind::ColorRlpr.name());
    for k in [ReprKind::Coordinates, ReprKind::ColorDistance] {
        let mean = |x: &RunSet| x.train_collisions.map_or(f64::NAN, |m| m.mean);
        let Some(best) = fixed(k).min_by(|a, b| mean(a).total_cmp(&mean(b))) else {
            continue;
        };
        v.push(welch_claim(
            format!("baselines.rlpr-below-best-{}", k.name()),
            |i| {
                format!(
                    "color-RLPR collides less in training than {}'s best set-up with fixed starts ({}, chosen by its \
                     mean, which favours it): difference {i} collisions per seed (Welch), bar < 0",
                    k.name(),
                    best.name,
                )
            },
            (&rlpr, &runs(&best.name), 1.0),
            0,
            Side::Below,
        ));
    }
    let rr = runs("color-rlpr-random-starts");
    let parts: Vec<(&str, Option<Interval>)> =
        ["coordinates-random-starts", "color-distance-random-starts"]
            .into_iter()
            .map(|n| (n, welch(&rr, &runs(n), 1.0)))
            .collect();
    v.push(claim(
        "baselines.rlpr-below-both-random-starts",
        format!(
            "From random start poses color-RLPR collides less in training than both metric baselines: {} (Welch, each < 0)",
            parts
                .iter()
                .map(|(n, i)| format!("against {n} {}", show(*i, 0)))
                .collect::<Vec<_>>()
                .join("; ")
        ),
        Verdict::all(parts.iter().map(|(_, i)| verdict(*i, |i| i.against(0.0, Side::Below)))),
    ));
    v
}

/// The per-seed shares Table 2's claims are judged on, of the best test's policies: in the
/// squeezed world and in the family's world at the pre-registered angle.
pub struct Table2Shares<'a> {
    /// The squeezed world's name.
    pub squeezed: &'a str,
    /// The judging angle, degrees.
    pub angle_deg: f64,
    /// color-RLPR's: squeezed, then at the angle.
    pub rlpr: [&'a SeedShares; 2],
    /// color-GRLPR's: squeezed, then at the angle.
    pub grlpr: [&'a SeedShares; 2],
}

/// Table 2's claims from the results: the squeezed world's cells and the angle family's curve
/// at its judging angle (the two skewed worlds judge nothing: their numbers stay in the table).
pub fn table2(
    rows: &[Table2Row],
    curve: Option<&AngleCurve>,
    noise_seeds: u64,
    b: &Bars,
) -> Vec<Claim> {
    let squeezed = super::plan::TABLE2_WORLDS[1];
    let none = SeedShares::default();
    let at_squeezed = |k: ReprKind| {
        rows.iter()
            .find(|r| r.repr == k && r.which == Which::Best)
            .and_then(|r| r.worlds.iter().find(|x| x.0 == squeezed))
            .map_or_else(SeedShares::default, |(_, p)| SeedShares::of(p, noise_seeds))
    };
    let at_angle = |k: ReprKind| {
        curve
            .and_then(|c| c.point(k, Which::Best, c.judged_deg))
            .map_or(&none, |p| &p.seeds)
    };
    let (rl, gr) = (
        at_squeezed(ReprKind::ColorRlpr),
        at_squeezed(ReprKind::ColorGrlpr),
    );
    table2_judged(
        &Table2Shares {
            squeezed,
            angle_deg: curve.map_or(f64::NAN, |c| c.judged_deg),
            rlpr: [&rl, at_angle(ReprKind::ColorRlpr)],
            grlpr: [&gr, at_angle(ReprKind::ColorGrlpr)],
        },
        b,
    )
}

/// Table 2's three claims (the pre-registration's table) from per-seed shares.
pub fn table2_judged(s: &Table2Shares<'_>, b: &Bars) -> Vec<Claim> {
    let angle = format!(
        "at {} degrees (`{}`)",
        s.angle_deg,
        crate::world::angles::name(s.angle_deg)
    );
    let squeezed = format!("in `{}`", s.squeezed);
    let wheres = [squeezed.as_str(), angle.as_str()];
    let mut parts = Vec::new();
    let mut verdicts = Vec::new();
    for (k, shares) in [
        (ReprKind::ColorRlpr, &s.rlpr),
        (ReprKind::ColorGrlpr, &s.grlpr),
    ] {
        for (w, x) in wheres.iter().zip(shares.iter()) {
            parts.push(format!("{} {w} {}", k.name(), show(x.success, 3)));
            verdicts.push(verdict(x.success, |i| {
                i.against(b.table2_success, Side::Above)
            }));
        }
    }
    let mut v = vec![claim(
        "table2.both-succeed",
        format!(
            "color-RLPR and color-GRLPR \"both succeed in the modified worlds\" (best test's policies): per-seed share \
             of runs reaching the goal, bar > {} each: {}",
            b.table2_success,
            parts.join("; ")
        ),
        Verdict::all(verdicts),
    )];
    let [rl_sq, rl_at] = s.rlpr;
    v.push(claim(
        "table2.rlpr-collides-up-to-12-percent",
        format!(
            "color-RLPR: \"up to 12 % of the test runs end in a collision\": per-seed colliding share {angle} {}, \
             {squeezed} {}, bar < {} each",
            show(rl_at.colliding, 3),
            show(rl_sq.colliding, 3),
            b.rlpr_collisions
        ),
        Verdict::all([rl_at, rl_sq].map(|x| {
            verdict(x.colliding, |i| i.against(b.rlpr_collisions, Side::Below))
        })),
    ));
    let gr_at = s.grlpr[1];
    let d = welch(&gr_at.success_per_seed, &rl_at.success_per_seed, 1.0);
    v.push(claim(
        "table2.grlpr-hardly-crashes",
        format!(
            "color-GRLPR \"hardly shows any crashes\" {angle}: per-seed colliding share {}, bar < {}; and succeeds at \
             least as often as color-RLPR: difference of per-seed success {} (Welch), bar >= 0",
            show(gr_at.colliding, 3),
            b.grlpr_collisions,
            show(d, 3)
        ),
        Verdict::all([
            verdict(gr_at.colliding, |i| i.against(b.grlpr_collisions, Side::Below)),
            verdict(d, |d| d.within(0.0, f64::INFINITY)),
        ]),
    ));
    v
}

/// Fig. 8 or 9: the landmark-free, goal-free runs (`fig` is `fig8` or `fig9`).
pub fn wander(fig: &str, w: &Wander, early_episodes: u64, episodes: u64, b: &Bars) -> Vec<Claim> {
    let mut v = Vec::new();
    for (p, which, id) in [
        (&w.trained, "best test's", "collision-free"),
        (&w.last, "last test's", "collision-free-last"),
    ] {
        let i = t_interval(&seed_shares(p, &p.collisions_per_cell, w.noise_seeds));
        v.push(claim(
            format!("{fig}.{id}"),
            format!(
                "Collision-free after {episodes} episodes ({which} policy): per-seed share of colliding runs {}, bar < {}",
                show(i, 3),
                b.collision_free
            ),
            verdict(i, |i| i.against(b.collision_free, Side::Below)),
        ));
    }
    if w.world == "corridors" {
        let starts: Vec<f64> = seed_shares(&w.early, &w.early.collisions_per_cell, w.noise_seeds)
            .into_iter()
            .map(|s| s * w.early.runs_per_cell as f64)
            .collect();
        let i = t_interval(&starts);
        let (lo, hi) = b.early_starts;
        v.push(claim(
            format!("{fig}.early-collisions"),
            format!(
                "After {early_episodes} episodes, collisions \"only when starting from 2 out of the 20 starting positions\": \
                 colliding starts per seed {}, bar within [{lo}, {hi}]",
                show(i, 2)
            ),
            verdict(i, |i| i.within(lo, hi)),
        ));
    }
    v
}

/// The ablation, in both pairings the paper names: near- against color-, tabular and generalising
/// (its landmark-free runs' claims are [`ablation_paths`]).
pub fn ablation(rows: &[AblationRow], b: &Bars) -> Vec<Claim> {
    ablation_speed(rows, b)
}

/// Every claim of `r`, in report order.
pub fn all(r: &super::Results, b: &Bars) -> Vec<Claim> {
    let mut v = Vec::new();
    if let Some(sets) = &r.table1 {
        v.extend(table1(sets, b));
        v.extend(stability_claims(sets, b));
    }
    if let Some(tables) = &r.value_tables {
        v.extend(state_action_claims(tables, b));
    }
    if let Some(sets) = &r.baselines {
        v.extend(baselines(sets));
    }
    if let Some(rows) = &r.table2 {
        v.extend(table2(
            rows,
            r.table2_angles.as_ref(),
            r.scale.table2_noise_seeds,
            b,
        ));
    }
    for (fig, w) in [("fig8", &r.fig8), ("fig9", &r.fig9)] {
        if let Some(w) = w {
            v.extend(wander(
                fig,
                w,
                r.scale.early_episodes,
                r.scale.corridors_episodes,
                b,
            ));
            v.extend(wander_paths(fig, w, b));
        }
    }
    if let Some(rows) = &r.ablation {
        v.extend(ablation(rows, b));
        v.extend(ablation_paths(rows, b));
    }
    if let Some(sets) = &r.long {
        v.extend(long_claims(sets, r.scale.long_episodes));
    }
    v
}

/// Colliding starts per evaluation cell of `p`, on average.
pub fn early_per_cell(p: &Pooled) -> f64 {
    p.collision.k as f64 / p.collisions_per_cell.len().max(1) as f64
}

/// The ablation's "learned even faster than with full RLPR", in both pairings: the episode of
/// the first 20/20, of the first sustained success (a seed that never got there counted at the
/// run's end, a lower bound on its episode), and the mean test successes over the first 2,000
/// episodes, each by Welch's interval of near- minus color-; the claim holds when all three hold.
pub fn ablation_speed(rows: &[AblationRow], b: &Bars) -> Vec<Claim> {
    let get = |k: ReprKind| rows.iter().find(|r| r.repr == k);
    let mut v = Vec::new();
    let sus = b.sustained;
    for (near, full) in [
        (ReprKind::NearRlpr, ReprKind::ColorRlpr),
        (ReprKind::NearGrlpr, ReprKind::ColorGrlpr),
    ] {
        let (Some(n), Some(f)) = (get(near), get(full)) else {
            continue;
        };
        let (nn, fname) = (near.name(), full.name());
        let end = n.training_episodes;
        let runs = |r: &AblationRow| r.training.runs.len();
        let mut parts = Vec::new();
        for (what, pick, id) in [
            (
                "the first 20/20".to_owned(),
                (|x: &RunFigures| x.first_full_success) as fn(&RunFigures) -> Option<u64>,
                "first-full",
            ),
            (
                format!(
                    "the first of {} consecutive tests with at least {} of 20",
                    sus.tests, sus.successes
                ),
                |x: &RunFigures| x.sustained_since,
                "sustained",
            ),
        ] {
            let (a, na) = censored(n.training.runs.iter().map(pick), end);
            let (c, nc) = censored(f.training.runs.iter().map(pick), f.training_episodes);
            let line = welch_claim(
                format!("ablation.{nn}-faster-{id}"),
                |i| {
                    format!(
                        "With only the immediate surroundings the goal task is learnt faster ({nn} against {fname}): \
                         difference of the episode of {what} per seed {i} (Welch), bar < 0; never got there, counted \
                         at the run's end ({end} episodes, a lower bound): {na} of {} {nn} seeds, {nc} of {} {fname} \
                         seeds",
                        runs(n),
                        runs(f)
                    )
                },
                (&a, &c, 1.0),
                0,
                Side::Below,
            );
            parts.push(line.verdict);
            v.push(line);
        }
        let early = |r: &AblationRow| {
            r.training
                .runs
                .iter()
                .map(|x| x.early_auc)
                .collect::<Vec<_>>()
        };
        let line = welch_claim(
            format!("ablation.{nn}-faster-early"),
            |i| {
                format!(
                    "With only the immediate surroundings the goal task is learnt faster ({nn} against {fname}): \
                     difference of the mean test successes over the first 2,000 episodes (the area under the test \
                     curve) per seed {i} (Welch), bar > 0"
                )
            },
            (&early(n), &early(f), 1.0),
            2,
            Side::Above,
        );
        parts.push(line.verdict);
        v.push(line);
        v.push(claim(
            format!("ablation.{nn}-learns-faster"),
            format!(
                "\"The given goal-seeking task can be learned even faster than with full RLPR\" ({nn} against \
                 {fname}), on all three measures above: {}",
                parts.iter().map(|v| v.name()).collect::<Vec<_>>().join(", ")
            ),
            Verdict::all(parts),
        ));
    }
    v
}

/// Fig. 5 and Sec. 5.1: "for both metrical approaches, depending on the choice of parameters,
/// the results are either unstable, or stable, but unsuccessful". It holds for a representation
/// when its instability's interval is above the bar (unstable) or its last tests' interval below
/// [`SUCCESSFUL_SHARE`] of the starts (unsuccessful, stable or not), fails when the instability's
/// interval is below the bar and the last tests' at or above the share (stable and successful).
pub fn stability_claims(sets: &[RunSet], b: &Bars) -> Vec<Claim> {
    let mut v = Vec::new();
    for k in [ReprKind::Coordinates, ReprKind::ColorDistance] {
        let Some(set) = sets.iter().find(|x| x.name == k.name()) else {
            continue;
        };
        let starts = set.runs.first().map_or(20, |r| r.test_starts);
        let share = SUCCESSFUL_SHARE * starts as f64;
        let inst: Vec<f64> = set.runs.iter().filter_map(|r| r.instability).collect();
        let plateau: Vec<f64> = set.runs.iter().map(|r| r.plateau).collect();
        let (iu, ip) = (t_interval(&inst), t_interval(&plateau));
        let unstable = verdict(iu, |i| i.against(b.instability, Side::Above));
        let stable = verdict(iu, |i| i.against(b.instability, Side::Below));
        let unsuccessful = verdict(ip, |i| i.against(share, Side::Below));
        let verdict = if unstable == Verdict::Holds || unsuccessful == Verdict::Holds {
            Verdict::Holds
        } else if stable == Verdict::Holds && unsuccessful == Verdict::Fails {
            Verdict::Fails
        } else {
            Verdict::Inconclusive
        };
        let counts: Vec<String> = Stability::ALL
            .iter()
            .map(|c| {
                let n = set
                    .runs
                    .iter()
                    .filter(|r| {
                        Stability::of(r.instability, r.plateau, r.test_starts, b.instability) == *c
                    })
                    .count();
                format!("{n} {}", c.name())
            })
            .collect();
        v.push(claim(
            format!("table1.{}-unstable-or-unsuccessful", k.name()),
            format!(
                "{} is \"either unstable, or stable, but unsuccessful\" (Fig. 5): instability per seed {} (unstable: \
                 > {}), mean of the last 10 tests per seed {} (unsuccessful: < {share} of {starts}); holds when either \
                 interval is on its side, fails when stable (instability interval below the bar) and successful; seeds: {}",
                k.name(),
                show(iu, 2),
                b.instability,
                show(ip, 2),
                counts.join(", ")
            ),
            verdict,
        ));
    }
    v
}

/// Sec. 4.2: "the agent encountered only about 550,000 different state-action pairs" with
/// color-RLPR: the pairs whose value moved from 0 (a lower bound on those taken, [`PairCount`])
/// per seed, within a factor `verdict.state_action_factor` of `verdict.state_action_pairs`.
pub fn state_action_claims(tables: &[ValueTable], b: &Bars) -> Vec<Claim> {
    let per = |f: fn(&PairCount) -> usize| {
        tables
            .iter()
            .map(|t| f(&t.pairs) as f64)
            .collect::<Vec<_>>()
    };
    let i = t_interval(&per(|p| p.updated));
    let (lo, hi) = (
        b.state_action_pairs / b.state_action_factor,
        b.state_action_pairs * b.state_action_factor,
    );
    let episodes = tables.first().map_or(0, |t| t.episodes);
    vec![claim(
        "table1.rlpr-state-action-pairs",
        format!(
            "Sec. 4.2: color-RLPR meets \"about {:.0} different state-action pairs\": pairs of its value table whose \
             value moved from 0 (taken and updated) after {episodes} episodes, per seed {}, bar within [{lo:.0}, {hi:.0}] \
             (a factor {}); distinct states in the table {}; every pair the table holds (states x actions) {}",
            b.state_action_pairs,
            show(i, 0),
            b.state_action_factor,
            show(t_interval(&per(|p| p.states)), 0),
            show(t_interval(&per(PairCount::table)), 0)
        ),
        verdict(i, |i| i.within(lo, hi)),
    )]
}

/// Sec. 5.1: "the actions needed to reach the goal continuously decrease over 250,000 runs when
/// using color-RLPR or color-GRLPR": per seed the slope of [`super::learning::actions_slope`], holds when the t
/// interval of the slopes is below 0. A seed with fewer than two fully successful tests has no
/// slope and is left out (the line counts them).
pub fn long_claims(sets: &[RunSet], episodes: u64) -> Vec<Claim> {
    sets.iter()
        .map(|set| {
            let slopes: Vec<f64> = (set.runs.iter())
                .filter_map(|r| r.actions_slope.and_then(|s| s.per_ln_episode))
                .collect();
            let i = t_interval(&slopes);
            claim(
                format!("long.{}-actions-decrease", set.name),
                format!(
                    "Sec. 5.1: with {} the basic actions needed to reach the goal decrease over {episodes} episodes: \
                     least-squares slope of the mean basic actions per test run at the tests where every start reached \
                     the goal against ln(episode), per seed {} basic actions per factor e of episodes, bar < 0 ({} of {} \
                     seeds without two such tests, left out)",
                    set.name,
                    show(i, 1),
                    set.runs.len() - slopes.len(),
                    set.runs.len()
                ),
                verdict(i, |i| i.against(0.0, Side::Below)),
            )
        })
        .collect()
}

// The trajectory claims of the landmark-free runs (the measures are paths.rs's).

fn coverage_of(s: &SeedPaths) -> Option<f64> {
    s.corridor_coverage
}

/// Fig. 8/9's trajectory claims: the corridors explored (both figures), the wall followed (the
/// training world's, as the paper says it of Fig. 8), both with the best test's policy.
pub fn wander_paths(fig: &str, w: &Wander, b: &Bars) -> Vec<Claim> {
    let p = &w.paths;
    let mut v = Vec::new();
    let i = p.interval(coverage_of);
    v.push(Claim {
        id: format!("{fig}.explores-corridors"),
        text: format!(
            "\"Fully exploring the world\" (`{}`, best test's policy): per-seed share of its {} corridor regions visited \
             by the union of a policy's {} runs (mean over noise seeds) {}, bar: interval's lower end >= {}",
            p.world,
            p.corridor_regions,
            w.trained.runs_per_cell,
            show(i, 3),
            b.coverage
        ),
        verdict: verdict(i, |i| i.within(b.coverage, f64::INFINITY)),
    });
    if w.world == "corridors" {
        let i = p.interval(|s| Some(s.wall_following_share()));
        v.push(Claim {
            id: format!("{fig}.follows-walls"),
            text: format!(
                "Follows the wall \"most of the time\" (best test's policy): per-seed share of basic actions with the \
                 nearer wall closer than {} of the corridor width, on the same side as before the action, {}, bar > {}",
                b.wall_width_frac,
                show(i, 3),
                b.wall_follow
            ),
            verdict: verdict(i, |i| i.against(b.wall_follow, Side::Above)),
        });
    }
    v
}

fn in_world<'a>(r: &'a AblationRow, world: &str) -> Option<&'a Paths> {
    r.landmark_free.iter().find(|p| p.world == world)
}

/// The world's suffix of an ablation claim's id: none for the training world.
fn suffix(world: &str) -> String {
    if world == "corridors" {
        String::new()
    } else {
        format!("-{world}")
    }
}

/// The ablation's trajectory claims in each of its worlds: the near-only policies fail without
/// landmarks (with the corridors they cover beside), and they take longer paths around curves
/// than the full representation, in both pairings.
pub fn ablation_paths(rows: &[AblationRow], b: &Bars) -> Vec<Claim> {
    let get = |k: ReprKind| rows.iter().find(|r| r.repr == k);
    let mut v = Vec::new();
    let worlds: Vec<&str> = rows.first().map_or_else(Vec::new, |r| {
        r.landmark_free.iter().map(|p| p.world.as_str()).collect()
    });
    for world in worlds {
        for (near, full) in [
            (ReprKind::NearRlpr, ReprKind::ColorRlpr),
            (ReprKind::NearGrlpr, ReprKind::ColorGrlpr),
        ] {
            let Some(n) = get(near).and_then(|r| in_world(r, world)) else {
                continue;
            };
            let i = n.interval(|s| Some(s.colliding_share()));
            v.push(Claim {
                id: format!("ablation.{}-fails-without-landmarks{}", near.name(), suffix(world)),
                text: format!(
                    "Without landmarks the near-only policy fails ({}, landmark-free and goal-free in `{world}`): per-seed \
                     colliding share {}, bar > {}; beside it, the share of the {} corridor regions its runs visit {}",
                    near.name(),
                    show(i, 3),
                    b.collision_free,
                    n.corridor_regions,
                    show(n.interval(coverage_of), 3)
                ),
                verdict: verdict(i, |i| i.against(b.collision_free, Side::Above)),
            });
            let Some(f) = get(full).and_then(|r| in_world(r, world)) else {
                continue;
            };
            let curve = |s: &SeedPaths| s.curve_path_m;
            let (a, c) = (n.per_seed(curve), f.per_seed(curve));
            let seeds = |x: &[f64], p: &Paths| format!("{} of {}", x.len(), p.seeds.len());
            v.push(welch_claim(
                format!("ablation.{}-longer-curves{}", near.name(), suffix(world)),
                |shown| {
                    format!(
                        "Without landmarks the near-only policy takes longer trajectories around curves ({} against {} in \
                         `{world}`): mean path from entering to leaving a curve region per seed (seeds with a pass: {} and \
                         {}), difference {shown} m (Welch), bar > 0",
                        near.name(),
                        full.name(),
                        seeds(&a, n),
                        seeds(&c, f)
                    )
                },
                (&a, &c, 1.0),
                3,
                Side::Above,
            ));
        }
    }
    v
}
