//! Evaluation records pooled per experiment and world, and the per-seed shares claims are judged
//! on: the layer under results.rs, curve.rs and paths.rs (which each collect from records) and
//! claims.rs.

use super::evals;
use super::plan::{EvalCell, Plan, Which};
use crate::env::Outcome;
use crate::error::{Error, Result};
use crate::stats::{Rate, wilson};
use crate::sweep::cells::EvalRecord;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// Evaluations pooled: outcomes over every run of every cell.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Pooled {
    /// Runs that reached the goal, with the interval.
    pub success: Rate,
    /// Runs that collided, with the interval.
    pub collision: Rate,
    /// Collisions of each cell (one per training seed and noise seed, in that order).
    pub collisions_per_cell: Vec<u64>,
    /// Runs that reached the goal, per cell.
    #[serde(default)]
    pub successes_per_cell: Vec<u64>,
    /// Runs per cell.
    pub runs_per_cell: usize,
    /// Mean share of the world one run explored.
    pub explored_per_run: f64,
    /// Mean share of the world all runs of a cell explored together.
    pub explored_per_cell: f64,
    /// Metres moved per basic action, over all runs (low: turning in place).
    pub metres_per_basic_action: f64,
}

/// The records of one experiment's cells pooled.
pub fn pool(records: &[EvalRecord]) -> Pooled {
    let all: Vec<_> = records.iter().flat_map(|r| &r.runs).collect();
    let n = all.len() as u64;
    let count = |o: Outcome| all.iter().filter(|r| r.outcome == o).count() as u64;
    let actions: usize = all.iter().map(|r| r.basic_actions).sum();
    Pooled {
        success: wilson(count(Outcome::Goal), n),
        collision: wilson(count(Outcome::Collision), n),
        collisions_per_cell: records
            .iter()
            .map(|r| r.count(Outcome::Collision))
            .collect(),
        successes_per_cell: records.iter().map(|r| r.count(Outcome::Goal)).collect(),
        runs_per_cell: records.first().map_or(0, |r| r.runs.len()),
        explored_per_run: all.iter().map(|r| r.explored).sum::<f64>() / all.len().max(1) as f64,
        explored_per_cell: records.iter().map(|r| r.explored_all).sum::<f64>()
            / records.len().max(1) as f64,
        metres_per_basic_action: all.iter().map(|r| r.path_m).sum::<f64>() / actions.max(1) as f64,
    }
}

/// The records of `cells`, each required.
pub fn records(out: &Path, cells: &[&EvalCell]) -> Result<Vec<EvalRecord>> {
    cells
        .iter()
        .map(|c| {
            evals::load(out, c)?.ok_or_else(|| {
                Error::config("reproduce.evals", format!("{} is not evaluated", c.key))
            })
        })
        .collect()
}

/// The evaluations of `plan` of runs under `prefix`, of policy `which`, in `world`.
pub fn evals_of<'a>(
    plan: &'a Plan,
    prefix: &str,
    which: Which,
    world: &str,
    landmarks: bool,
) -> Vec<&'a EvalCell> {
    plan.evals
        .iter()
        .filter(|e| {
            e.run.starts_with(prefix)
                && e.which == which
                && e.world == world
                && e.landmarks == landmarks
        })
        .collect()
}

/// Per training seed, the share of `p`'s runs counted in `cells` (one count per training seed
/// and noise seed, seed-major).
pub fn seed_shares(p: &Pooled, cells: &[u64], noise_seeds: u64) -> Vec<f64> {
    let per = usize::try_from(noise_seeds).unwrap_or(1).max(1);
    cells
        .chunks(per)
        .map(|c| c.iter().sum::<u64>() as f64 / (c.len() * p.runs_per_cell).max(1) as f64)
        .collect()
}
