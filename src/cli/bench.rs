//! `qnav bench`: simulation steps per second per backend, side by side.

use crate::error::{Error, Result};
use crate::experiment::bench::{self, BenchSettings};
use crate::sim::BackendKind;
use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};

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
    #[arg(long = "whole-run", value_name = "N", default_value_t = 0)]
    whole_run_episodes: u64,
    /// Also count the instructions of an N-episode color-RLPR training run under callgrind
    /// (valgrind must be installed; 300 takes about half a minute).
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
    let report = bench::run(&settings, &mut |p| {
        bar.set_length(p.total as u64);
        bar.set_position(p.done as u64);
        bar.set_message(p.what.clone());
    })?;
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
