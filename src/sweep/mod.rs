//! Sweeps: many cells of runs on disk, split into shards, merged from what is on disk.

pub mod cells;
pub mod measures;
pub mod pool;
pub mod record;
pub mod shard;

use crate::error::{Error, Result};
use shard::Missing;
use std::path::Path;

/// Progress of a sweep in work units (a study says what a unit is: for a reproduction a training
/// episode is one and an evaluation 50), with its training runs and evaluations counted apart.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Work {
    /// Units done (finished cells count from the start).
    pub done: u64,
    /// Units in all.
    pub total: u64,
    /// Training runs finished, of `trainings`.
    pub trained: usize,
    /// Training runs.
    pub trainings: usize,
    /// Evaluations finished, of `evals`.
    pub evaluated: usize,
    /// Evaluations.
    pub evals: usize,
}

/// How a sweep is run (its study says what it is).
#[derive(Clone, Default)]
pub struct SweepOptions<'a> {
    /// Cells at once; `None`: one per core.
    pub threads: Option<usize>,
    /// The share of the cells this process runs.
    pub shard: shard::Shard,
    /// Set, the sweep takes no new cell, its running training runs stop at their next episode
    /// with everything committed, and the sweep ends [`Outcome::Stopped`].
    pub stop: crate::run::stop::StopToken,
    /// Told as cells finish.
    pub progress: Option<&'a (dyn Fn(Work) + Sync)>,
}

impl SweepOptions<'_> {
    /// The threads to run on: `threads`, or one per core.
    pub fn threads(&self) -> Result<usize> {
        match self.threads {
            Some(0) => Err(Error::config("parallelism", "0; expected at least 1")),
            Some(n) => Ok(n),
            None => Ok(std::thread::available_parallelism().map_or(1, std::num::NonZero::get)),
        }
    }

    /// Tells `progress`, if any.
    pub fn report(&self, work: Work) {
        if let Some(p) = self.progress {
            p(work);
        }
    }
}

/// What a (possibly sharded) sweep left in its directory.
#[derive(Debug, Clone, PartialEq)]
pub enum Outcome<R> {
    /// Every cell is finished, and the results are written from them.
    Complete(R),
    /// This shard's cells are finished; these cells of other shards are not yet, so nothing is
    /// merged. A merge writes the results once they are.
    Waiting {
        /// The cells not finished, in the sweep's order.
        missing: Vec<Missing>,
        /// Cells in all.
        cells: usize,
    },
    /// A stop was asked for: every finished cell is kept and an unfinished training run is
    /// committed at its last episode; running the sweep again continues it.
    Stopped,
}

/// A sweep: cells on disk, each a training run or an evaluation, in one canonical order whose
/// units shards split; results written from the cells alone, so that they do not depend on how
/// many shards ran them. [`run`] runs one shard of it, [`merge`] writes its results from
/// whatever ran it.
pub trait Study: Sync {
    /// What one shard's run hands back beside the outcome (the runs it trained).
    type Ran;
    /// The results, written from the cells.
    type Results;
    /// The config field a merge with missing cells names, like `reproduce.cells`.
    const CELLS_FIELD: &'static str;

    /// Checks the settings before anything is written.
    fn validate(&self) -> Result<()>;
    /// Claims `out` for this study (a directory with another study's settings is refused) and
    /// records it in `sweep.json` as run by `shards` shards.
    fn claim(&self, out: &Path, shards: usize) -> Result<()>;
    /// Checks that `out` holds this study, for a merge.
    fn claimed(&self, out: &Path) -> Result<()>;
    /// Runs the cells of `options.shard` that are not finished, on `threads` threads; stops
    /// taking cells once `options.stop` is set.
    fn run_owned(
        &self,
        out: &Path,
        options: &SweepOptions<'_>,
        threads: usize,
    ) -> Result<Self::Ran>;
    /// The cells not finished, in order, each with the unit (the shards' index) that owns it,
    /// and the number of cells in all.
    fn missing(&self, out: &Path) -> Result<(Vec<Missing>, usize)>;
    /// Writes the results from the cells in `out`, every one of them finished.
    fn write_results(&self, out: &Path) -> Result<Self::Results>;
}

/// One shard's run of a study: what it did and what the directory holds now.
pub struct Swept<S: Study> {
    /// What this shard ran.
    pub ran: S::Ran,
    /// Whether the study is complete.
    pub outcome: Outcome<S::Results>,
}

/// Runs the cells of `study` that `options.shard` owns into `out`: finished cells are skipped and
/// interrupted ones resumed, so the same call continues a study. When every cell is finished
/// (always, unsharded) it writes the results from the cells on disk alone.
pub fn run<S: Study>(study: &S, out: &Path, options: &SweepOptions<'_>) -> Result<Swept<S>> {
    study.validate()?;
    let threads = options.threads()?;
    let shard = options.shard;
    // One unsharded process per directory: a second (the same command twice) is refused here,
    // instead of finding the first one's cells unfinished at its end and failing then. Two
    // processes of one shard of several (two pods of one index, a requeue) share its work and
    // both end well (`Outcome::Waiting` for the one that finds the other's cells running), as
    // docs/cluster.md promises, so they take no such lock; nor do different shards.
    let _lock = if shard.is_partial() {
        None
    } else {
        Some(crate::run::lock::RunLock::acquire_named(out, SWEEP_LOCK)?)
    };
    study.claim(out, shard.count)?;
    let ran = study.run_owned(out, options, threads)?;
    let (missing, cells) = study.missing(out)?;
    let outcome = if options.stop.requested() && missing.iter().any(|m| shard.owns(m.index)) {
        Outcome::Stopped
    } else if !missing.is_empty() && shard.is_partial() {
        Outcome::Waiting { missing, cells }
    } else {
        Outcome::Complete(complete(study, out, &missing, cells, shard.count)?)
    };
    Ok(Swept { ran, outcome })
}

/// The lock an unsharded sweep holds in its directory.
pub const SWEEP_LOCK: &str = ".lock-sweep";

/// Writes the results of `study` from its cells in `out`, whatever ran them, or fails listing the
/// missing ones with the shards of `shards` that own them.
pub fn merge<S: Study>(study: &S, out: &Path, shards: usize) -> Result<S::Results> {
    study.validate()?;
    study.claimed(out)?;
    let (missing, cells) = study.missing(out)?;
    complete(study, out, &missing, cells, shards)
}

fn complete<S: Study>(
    study: &S,
    out: &Path,
    missing: &[Missing],
    cells: usize,
    shards: usize,
) -> Result<S::Results> {
    if !missing.is_empty() {
        return Err(Error::config(
            S::CELLS_FIELD,
            shard::missing_message(missing, cells, shards),
        ));
    }
    study.write_results(out)
}

impl<R> Outcome<R> {
    /// The results of a complete sweep; a sweep waiting for other shards, or stopped, as an
    /// error (what a caller that runs every cell itself expects never to see).
    pub fn complete(self) -> Result<R> {
        match self {
            Outcome::Complete(r) => Ok(r),
            Outcome::Waiting { missing, cells } => Err(Error::config(
                "shard",
                format!(
                    "{} of {cells} cells are other shards' and not finished",
                    missing.len()
                ),
            )),
            Outcome::Stopped => Err(Error::Interrupted {
                message: "every finished cell is kept; run the sweep again to continue".into(),
            }),
        }
    }
}
