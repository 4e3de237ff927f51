//! `qnav bench`: simulation steps per second per backend, side by side.

use crate::bench::whole_run::{InstructionCount, Scratch, train_sensors};
use crate::bench::{self, BenchSettings};
use crate::error::{Error, Result};
use crate::sim::BackendKind;
use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};
use std::process::Command;

/// Arguments of `qnav bench`.
#[derive(Debug, Args)]
#[command(
    after_help = "Every setting that shapes the cost is a flag, so that the same scene can be run in another simulator with the same settings. The robot turns on the spot at the world's first start, so no workload includes collisions.\n\nExample: qnav bench --backend all --threads 2 --json > bench.json"
)]
pub struct BenchArgs {
    /// World file or bundled name.
    #[arg(long, default_value = "office")]
    world: String,
    /// Robot URDF or bundled name.
    #[arg(long, default_value = "diffbot")]
    robot: String,
    /// Values for the robot description's xacro arguments.
    #[command(flatten)]
    xacro: super::XacroArgFlags,
    /// Backend: planar, full, reference, or all (reference first: it is the baseline).
    #[arg(long, default_value = "all")]
    backend: String,
    /// Physics step, seconds.
    #[arg(long = "dt", default_value_t = 0.005)]
    dt_s: f64,
    /// Physics steps per control step.
    #[arg(long, default_value_t = 10)]
    substeps: usize,
    /// Landmark rays per scan (evenly from -90 to +90 degrees).
    #[arg(long, default_value_t = 7)]
    landmark_rays: usize,
    /// Lidar rays per scan (evenly over 360 degrees).
    #[arg(long, default_value_t = 72)]
    lidar_rays: usize,
    /// Range of both scans, metres.
    #[arg(long = "range", default_value_t = 4.0)]
    range_m: f64,
    /// Seconds of wall time per timed repeat.
    #[arg(long, default_value_t = 1.0)]
    seconds: f64,
    /// Repeats of every measurement (medians and min/max are over these).
    #[arg(long, default_value_t = 5)]
    repeats: usize,
    /// Also run N independent environments in parallel, one per thread, and compare with one.
    #[arg(long, default_value_t = 1)]
    threads: usize,
    /// Learning episodes per repeat of the color-RLPR training workload (0 skips it).
    #[arg(long, default_value_t = 100)]
    train_episodes: usize,
    /// Also time a complete color-RLPR training run of N episodes (tests and files included) on
    /// the planar and reference backends, e.g. 15000 as in the paper's Table 1 (0 skips it).
    /// It is `qnav train`'s own run with the bench's world, robot, seed and sensors (the ray
    /// counts and --range); its physics step and actions are training's, not --dt/--substeps.
    #[arg(long = "whole-run", value_name = "N", default_value_t = 0)]
    whole_run_episodes: u64,
    /// Also count the instructions of an N-episode color-RLPR training run under callgrind
    /// (valgrind must be installed; 300 takes about half a minute): --whole-run's configuration,
    /// as a `qnav train` process of its own.
    #[arg(long = "instructions", value_name = "N", default_value_t = 0)]
    instruction_episodes: u64,
    /// Seed of the sampled poses, sensor noise stream and training run.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// A trained policy file (policy.qnav) whose agent's memory to report.
    #[arg(long)]
    agent: Option<std::path::PathBuf>,
    /// Print JSON (settings, versions, CPU and per backend its figures) instead of the table.
    #[arg(long)]
    json: bool,
}

/// `--backend` to the backends to run.
fn backends(s: &str) -> Result<Vec<BackendKind>> {
    Ok(match s {
        "all" => vec![
            BackendKind::Reference,
            BackendKind::Planar,
            BackendKind::Full,
        ],
        "planar" => vec![BackendKind::Planar],
        "full" => vec![BackendKind::Full],
        "reference" => vec![BackendKind::Reference],
        _ => {
            return Err(Error::usage(
                "--backend",
                format!("{s:?}; expected planar, full, reference or all"),
            ));
        }
    })
}

/// Runs `qnav bench`.
pub fn run(a: BenchArgs) -> Result<()> {
    let settings = BenchSettings {
        world: a.world,
        robot: a.robot,
        xacro_args: a.xacro.args()?,
        backends: backends(&a.backend)?,
        dt_s: a.dt_s,
        substeps: a.substeps,
        landmark_rays: a.landmark_rays,
        lidar_rays: a.lidar_rays,
        range_m: a.range_m,
        seconds: a.seconds,
        repeats: a.repeats,
        threads: a.threads,
        train_episodes: a.train_episodes,
        whole_run_episodes: a.whole_run_episodes,
        instruction_episodes: a.instruction_episodes,
        seed: a.seed,
        agent: a.agent,
        ..BenchSettings::default()
    };
    settings.validate()?;
    if !bench::system::optimized_build() {
        crate::error::note!(
            "warning: this is a debug build; its figures mean little (use cargo run --release)"
        );
    }
    let bar = ProgressBar::new(0);
    bar.set_style(
        ProgressStyle::with_template("[{elapsed_precise}] [{bar:30}] {pos}/{len}  {msg}")
            .unwrap_or_else(|_| ProgressStyle::default_bar())
            .progress_chars("=> "),
    );
    let report = bench::run(
        &settings,
        &mut |p| {
            bar.set_length(p.total as u64);
            bar.set_position(p.done as u64);
            bar.set_message(p.what.clone());
        },
        &count_instructions,
    )?;
    bar.finish_and_clear();
    if a.json {
        let text = serde_json::to_string_pretty(&report)
            .map_err(|e| Error::usage("--json", format!("could not write the report: {e}")))?;
        outln!("{text}")?;
    } else {
        outln!("{}", report.to_table().trim_end_matches('\n'))?;
    }
    Ok(())
}

/// Whether `valgrind` runs here.
fn valgrind_available() -> bool {
    Command::new("valgrind")
        .arg("--version")
        .output()
        .is_ok_and(|o| o.status.success())
}

/// The instructions of `qnav train` (this executable) for `settings.instruction_episodes`
/// color-RLPR episodes on the planar backend, under callgrind; `None` without valgrind.
fn count_instructions(settings: &BenchSettings) -> Result<Option<InstructionCount>> {
    if !valgrind_available() {
        return Ok(None);
    }
    let dir = Scratch::new("callgrind");
    let exe = std::env::current_exe().map_err(|e| Error::io("current executable", e))?;
    let run_dir = dir.0.join("run");
    // The bench's sensors reach the counted run through a file of its own.
    let sensors_file = dir.0.join("sensors.toml");
    let sensors = toml::to_string(&train_sensors(settings)?)
        .map_err(|e| Error::config("bench sensors", e.to_string()))?;
    let mut cmd = Command::new("valgrind");
    cmd.arg("--tool=callgrind")
        .arg(format!(
            "--callgrind-out-file={}",
            dir.0.join("callgrind.out").display()
        ))
        .arg(&exe)
        .args(["train", "--repr", "color-rlpr", "--backend", "planar"])
        .args(["--world", &settings.world, "--robot", &settings.robot])
        .args(["--episodes", &settings.instruction_episodes.to_string()])
        .arg("--sensors")
        .arg(&sensors_file)
        .args(["--seed", &settings.seed.to_string(), "--quiet", "--out"])
        .arg(&run_dir);
    for (k, v) in settings.xacro_args.iter() {
        cmd.arg("--xacro-arg").arg(format!("{k}={v}"));
    }
    std::fs::create_dir_all(&dir.0).map_err(|e| Error::io(&dir.0, e))?;
    std::fs::write(&sensors_file, sensors).map_err(|e| Error::io(&sensors_file, e))?;
    let out = cmd.output().map_err(|e| Error::io("valgrind", e))?;
    let stderr = String::from_utf8_lossy(&out.stderr);
    let collected = stderr
        .lines()
        .find_map(|l| {
            l.split_once("Collected :")
                .map(|(_, n)| n.trim().to_owned())
        })
        .and_then(|n| n.replace(',', "").parse::<u64>().ok());
    let Some(instructions) = collected.filter(|_| out.status.success()) else {
        return Err(Error::config(
            "bench.instructions",
            format!(
                "callgrind did not count the training run: {}",
                stderr.lines().last().unwrap_or("no output")
            ),
        ));
    };
    let summary = run_dir.join("summary.json");
    let s: serde_json::Value = std::fs::read(&summary)
        .map_err(|e| Error::io(&summary, e))
        .and_then(|b| {
            serde_json::from_slice(&b)
                .map_err(|e| Error::config("bench.instructions", e.to_string()))
        })?;
    let count = |k: &str| s.get(k).and_then(serde_json::Value::as_u64).unwrap_or(0);
    Ok(Some(InstructionCount {
        episodes: count("episodes"),
        instructions,
        basic_actions: count("basic_actions"),
        per_basic_action: instructions as f64 / count("basic_actions").max(1) as f64,
    }))
}
