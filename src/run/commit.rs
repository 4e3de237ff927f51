//! When a training run writes its policy. `policy.qnav` is the commit point: a run killed outright
//! resumes from it and trains again what followed, identically. It is written at the last
//! episode, at a checkpoint and at a stop, and otherwise at a test at most every
//! [`COMMIT_EVERY_S`] (color-distance's reaches 46 MB). `best-policy.qnav` is written at every
//! test that beats the best so far, and `checkpoints/policy-EEEEEEE.qnav` every
//! `checkpoint_every` episodes; both before `policy.qnav`, so that a run killed in between
//! writes them again, identically.

use super::config::{BEST_POLICY, POLICY_FILE, TrainConfig, checkpoint_path};
use super::policy_file::{PolicyFile, TrainCounters};
use crate::error::{Error, Result};
use crate::learn::ValueFunction;
use std::path::Path;
use std::time::Instant;

/// Seconds between rewrites of `policy.qnav` at tests while a run goes on.
pub const COMMIT_EVERY_S: f64 = 10.0;

/// A run's commits: when `policy.qnav` was last written, and at which episode.
pub struct Commits<'a> {
    config: &'a TrainConfig,
    dir: &'a Path,
    last: Instant,
    committed: u64,
}

impl<'a> Commits<'a> {
    /// The commits of the run of `config` in `dir`, whose `policy.qnav` holds `committed`
    /// episodes.
    pub fn new(config: &'a TrainConfig, dir: &'a Path, committed: u64) -> Self {
        Self {
            config,
            dir,
            last: Instant::now(),
            committed,
        }
    }

    /// Writes what a test after `counters.episodes` episodes makes due: the best policy if the
    /// test `improved` on the best, the checkpoint, and `policy.qnav` at the end, a checkpoint,
    /// a stop (`stopping`) or when the last commit is old enough.
    pub fn after_test(
        &mut self,
        counters: &TrainCounters,
        value: &ValueFunction,
        improved: bool,
        stopping: bool,
    ) -> Result<()> {
        let episodes = counters.episodes;
        let checkpoint = self
            .config
            .checkpoint_every
            .is_some_and(|k| episodes.is_multiple_of(k));
        let commit = episodes == self.config.episodes
            || checkpoint
            || stopping
            || self.last.elapsed().as_secs_f64() >= COMMIT_EVERY_S;
        if !(improved || checkpoint || commit) {
            return Ok(());
        }
        let file = PolicyFile::of_run(self.config, counters, value);
        if improved {
            file.save(&self.dir.join(BEST_POLICY))?;
        }
        if checkpoint {
            let ck = self.dir.join("checkpoints");
            std::fs::create_dir_all(&ck).map_err(|e| Error::io(&ck, e))?;
            file.save(&checkpoint_path(self.dir, episodes))?;
        }
        if commit {
            file.save(&self.dir.join(POLICY_FILE))?;
            self.last = Instant::now();
            self.committed = episodes;
        }
        Ok(())
    }

    /// At a stop between tests: `policy.qnav` is written with these counters unless it holds
    /// these episodes already; `wall_time_s` is the run's time so far.
    pub fn at_stop(
        &mut self,
        counters: &mut TrainCounters,
        value: &ValueFunction,
        wall_time_s: f64,
    ) -> Result<()> {
        if self.committed == counters.episodes {
            return Ok(());
        }
        counters.wall_time_s = wall_time_s;
        PolicyFile::of_run(self.config, counters, value).save(&self.dir.join(POLICY_FILE))?;
        self.committed = counters.episodes;
        Ok(())
    }
}
