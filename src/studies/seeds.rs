//! Several training runs at once: one per seed (or per configuration), in parallel, each into its
//! own run directory, with the guard against overwriting a finished run and the cross-seed figure.

use crate::error::{Error, Result};
use crate::run::config::{POLICY_FILE, TrainConfig};
use crate::run::summary::Summary;
use crate::run::train::{EpisodeRecorder, Progress, train_recorded};
use crate::sweep::shard::Missing;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// The runs of `qnav train --seeds`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TrainSeeds {
    /// Every run's configuration but its seed.
    pub base: TrainConfig,
    /// The seeds, in the order given.
    pub seeds: Vec<u64>,
}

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
    match runs.iter().find(|r| r.dir.join(POLICY_FILE).exists()) {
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

/// Draws `out/curves.svg`, every run of `dirs` (runs of `base` with other seeds) in one figure.
pub fn draw_all_seeds(base: &TrainConfig, dirs: &[PathBuf], out: &Path) -> Result<PathBuf> {
    let path = out.join("curves.svg");
    let title = format!(
        "{} in {}: test runs reaching the goal",
        base.spec.repr.kind.name(),
        base.world
    );
    crate::run::figures::draw_seeds(dirs, &path, &title)?;
    Ok(path)
}

/// The runs of `seeds` (in `out/seed-K`) that are not finished; run `i` is unit `i`.
pub fn missing(seeds: &TrainSeeds, out: &Path) -> Result<Vec<Missing>> {
    let mut missing = Vec::new();
    for (i, run) in seed_runs(&seeds.base, &seeds.seeds, out).iter().enumerate() {
        if crate::sweep::cells::finished(&run.dir, &run.config)?.is_none() {
            missing.push(Missing {
                key: format!("seed-{}", run.config.seed),
                index: i,
            });
        }
    }
    Ok(missing)
}

/// Draws the cross-seed figure of `seeds` once every run in `out` is finished (by any number of
/// shards), or fails listing the missing ones with the shards of `shards` that own them.
pub fn merge(seeds: &TrainSeeds, out: &Path, shards: usize) -> Result<PathBuf> {
    let missing = missing(seeds, out)?;
    if !missing.is_empty() {
        return Err(Error::config(
            "train.seeds",
            crate::sweep::shard::missing_message(&missing, seeds.seeds.len(), shards),
        ));
    }
    let dirs: Vec<PathBuf> = seed_runs(&seeds.base, &seeds.seeds, out)
        .into_iter()
        .map(|r| r.dir)
        .collect();
    draw_all_seeds(&seeds.base, &dirs, out)
}
