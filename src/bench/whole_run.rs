//! The whole-run figures of `qnav bench`. The timed training workload (100 episodes of a fresh
//! agent) sees only the first, short and collision-heavy episodes; a user's run is thousands of
//! longer ones with a greedy test every 100. So the benchmark also runs a complete color-RLPR
//! training run through the training protocol itself (tests and files included), and reports
//! the instructions of a short one counted under callgrind (by `qnav bench`, which runs its own
//! executable for it): a figure that does not move with the machine's load.

use super::BenchSettings;
use super::stat::Stat;
use crate::error::Result;
use crate::repr::ReprKind;
use crate::run::config::TrainConfig;
use crate::run::train::{TrainOptions, train};
use crate::sensors::SensorConfig;
use crate::sim::BackendKind;
use serde::Serialize;
use std::path::PathBuf;

/// A complete training run, repeated: the same run each time (the same seed), so the repeats
/// differ only by the machine.
#[derive(Debug, Clone, Serialize)]
pub struct WholeRun {
    /// Backend.
    pub backend: String,
    /// Training episodes.
    pub episodes: u64,
    /// Times the run was made (the bench's `repeats`).
    pub repeats: usize,
    /// Wall time, seconds (tests and files included): the median over the repeats.
    pub seconds: f64,
    /// Episodes per second of wall time: the median over the repeats.
    pub episodes_per_s: f64,
    /// Episodes per second: median, min and max over the repeats.
    pub episodes_per_s_spread: Stat,
    /// Training basic actions per second of wall time: the median over the repeats.
    pub basic_actions_per_s: f64,
    /// Successes of the last greedy test, of its starts.
    pub final_test: (usize, usize),
}

impl WholeRun {
    /// The repeats of one run as one figure; `None` without any.
    pub fn of_repeats(runs: &[WholeRun]) -> Option<WholeRun> {
        let first = runs.first()?;
        let median = |f: fn(&WholeRun) -> f64| {
            Stat::of(&runs.iter().map(f).collect::<Vec<_>>()).map_or(0.0, |s| s.median)
        };
        let rates: Vec<f64> = runs.iter().map(|r| r.episodes_per_s).collect();
        Some(WholeRun {
            repeats: runs.len(),
            seconds: median(|r| r.seconds),
            episodes_per_s: median(|r| r.episodes_per_s),
            episodes_per_s_spread: Stat::of(&rates)?,
            basic_actions_per_s: median(|r| r.basic_actions_per_s),
            ..first.clone()
        })
    }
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

/// The sensors of the benchmark's training runs: its own (`--landmark-rays`, `--lidar-rays`,
/// `--range`), so that a whole run and an instruction count measure the scan the other
/// workloads do; with the bench's defaults and the default robot, `qnav train`'s own.
pub fn train_sensors(settings: &BenchSettings) -> Result<SensorConfig> {
    let robot = crate::bundled::robot_with_args(&settings.robot, &settings.xacro_args)?;
    let sensors = super::workloads::sensor_config(settings, &robot);
    sensors.validate("bench sensors")?;
    Ok(sensors)
}

/// The run's configuration: `qnav train`'s defaults for color-RLPR in the benchmark's world,
/// with the benchmark's sensors.
fn config(settings: &BenchSettings, kind: BackendKind, episodes: u64) -> Result<TrainConfig> {
    let mut c = TrainConfig::paper(&settings.world, ReprKind::ColorRlpr)?;
    c.robot.clone_from(&settings.robot);
    c.xacro_args = settings.xacro_args.clone();
    c.spec.sensors = train_sensors(settings)?;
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

/// A complete color-RLPR training run of `settings.whole_run_episodes` on `kind`, once.
pub fn whole_run(settings: &BenchSettings, kind: BackendKind) -> Result<WholeRun> {
    let c = config(settings, kind, settings.whole_run_episodes)?;
    let dir = Scratch::new(kind.name());
    let s = train(&c, &dir.0, &TrainOptions::default())?;
    Ok(WholeRun {
        backend: kind.name().to_owned(),
        episodes: s.episodes,
        repeats: 1,
        seconds: s.wall_time_s,
        episodes_per_s: s.episodes_per_s,
        episodes_per_s_spread: Stat::of_one(s.episodes_per_s),
        basic_actions_per_s: s.basic_actions_per_s,
        final_test: (s.final_test_successes, s.test_starts),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_bench_sensors_reach_its_training_runs_and_default_to_train_s() {
        let defaults = BenchSettings::default();
        let c = config(&defaults, BackendKind::Planar, 5).unwrap();
        assert_eq!(c.spec.sensors, SensorConfig::default());
        let fewer = BenchSettings {
            lidar_rays: 36,
            landmark_rays: 5,
            range_m: 2.0,
            ..BenchSettings::default()
        };
        let s = config(&fewer, BackendKind::Planar, 5).unwrap().spec.sensors;
        assert_eq!(s.lidar_rays, 36);
        assert_eq!(s.landmark_angles_deg, [-90.0, -45.0, 0.0, 45.0, 90.0]);
        assert_eq!(s.lidar_range_d, 10.0);
    }
}
