//! Running a plan's cells: training runs first, longest first so that the last to finish is a
//! short one, then the evaluations; each on the first free thread. A finished cell is skipped,
//! an interrupted training run resumed; the first failure is returned after every other cell has
//! had its turn, so one bad cell does not waste the rest.
//!
//! Sharded, a process runs the training runs `i` of the plan's order that its [`Shard`](crate::sweep::shard::Shard) owns,
//! each with the evaluations of its policies (they need its policy files, and so the same
//! process). A training run that another process holds (its run-directory lock) is left to it,
//! with its evaluations: two processes given the same shard index divide its work between them.

use super::evals;
use super::plan::{Plan, Training};
use crate::error::{Error, Result};
use crate::run::train::Progress;
use crate::sweep::cells::{episodes_committed, finished, train_shared};
use crate::sweep::pool::pool;
use crate::sweep::shard::Missing;
use crate::sweep::{SweepOptions, Work};
use std::path::Path;
use std::sync::Mutex;
use std::sync::atomic::{AtomicU64, Ordering};

/// An evaluation's weight against a training episode (20 greedy runs of up to 1,500 basic
/// actions cost about as much as 50 training episodes).
pub const EVAL_UNITS: u64 = 50;

/// Cost of a training run relative to others: tile-coded kinds take about twice as long a step.
fn cost(t: &Training) -> u64 {
    let factor = if t.config.spec.repr.kind.is_tile_coded() {
        2
    } else {
        1
    };
    t.config.episodes * factor
}

/// For each evaluation of `plan`, the index in the plan's order of its training run, whose shard
/// runs the evaluations of its policies.
fn owners(plan: &Plan) -> Result<Vec<usize>> {
    let index: std::collections::BTreeMap<&str, usize> = (plan.trainings.iter().enumerate())
        .map(|(i, t)| (t.key.as_str(), i))
        .collect();
    (plan.evals.iter())
        .map(|e| {
            index.get(e.run.as_str()).copied().ok_or_else(|| {
                Error::config("reproduce.plan", format!("{} has no training run", e.run))
            })
        })
        .collect()
}

/// Every cell of `plan` that `out` does not hold finished, in the plan's order: training runs,
/// then evaluations, each with the index of the training run whose shard owns it.
pub fn missing(plan: &Plan, out: &Path) -> Result<Vec<Missing>> {
    let mut missing = Vec::new();
    for (i, t) in plan.trainings.iter().enumerate() {
        if finished(&t.dir(out), &t.config)?.is_none() {
            missing.push(Missing {
                key: format!("runs/{}", t.key),
                index: i,
            });
        }
    }
    for (e, owner) in plan.evals.iter().zip(owners(plan)?) {
        if evals::load(out, e)?.is_none() {
            missing.push(Missing {
                key: format!("evals/{}", e.key),
                index: owner,
            });
        }
    }
    Ok(missing)
}

/// Runs every cell of `plan` that `options.shard` owns and is not finished, on `threads` threads,
/// taking no new cell once `options.stop` is set.
pub fn run_all(plan: &Plan, out: &Path, options: &SweepOptions<'_>, threads: usize) -> Result<()> {
    let (shard, stop) = (options.shard, &options.stop);
    let runs = out.join("runs");
    let mut done = 0;
    let mut trained = 0;
    let mut pending = Vec::new();
    // Episodes an unfinished run has committed: counted as done, and where its progress resumes.
    let mut committed = vec![0; plan.trainings.len()];
    let owned = |i: usize| shard.owns(i);
    for (i, t) in plan.trainings.iter().enumerate().filter(|(i, _)| owned(*i)) {
        let dir = t.dir(out);
        match finished(&dir, &t.config)? {
            Some(_) => {
                done += t.config.episodes;
                trained += 1;
            }
            None => {
                committed[i] = episodes_committed(&dir);
                done += committed[i];
                pending.push(i);
            }
        }
    }
    let mut evaluated = 0;
    let mut pending_evals = Vec::new();
    let mut owned_evals = 0;
    for ((i, e), owner) in plan.evals.iter().enumerate().zip(owners(plan)?) {
        if !owned(owner) {
            continue;
        }
        owned_evals += 1;
        if evals::load(out, e)?.is_some() {
            done += EVAL_UNITS;
            evaluated += 1;
        } else {
            pending_evals.push(i);
        }
    }
    let owned_trainings: Vec<&Training> = (plan.trainings.iter().enumerate())
        .filter(|(i, _)| owned(*i))
        .map(|(_, t)| t)
        .collect();
    let total = owned_trainings
        .iter()
        .map(|t| t.config.episodes)
        .sum::<u64>()
        + EVAL_UNITS * owned_evals as u64;
    let state = Mutex::new(Work {
        done,
        total,
        trained,
        trainings: owned_trainings.len(),
        evaluated,
        evals: owned_evals,
    });
    let report = |f: &dyn Fn(&mut Work)| {
        let mut w = state
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner);
        f(&mut w);
        options.report(*w);
    };
    report(&|_| {});

    pending.sort_by_key(|&i| std::cmp::Reverse(cost(&plan.trainings[i])));
    // Runs another process trains now: left to it, with their evaluations.
    let busy = Mutex::new(Vec::new());
    let train_one = |i: usize| -> Result<()> {
        let t = &plan.trainings[i];
        let dir = t.dir(out);
        // Episodes counted as done: those committed when the plan was read, then each reported.
        let seen = AtomicU64::new(committed[i]);
        let progress = |p: Progress| {
            let before = seen.swap(p.episode, Ordering::Relaxed);
            let step = p.episode.saturating_sub(before);
            report(&|w| w.done += step);
        };
        let Some(s) = train_shared(&t.config, &dir, Some(&progress), stop)? else {
            busy.lock()
                .unwrap_or_else(std::sync::PoisonError::into_inner)
                .push(t.key.as_str());
            return Ok(());
        };
        if !s.interrupted {
            // A run another process finished meanwhile reported none of its episodes.
            let rest = t
                .config
                .episodes
                .saturating_sub(seen.load(Ordering::Relaxed));
            report(&|w| {
                w.done += rest;
                w.trained += 1;
            });
        }
        Ok(())
    };
    let mut failures = pool(&pending, threads, stop, &train_one);
    if stop.requested() {
        return Ok(());
    }
    // Evaluations of runs that failed to train are left for the error to explain.
    let failed: Vec<&str> = failures
        .iter()
        .map(|(i, _)| plan.trainings[*i].key.as_str())
        .collect();
    let busy = busy
        .into_inner()
        .unwrap_or_else(std::sync::PoisonError::into_inner);
    pending_evals.retain(|&i| {
        let run = plan.evals[i].run.as_str();
        !failed.contains(&run) && !busy.contains(&run)
    });
    let eval_one = |i: usize| -> Result<()> {
        let cell = &plan.evals[i];
        let t = plan.training(&cell.run).ok_or_else(|| {
            Error::config(
                "reproduce.plan",
                format!("{} has no training run", cell.key),
            )
        })?;
        if evals::run(out, &runs, cell, t, stop)?.is_some() {
            report(&|w| {
                w.done += EVAL_UNITS;
                w.evaluated += 1;
            });
        }
        Ok(())
    };
    let eval_failures = pool(&pending_evals, threads, stop, &eval_one);
    if stop.requested() {
        return Ok(());
    }
    failures.extend(eval_failures);
    match failures.into_iter().next() {
        Some((_, e)) => Err(e),
        None => Ok(()),
    }
}
