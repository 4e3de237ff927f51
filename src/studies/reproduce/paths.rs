//! The trajectory measures of the landmark-free runs (Fig. 8/9 and the ablation), per training
//! seed: the share of the world's corridor regions a policy's runs visit, the basic actions that
//! follow a wall, the spins, and the paths through curves; and the claims decided from them.

use super::claims::{Bars, show, verdict, welch_claim};
use super::plan::{EvalCell, Plan};
use super::results::{AblationRow, Claim, Wander, records};
use crate::env::Outcome;
use crate::error::Result;
use crate::repr::ReprKind;
use crate::stats::{Interval, Side, t_interval};
use crate::sweep::cells::EvalRecord;
use crate::world::regions::RegionKind;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// One training seed's landmark-free runs of one policy in one world, over its noise seeds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SeedPaths {
    /// The training seed.
    pub seed: u64,
    /// Runs (starts x noise seeds).
    pub runs: u64,
    /// Basic actions of all of them.
    pub basic_actions: u64,
    /// Runs that collided.
    pub collisions: u64,
    /// Per noise seed, the share of the world's corridor regions the union of its runs visited.
    pub corridor_coverage_per_cell: Vec<f64>,
    /// Their mean; `None` in a world without corridor regions.
    pub corridor_coverage: Option<f64>,
    /// Basic actions near a wall on the same side as before.
    pub wall_following_actions: u64,
    /// Basic actions in spins.
    pub spin_actions: u64,
    /// Runs whose last basic actions are a spin.
    pub runs_ending_in_spin: u64,
    /// Complete passes through curve regions.
    pub curve_passes: u64,
    /// Mean path length of a pass, metres; `None` without passes.
    pub curve_path_m: Option<f64>,
}

impl SeedPaths {
    fn share(k: u64, n: u64) -> f64 {
        k as f64 / n.max(1) as f64
    }

    /// Share of its runs that collided.
    pub fn colliding_share(&self) -> f64 {
        Self::share(self.collisions, self.runs)
    }

    /// Share of its basic actions that followed a wall.
    pub fn wall_following_share(&self) -> f64 {
        Self::share(self.wall_following_actions, self.basic_actions)
    }

    /// Share of its basic actions in spins.
    pub fn spin_share(&self) -> f64 {
        Self::share(self.spin_actions, self.basic_actions)
    }

    /// Share of its runs ending in a spin.
    pub fn ending_in_spin_share(&self) -> f64 {
        Self::share(self.runs_ending_in_spin, self.runs)
    }
}

/// The trajectory measures of one set of policies (one per training seed) in one world.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Paths {
    /// The world.
    pub world: String,
    /// Its corridor regions.
    pub corridor_regions: usize,
    /// Its curve regions.
    pub curve_regions: usize,
    /// Per training seed, in the plan's order.
    pub seeds: Vec<SeedPaths>,
}

impl Paths {
    /// One number per training seed.
    pub fn per_seed(&self, f: impl Fn(&SeedPaths) -> Option<f64>) -> Vec<f64> {
        self.seeds.iter().filter_map(f).collect()
    }

    /// The t interval of `f` over seeds.
    pub fn interval(&self, f: impl Fn(&SeedPaths) -> Option<f64>) -> Option<Interval> {
        t_interval(&self.per_seed(f))
    }
}

/// The share of `corridors` (region names) that the runs of `r` visited together.
fn coverage(r: &EvalRecord, corridors: &[&str]) -> Option<f64> {
    if corridors.is_empty() {
        return None;
    }
    let seen = corridors
        .iter()
        .filter(|c| {
            r.runs
                .iter()
                .any(|run| run.path.regions.iter().any(|n| n == *c))
        })
        .count();
    Some(seen as f64 / corridors.len() as f64)
}

/// The measures of `cells` (all in `world`), grouped by their training run.
pub fn paths(out: &Path, plan: &Plan, world: &str, cells: &[&EvalCell]) -> Result<Paths> {
    let (_, regions) = crate::bundled::world_annotated(world)?;
    let names = |k: RegionKind| -> Vec<&str> {
        (regions.iter())
            .filter(|r| r.kind == k)
            .map(|r| r.name.as_str())
            .collect()
    };
    let corridors = names(RegionKind::Corridor);
    let recs = records(out, cells)?;
    let mut seeds: Vec<(String, SeedPaths)> = Vec::new();
    let mut curve_total: Vec<f64> = Vec::new();
    for (cell, rec) in cells.iter().zip(&recs) {
        let k = match seeds.iter().position(|(run, _)| *run == cell.run) {
            Some(k) => k,
            None => {
                let seed = plan.training(&cell.run).map_or(0, |t| t.config.seed);
                seeds.push((cell.run.clone(), empty(seed)));
                curve_total.push(0.0);
                seeds.len() - 1
            }
        };
        let s = &mut seeds[k].1;
        if let Some(c) = coverage(rec, &corridors) {
            s.corridor_coverage_per_cell.push(c);
        }
        for run in &rec.runs {
            s.runs += 1;
            s.basic_actions += run.basic_actions as u64;
            s.collisions += u64::from(run.outcome == Outcome::Collision);
            s.wall_following_actions += run.path.wall_following as u64;
            s.spin_actions += run.path.spin_actions as u64;
            s.runs_ending_in_spin += u64::from(run.path.ends_in_spin);
            s.curve_passes += run.path.curve_passes.len() as u64;
            curve_total[k] += run.path.curve_passes.iter().map(|p| p.path_m).sum::<f64>();
        }
    }
    let seeds = (seeds.into_iter().zip(curve_total))
        .map(|((_, mut s), total)| {
            let n = s.corridor_coverage_per_cell.len();
            s.corridor_coverage =
                (n > 0).then(|| s.corridor_coverage_per_cell.iter().sum::<f64>() / n as f64);
            s.curve_path_m = (s.curve_passes > 0).then(|| total / s.curve_passes as f64);
            s
        })
        .collect();
    Ok(Paths {
        world: world.to_owned(),
        corridor_regions: corridors.len(),
        curve_regions: names(RegionKind::Curve).len(),
        seeds,
    })
}

fn empty(seed: u64) -> SeedPaths {
    SeedPaths {
        seed,
        runs: 0,
        basic_actions: 0,
        collisions: 0,
        corridor_coverage_per_cell: Vec::new(),
        corridor_coverage: None,
        wall_following_actions: 0,
        spin_actions: 0,
        runs_ending_in_spin: 0,
        curve_passes: 0,
        curve_path_m: None,
    }
}

fn coverage_of(s: &SeedPaths) -> Option<f64> {
    s.corridor_coverage
}

/// Fig. 8/9's trajectory claims: the corridors explored (both figures), the wall followed (the
/// training world's, as the paper says it of Fig. 8), both with the best test's policy.
pub fn wander_claims(fig: &str, w: &Wander, b: &Bars) -> Vec<Claim> {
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
pub fn ablation_claims(rows: &[AblationRow], b: &Bars) -> Vec<Claim> {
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
