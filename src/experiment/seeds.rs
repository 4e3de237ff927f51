//! Several training runs at once: one per seed (or per configuration), in parallel, each into its
//! own run directory, with the guard against overwriting a finished run and the cross-seed figure.

use super::train::{EpisodeRecorder, Progress, Summary, TrainConfig, train_recorded};
use crate::error::{Error, Result};
use rayon::prelude::*;
use std::path::{Path, PathBuf};

/// One run of a set: its configuration and its directory.
#[derive(Debug, Clone, PartialEq)]
pub struct SeedRun {
    /// The configuration.
    pub config: TrainConfig,
    /// The run directory.
    pub dir: PathBuf,
}

/// The runs of `base` with each of `seeds`, in `out/seed-K`.
pub fn seed_runs(base: &TrainConfig, seeds: &[u64], out: &Path) -> Vec<SeedRun> {
    seeds
        .iter()
        .map(|&seed| SeedRun {
            config: TrainConfig {
                seed,
                ..base.clone()
            },
            dir: out.join(format!("seed-{seed}")),
        })
        .collect()
}

/// How a set of runs is run.
#[derive(Clone, Copy, Default)]
pub struct SeedsOptions<'a> {
    /// Continue runs that exist instead of refusing them.
    pub resume: bool,
    /// Runs at once; `None` uses rayon's pool (one per core).
    pub parallelism: Option<usize>,
    /// Training episodes to record.
    pub recorder: Option<&'a dyn EpisodeRecorder>,
}

/// Refuses to start over a directory that holds a run, unless it is resumed: a finished run is
/// never overwritten by accident.
pub fn guard_fresh(runs: &[SeedRun], resume: bool) -> Result<()> {
    if resume {
        return Ok(());
    }
    match runs.iter().find(|r| r.dir.join("policy.qnav").exists()) {
        Some(r) => Err(Error::config(
            "out",
            format!("{} already holds a run", r.dir.display()),
        )),
        None => Ok(()),
    }
}

/// Trains every run, in parallel, after [`guard_fresh`]. `progress(i, p)` reports run `i`'s
/// progress. The summaries come back in the order of `runs`; the first failed run's error is
/// returned after all have stopped.
pub fn train_seeds(
    runs: &[SeedRun],
    options: &SeedsOptions<'_>,
    progress: &(dyn Fn(usize, Progress) + Sync),
) -> Result<Vec<Summary>> {
    guard_fresh(runs, options.resume)?;
    let train_all = || -> Vec<Result<Summary>> {
        runs.par_iter()
            .enumerate()
            .map(|(i, run)| {
                train_recorded(
                    &run.config,
                    &run.dir,
                    options.resume,
                    &|p| progress(i, p),
                    options.recorder,
                )
            })
            .collect()
    };
    let results = match options.parallelism {
        None => train_all(),
        Some(n) => rayon::ThreadPoolBuilder::new()
            .num_threads(n.max(1))
            .build()
            .map_err(|e| Error::config("parallelism", e.to_string()))?
            .install(train_all),
    };
    results.into_iter().collect()
}
