//! `qnav bench`: simulation steps per second per backend, measured the same way for every backend
//! so that the figures compare with each other, and with another simulator run with the same
//! settings (step size, substeps per control step, rays per scan, range).
//!
//! Every workload is repeated; the report gives medians with min and max, and ratios to the
//! reference backend (analytic drive, exact geometry: the floor) measured in the same run, because
//! a shared machine's absolute figures drift from run to run while ratios hold.

pub mod report;
mod stat;
pub mod system;
pub mod whole_run;
pub mod workloads;

pub use report::{BackendReport, BenchReport, Stat};

use crate::error::{Error, Result};
use crate::repr::{Encoder, ReprConfig, ReprKind};
use crate::sensors::Sensors;
use crate::sim::{BackendKind, SensorNoise};
use serde::Serialize;
use std::collections::BTreeMap;

/// Everything that shapes what the benchmark costs.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BenchSettings {
    /// World (bundled name or file).
    pub world: String,
    /// Robot (bundled name or URDF file).
    pub robot: String,
    /// Values for the robot description's `<xacro:arg>`s.
    #[serde(skip_serializing_if = "crate::robot::urdf::XacroArgs::is_empty")]
    pub xacro_args: crate::robot::urdf::XacroArgs,
    /// Backends, in the order they run.
    pub backends: Vec<BackendKind>,
    /// Physics step, seconds.
    pub dt_s: f64,
    /// Physics steps per control step.
    pub substeps: usize,
    /// Landmark rays per scan, evenly from -90 to +90 degrees.
    pub landmark_rays: usize,
    /// Lidar rays per scan, evenly over 360 degrees.
    pub lidar_rays: usize,
    /// Range of both scans, metres.
    pub range_m: f64,
    /// Wall time of each timed repeat of a rate, seconds.
    pub seconds: f64,
    /// Repeats of every measurement.
    pub repeats: usize,
    /// Independent environments run in parallel (1: no parallel measurement).
    pub threads: usize,
    /// Learning episodes per repeat of the training workload (0: skip it).
    pub train_episodes: usize,
    /// Episodes of the complete color-RLPR training run (tests and files included) on the planar
    /// and reference backends (0: skip it; the full backend's would take hours).
    pub whole_run_episodes: u64,
    /// Episodes of a color-RLPR training run counted under callgrind, where valgrind is
    /// installed (0: skip it).
    pub instruction_episodes: u64,
    /// Seed of the sensor noise stream, the sampled poses and the training run.
    pub seed: u64,
    /// Body turn rate of the physics and control workloads, rad/s (the robot turns on the spot
    /// at the world's first start).
    pub turn_rate_radps: f64,
    /// A trained policy file whose agent's memory is reported.
    pub agent: Option<std::path::PathBuf>,
}

impl Default for BenchSettings {
    fn default() -> Self {
        Self {
            world: "office".to_owned(),
            robot: "diffbot".to_owned(),
            xacro_args: crate::robot::urdf::XacroArgs::new(),
            backends: vec![
                BackendKind::Reference,
                BackendKind::Planar,
                BackendKind::Full,
            ],
            dt_s: 0.005,
            substeps: 10,
            landmark_rays: 7,
            lidar_rays: 72,
            range_m: 4.0,
            seconds: 1.0,
            repeats: 5,
            threads: 1,
            train_episodes: 100,
            whole_run_episodes: 0,
            instruction_episodes: 0,
            seed: 0,
            turn_rate_radps: workloads::TURN_RATE_RADPS,
            agent: None,
        }
    }
}

impl BenchSettings {
    /// Checks the settings; errors name the field.
    pub fn validate(&self) -> Result<()> {
        let bad = |field: &str, msg: String| Err(Error::config(field, msg));
        if !(self.dt_s.is_finite() && self.dt_s > 0.0 && self.dt_s <= 1.0) {
            return bad(
                "bench.dt_s",
                format!("{}; expected seconds in (0, 1]", self.dt_s),
            );
        }
        if self.substeps == 0 || self.substeps > 10_000 {
            return bad(
                "bench.substeps",
                format!("{}; expected 1 to 10000", self.substeps),
            );
        }
        if self.landmark_rays == 0 || self.landmark_rays > 100_000 {
            return bad(
                "bench.landmark_rays",
                format!("{}; expected 1 to 100000", self.landmark_rays),
            );
        }
        if self.lidar_rays < 3 || self.lidar_rays > 100_000 {
            return bad(
                "bench.lidar_rays",
                format!("{}; expected 3 to 100000", self.lidar_rays),
            );
        }
        // A real lidar reaches some 100 m; a larger range in robot sizes overflows to inf.
        if !(self.range_m.is_finite() && self.range_m > 0.0 && self.range_m <= 1000.0) {
            return bad(
                "bench.range_m",
                format!("{}; expected metres in (0, 1000]", self.range_m),
            );
        }
        if !(self.seconds.is_finite() && self.seconds > 0.0 && self.seconds <= 3600.0) {
            return bad(
                "bench.seconds",
                format!("{}; expected seconds in (0, 3600]", self.seconds),
            );
        }
        if self.repeats == 0 || self.repeats > 1000 {
            return bad(
                "bench.repeats",
                format!("{}; expected 1 to 1000", self.repeats),
            );
        }
        if self.threads == 0 || self.threads > 1024 {
            return bad(
                "bench.threads",
                format!("{}; expected 1 to 1024", self.threads),
            );
        }
        if self.backends.is_empty() {
            return bad("bench.backends", "no backend to run".to_owned());
        }
        Ok(())
    }
}

/// Where the benchmark is, for a progress display.
#[derive(Debug, Clone)]
pub struct Progress {
    /// Measurements finished.
    pub done: usize,
    /// Measurements in all.
    pub total: usize,
    /// What runs next, like `planar: control steps`.
    pub what: String,
}

/// Counts the instructions of a color-RLPR training run of `instruction_episodes`, for [`run`]:
/// the caller knows how to start one as a process of its own (`qnav bench` runs its own
/// executable's `train` under callgrind), or gives `None` where it cannot.
pub type InstructionCounter<'a> =
    &'a dyn Fn(&BenchSettings) -> Result<Option<whole_run::InstructionCount>>;

/// Runs the benchmark. `progress` is called before every measurement; `count_instructions` counts
/// the instructions of a short training run when `settings.instruction_episodes` asks for them.
pub fn run(
    settings: &BenchSettings,
    progress: &mut dyn FnMut(&Progress),
    count_instructions: InstructionCounter<'_>,
) -> Result<BenchReport> {
    settings.validate()?;
    // Bad input fails before anything is measured.
    let trained_agent = match &settings.agent {
        Some(path) => Some(trained_agent_memory(path)?),
        None => None,
    };
    let world = crate::bundled::world(&settings.world)?;
    let robot = crate::bundled::robot_with_args(&settings.robot, &settings.xacro_args)?;
    let config = workloads::sensor_config(settings, &robot);
    config.validate("bench sensors")?;
    let sensors = Sensors::new(&config, &robot, &world, SensorNoise::default());
    let encoder = Encoder::new(
        ReprConfig::new(ReprKind::ColorRlpr),
        &robot,
        &world,
        &sensors,
    )?;
    let wheels = workloads::turn_command(&robot, settings.turn_rate_radps);
    let start = world.first_start();

    let per_backend = 4 * settings.repeats
        + 2 * usize::from(settings.train_episodes > 0) * settings.repeats
        + usize::from(settings.threads > 1) * settings.repeats
        + 1;
    let whole_runs: Vec<BackendKind> = settings
        .backends
        .iter()
        .copied()
        .filter(|k| settings.whole_run_episodes > 0 && *k != BackendKind::Full)
        .collect();
    let total = per_backend * settings.backends.len()
        + whole_runs.len() * settings.repeats
        + usize::from(settings.instruction_episodes > 0);
    let mut done = 0;
    let mut tick = |what: String| {
        progress(&Progress { done, total, what });
        done += 1;
    };

    let mut backends = BTreeMap::new();
    let mut order = Vec::new();
    for &kind in &settings.backends {
        let name = kind.name();
        let mut r = BackendReport::default();
        tick(format!("{name}: resident size"));
        r.environment_resident_bytes =
            workloads::environment_resident_bytes(kind, &world, &robot, 4)?;
        let mut backend = kind.build(&world, &robot)?;

        let mut samples: BTreeMap<&str, Vec<f64>> = BTreeMap::new();
        for i in 0..settings.repeats {
            tick(format!(
                "{name}: physics steps {}/{}",
                i + 1,
                settings.repeats
            ));
            samples
                .entry("physics_steps_per_s")
                .or_default()
                .push(workloads::physics_steps(
                    backend.as_mut(),
                    start,
                    &wheels,
                    settings,
                ));
            tick(format!(
                "{name}: control steps {}/{}",
                i + 1,
                settings.repeats
            ));
            samples
                .entry("control_steps_per_s")
                .or_default()
                .push(workloads::control_steps(
                    backend.as_mut(),
                    &sensors,
                    start,
                    &wheels,
                    settings,
                ));
        }
        let observations = workloads::sample_observations(
            backend.as_mut(),
            &sensors,
            &world,
            &robot,
            settings.seed,
        );
        for i in 0..settings.repeats {
            tick(format!(
                "{name}: RLPR encodings {}/{}",
                i + 1,
                settings.repeats
            ));
            samples
                .entry("rlpr_encodings_per_s")
                .or_default()
                .push(workloads::rlpr_encodings(&encoder, &observations, settings));
            tick(format!(
                "{name}: color-RLPR keys {}/{}",
                i + 1,
                settings.repeats
            ));
            samples
                .entry("color_rlpr_keys_per_s")
                .or_default()
                .push(workloads::key_encodings(&encoder, &observations, settings));
        }
        if settings.train_episodes > 0 {
            for i in 0..settings.repeats {
                tick(format!(
                    "{name}: training {} episodes {}/{}",
                    settings.train_episodes,
                    i + 1,
                    settings.repeats
                ));
                let t = workloads::training(kind, &world, &robot, settings, ReprKind::ColorRlpr)?;
                let secs = t.seconds.max(1e-9);
                samples
                    .entry("train_episodes_per_s")
                    .or_default()
                    .push(t.episodes as f64 / secs);
                samples
                    .entry("train_qualitative_actions_per_s")
                    .or_default()
                    .push(t.qualitative_actions as f64 / secs);
                samples
                    .entry("train_basic_actions_per_s")
                    .or_default()
                    .push(t.basic_actions as f64 / secs);
                r.agent_heap_bytes = t.agent.value.heap_bytes();
                r.agent_states = t.agent.value.states();
                tick(format!(
                    "{name}: color-GRLPR training {} episodes {}/{}",
                    settings.train_episodes,
                    i + 1,
                    settings.repeats
                ));
                let g = workloads::training(kind, &world, &robot, settings, ReprKind::ColorGrlpr)?;
                samples
                    .entry("train_grlpr_basic_actions_per_s")
                    .or_default()
                    .push(g.basic_actions as f64 / g.seconds.max(1e-9));
            }
        }
        if settings.threads > 1 {
            for i in 0..settings.repeats {
                tick(format!(
                    "{name}: {} environments in parallel {}/{}",
                    settings.threads,
                    i + 1,
                    settings.repeats
                ));
                samples
                    .entry("parallel_control_steps_per_s")
                    .or_default()
                    .push(workloads::parallel_control_steps(
                        kind,
                        &world,
                        &robot,
                        &config,
                        settings,
                        settings.threads,
                    )?);
            }
            r.parallel_threads = Some(settings.threads);
        }
        for (key, v) in &samples {
            r.set(key, v);
        }
        if let (Some(p), one) = (r.parallel_control_steps_per_s, r.control_steps_per_s)
            && one > 0.0
        {
            r.parallel_speedup = Some(p / one);
        }
        order.push(name.to_owned());
        backends.insert(name.to_owned(), r);
    }
    let mut whole = Vec::new();
    for kind in whole_runs {
        let mut runs = Vec::new();
        for i in 0..settings.repeats {
            tick(format!(
                "{}: a whole {}-episode training run {}/{}",
                kind.name(),
                settings.whole_run_episodes,
                i + 1,
                settings.repeats
            ));
            runs.push(whole_run::whole_run(settings, kind)?);
        }
        whole.extend(whole_run::WholeRun::of_repeats(&runs));
    }
    let instructions = if settings.instruction_episodes > 0 {
        tick(format!(
            "planar: instructions of {} episodes under callgrind",
            settings.instruction_episodes
        ));
        count_instructions(settings)?
    } else {
        None
    };
    let mut report = BenchReport {
        whole_runs: whole,
        instructions,
        trained_agent,
        qnav_version: env!("CARGO_PKG_VERSION").to_owned(),
        rapier_version: system::RAPIER_VERSION.to_owned(),
        optimized_build: system::optimized_build(),
        cpu: system::cpu_model(),
        available_threads: system::available_threads(),
        settings: settings.clone(),
        backends,
        backend_order: order,
        peak_resident_bytes: system::peak_resident_bytes(),
    };
    report.compute_ratios();
    Ok(report)
}

/// The memory of a trained agent loaded from its policy file.
#[derive(Debug, Clone, Serialize)]
pub struct AgentMemory {
    /// The policy file.
    pub path: String,
    /// Its representation.
    pub repr: String,
    /// Episodes it was trained for.
    pub episodes: u64,
    /// Distinct states (tabular) or non-zero weights (tile-coded).
    pub states: usize,
    /// Heap bytes its value function holds.
    pub heap_bytes: usize,
    /// Growth of the resident set while it was loaded and kept, bytes (includes the parser's
    /// freed but not returned memory; `None` where the OS does not say).
    pub resident_bytes: Option<u64>,
}

fn trained_agent_memory(path: &std::path::Path) -> Result<AgentMemory> {
    let before = system::resident_bytes();
    let policy = crate::run::policy_file::PolicyFile::load(path)?;
    let after = system::resident_bytes();
    Ok(AgentMemory {
        path: path.display().to_string(),
        repr: policy.spec.repr.kind.name().to_owned(),
        episodes: policy.counters.episodes,
        states: policy.value.states(),
        heap_bytes: policy.value.heap_bytes(),
        resident_bytes: match (before, after) {
            (Some(b), Some(a)) => Some(a.saturating_sub(b)),
            _ => None,
        },
    })
}
