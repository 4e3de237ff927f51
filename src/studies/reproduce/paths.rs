//! The trajectory measures of the landmark-free runs (Fig. 8/9 and the ablation), per training
//! seed: the share of the world's corridor regions a policy's runs visit, the basic actions that
//! follow a wall, the spins, and the paths through curves; and the claims decided from them.

use super::plan::{EvalCell, Plan};
use super::pooled::records;
use crate::env::Outcome;
use crate::error::Result;
use crate::stats::{Interval, t_interval};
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
