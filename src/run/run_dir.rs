//! Opening a training run's directory, the step before any episode: its lock, the temporaries a
//! killed write left, and either a fresh start (`config.json`, an empty curve) or a resume (the
//! same configuration, the policy's agent and counters, the curve cut back to them and given
//! the row a kill between the policy and its row left out).

use super::config::{CONFIG_FILE, POLICY_FILE, SUMMARY_FILE, TrainConfig};
use super::curve::{self, CURVE_FILE};
use super::lock::{RunLock, remove_stale_temporaries};
use super::policy_file::{PolicyFile, TrainCounters};
use super::timing::Timing;
use crate::agent::episode::Agent;
use crate::env::NavEnv;
use crate::error::{Error, Result, write_json};
use std::path::{Path, PathBuf};

/// A run directory opened for training: one writer holds it until this is dropped.
pub struct RunDir {
    /// The directory.
    pub dir: PathBuf,
    /// The agent to train on: fresh, or the last committed policy's.
    pub agent: Agent,
    /// The counters so far (zero for a fresh start).
    pub counters: TrainCounters,
    _lock: RunLock,
}

impl RunDir {
    /// Opens `dir` for a run of `config` in `env`: with `resume` it continues the run there
    /// (exactly where its last committed test left it, its prior in its policy), else a directory
    /// that holds a run is refused. A fresh start's value function starts from `prior` (the
    /// run's background knowledge; empty without).
    pub fn open(
        config: &TrainConfig,
        dir: &Path,
        resume: bool,
        env: &NavEnv,
        prior: impl FnOnce() -> Result<crate::learn::value::Prior>,
    ) -> Result<Self> {
        // Held until the run returns: a second run on `dir` fails instead of interleaving files.
        let lock = RunLock::acquire(dir)?;
        remove_stale_temporaries(dir)?;
        let (config_path, curve_path, policy_path) = (
            dir.join(CONFIG_FILE),
            dir.join(CURVE_FILE),
            dir.join(POLICY_FILE),
        );
        if !resume && policy_path.exists() {
            // Another process finished a run here between the caller's look and the lock.
            return Err(Error::config(
                "out",
                format!("{} already holds a run", dir.display()),
            ));
        }
        let (agent, counters) = if resume && policy_path.exists() {
            let old: TrainConfig =
                serde_json::from_str(&crate::error::read_to_string(&config_path)?)
                    .map_err(|e| Error::invalid(&config_path, "-", e.to_string()))?;
            let same = TrainConfig {
                episodes: config.episodes,
                ..old.clone()
            };
            if &same != config {
                return Err(Error::config(
                    "resume",
                    format!(
                        "{} was trained with another configuration; only `episodes` may change",
                        dir.display()
                    ),
                ));
            }
            let p = PolicyFile::load(&policy_path)?;
            curve::truncate(&curve_path, p.counters.episodes)?;
            // Killed between the policy and its curve row: the row is in the policy.
            let last = curve::read_rows(&curve_path)?.pop().map(|r| r.episode);
            if let Some(row) = &p.counters.last_test
                && last != Some(row.episode)
            {
                curve::append(&curve_path, row)?;
            }
            let mut counters = p.counters;
            // The time every process has spent on the run (older policies carried it instead).
            if let Some(t) = Timing::read(dir)? {
                counters.wall_time_s = t.wall_time_s;
            }
            (
                Agent::from_parts(p.value, crate::learn::QLambda::new(config.params.clone())),
                counters,
            )
        } else {
            if resume {
                crate::error::note!("note: {} has no policy yet; starting afresh", dir.display());
            }
            let mut agent = Agent::new(
                config.spec.repr.kind,
                env.encoder().tiles_per_input(),
                config.spec.repr.table_size,
                config.params.clone(),
            );
            let prior = prior()?;
            if !prior.is_empty() {
                agent.value = agent
                    .value
                    .with_prior(prior)
                    .map_err(|m| Error::config("init_from", m))?;
            }
            write_json(&config_path, config)?;
            curve::create(&curve_path)?;
            (agent, TrainCounters::default())
        };
        Ok(Self {
            dir: dir.to_path_buf(),
            agent,
            counters,
            _lock: lock,
        })
    }

    /// The path of one of its files.
    pub fn file(&self, name: &str) -> PathBuf {
        self.dir.join(name)
    }

    /// Writes `summary.json`, and the run's time so far into `timing.json`.
    pub fn write_summary(&self, summary: &super::summary::Summary) -> Result<()> {
        write_json(&self.file(SUMMARY_FILE), summary)?;
        Timing::new(summary.episodes, summary.basic_actions, summary.wall_time_s).write(&self.dir)
    }
}
