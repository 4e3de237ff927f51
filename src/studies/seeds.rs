//! Several training runs at once: one per seed (or per configuration), in parallel, each into its
//! own run directory, with the guard against overwriting a finished run; and `qnav train --seeds`
//! as a sweep of them, whose results are the cross-seed figure.

use crate::error::{Error, Result};
use crate::run::config::{POLICY_FILE, TrainConfig};
use crate::run::stop::StopToken;
use crate::run::summary::Summary;
use crate::run::train::{EpisodeRecorder, Progress, TrainOptions, train};
use crate::sweep::pool::pool;
use crate::sweep::shard::Missing;
use crate::sweep::{Study, SweepOptions};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use std::sync::{Mutex, PoisonError};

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
#[derive(Clone, Default)]
pub struct SeedsOptions<'a> {
    /// Continue runs that exist instead of refusing them.
    pub resume: bool,
    /// Runs at once; `None`: one per core.
    pub threads: Option<usize>,
    /// Training episodes to record.
    pub recorder: Option<&'a dyn EpisodeRecorder>,
    /// Told after every episode of run `i` (of the runs given).
    pub progress: Option<&'a (dyn Fn(usize, Progress) + Sync)>,
    /// Set, no run starts any more and the running ones stop after their current episode, with
    /// everything committed.
    pub stop: StopToken,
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

/// Trains every run, in parallel, after [`guard_fresh`]. Returns each run it trained with its
/// summary, in the order of `runs` (every run, unless `stop` was set before some started); the
/// first failed run's error is returned after all have stopped.
pub fn train_seeds<'r>(
    runs: &'r [SeedRun],
    options: &SeedsOptions<'_>,
) -> Result<Vec<(&'r SeedRun, Summary)>> {
    guard_fresh(runs, options.resume)?;
    let threads = crate::sweep::SweepOptions {
        threads: options.threads,
        ..Default::default()
    }
    .threads()?;
    let summaries = Mutex::new(vec![None; runs.len()]);
    let train_one = |i: usize| -> Result<()> {
        let run = &runs[i];
        let progress = |p: Progress| {
            if let Some(f) = options.progress {
                f(i, p);
            }
        };
        let train_options = TrainOptions {
            resume: options.resume,
            progress: Some(&progress),
            recorder: options.recorder,
            stop: options.stop.clone(),
        };
        let s = train(&run.config, &run.dir, &train_options)?;
        summaries.lock().unwrap_or_else(PoisonError::into_inner)[i] = Some(s);
        Ok(())
    };
    let order: Vec<usize> = (0..runs.len()).collect();
    if let Some((_, e)) = pool(&order, threads, &options.stop, &train_one)
        .into_iter()
        .next()
    {
        return Err(e);
    }
    let summaries = summaries
        .into_inner()
        .unwrap_or_else(PoisonError::into_inner);
    Ok(runs
        .iter()
        .zip(summaries)
        .filter_map(|(r, s)| s.map(|s| (r, s)))
        .collect())
}

/// `qnav train --seeds` as a sweep: one cell per seed, each a run in `out/seed-K`; its results
/// are the figure of every seed's learning curve.
pub struct SeedsStudy<'a> {
    /// The runs.
    pub seeds: TrainSeeds,
    /// How this shard's runs are run (`threads` and `stop` come from the sweep's options).
    pub options: SeedsOptions<'a>,
}

impl Study for SeedsStudy<'_> {
    type Ran = Vec<(SeedRun, Summary)>;
    type Results = Option<PathBuf>;
    const CELLS_FIELD: &'static str = "train.seeds";

    fn validate(&self) -> Result<()> {
        Ok(())
    }

    fn claim(&self, out: &Path, shards: usize) -> Result<()> {
        super::record(
            out,
            &super::StudyConfig::Train(Box::new(self.seeds.clone())),
            shards,
        )
    }

    fn claimed(&self, _out: &Path) -> Result<()> {
        Ok(())
    }

    fn run_owned(
        &self,
        out: &Path,
        options: &SweepOptions<'_>,
        threads: usize,
    ) -> Result<Vec<(SeedRun, Summary)>> {
        let runs: Vec<SeedRun> = seed_runs(&self.seeds.base, &self.seeds.seeds, out)
            .into_iter()
            .enumerate()
            .filter(|(i, _)| options.shard.owns(*i))
            .map(|(_, r)| r)
            .collect();
        let seeds_options = SeedsOptions {
            threads: Some(threads),
            stop: options.stop.clone(),
            ..self.options.clone()
        };
        Ok(train_seeds(&runs, &seeds_options)?
            .into_iter()
            .map(|(r, s)| (r.clone(), s))
            .collect())
    }

    fn missing(&self, out: &Path) -> Result<(Vec<Missing>, usize)> {
        let mut missing = Vec::new();
        let runs = seed_runs(&self.seeds.base, &self.seeds.seeds, out);
        for (i, run) in runs.iter().enumerate() {
            if crate::sweep::cells::finished(&run.dir, &run.config)?.is_none() {
                missing.push(Missing {
                    key: format!("seed-{}", run.config.seed),
                    index: i,
                });
            }
        }
        Ok((missing, runs.len()))
    }

    /// Draws `out/curves.svg`, every seed's learning curve in one figure, when there are several.
    fn write_results(&self, out: &Path) -> Result<Option<PathBuf>> {
        let base = &self.seeds.base;
        let dirs: Vec<PathBuf> = seed_runs(base, &self.seeds.seeds, out)
            .into_iter()
            .map(|r| r.dir)
            .collect();
        if dirs.len() < 2 {
            return Ok(None);
        }
        let path = out.join("curves.svg");
        let title = format!(
            "{} in {}: test runs reaching the goal",
            base.spec.repr.kind.name(),
            base.world
        );
        crate::run::figures::draw_seeds(&dirs, &path, &title)?;
        Ok(Some(path))
    }
}
