//! The whole-run figures of `qnav bench`. The timed training workload (100 episodes of a fresh
//! agent) sees only the first, short and collision-heavy episodes; a user's run is thousands of
//! longer ones with a greedy test every 100. So the benchmark also runs a complete color-RLPR
//! training run through the training protocol itself (tests and files included), and reports
//! the instructions of a short one counted under callgrind (by `qnav bench`, which runs its own
//! executable for it): a figure that does not move with the machine's load.

use super::BenchSettings;
use crate::error::Result;
use crate::repr::ReprKind;
use crate::run::config::TrainConfig;
use crate::run::train::{TrainOptions, train};
use crate::sim::BackendKind;
use serde::Serialize;
use std::path::PathBuf;

/// One complete training run.
#[derive(Debug, Clone, Serialize)]
pub struct WholeRun {
    /// Backend.
    pub backend: String,
    /// Training episodes.
    pub episodes: u64,
    /// Wall time, seconds (tests and files included).
    pub seconds: f64,
    /// Episodes per second of wall time.
    pub episodes_per_s: f64,
    /// Training basic actions per second of wall time.
    pub basic_actions_per_s: f64,
    /// Successes of the last greedy test, of its starts.
    pub final_test: (usize, usize),
}

/// Instructions of a short training run, counted by callgrind.
#[derive(Debug, Clone, Serialize)]
pub struct InstructionCount {
    /// Training episodes of the counted run.
    pub episodes: u64,
    /// Instructions of the whole process (start-up, tests and files included).
    pub instructions: u64,
    /// Its training basic actions.
    pub basic_actions: u64,
    /// Instructions per training basic action.
    pub per_basic_action: f64,
}

/// The run's configuration: `qnav train`'s defaults for color-RLPR in the benchmark's world.
fn config(settings: &BenchSettings, kind: BackendKind, episodes: u64) -> Result<TrainConfig> {
    let mut c = TrainConfig::paper(&settings.world, ReprKind::ColorRlpr)?;
    c.robot.clone_from(&settings.robot);
    c.xacro_args = settings.xacro_args.clone();
    c.backend = kind;
    c.episodes = episodes;
    c.seed = settings.seed;
    Ok(c)
}

/// A scratch directory of this process, removed when dropped.
pub struct Scratch(pub PathBuf);

impl Scratch {
    /// `qnav-bench-PID-WHAT` in the temporary directory (not created).
    pub fn new(what: &str) -> Self {
        Self(std::env::temp_dir().join(format!("qnav-bench-{}-{what}", std::process::id())))
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// A complete color-RLPR training run of `settings.whole_run_episodes` on `kind`.
pub fn whole_run(settings: &BenchSettings, kind: BackendKind) -> Result<WholeRun> {
    let c = config(settings, kind, settings.whole_run_episodes)?;
    let dir = Scratch::new(kind.name());
    let s = train(&c, &dir.0, &TrainOptions::default())?;
    Ok(WholeRun {
        backend: kind.name().to_owned(),
        episodes: s.episodes,
        seconds: s.wall_time_s,
        episodes_per_s: s.episodes_per_s,
        basic_actions_per_s: s.basic_actions_per_s,
        final_test: (s.final_test_successes, s.test_starts),
    })
}
