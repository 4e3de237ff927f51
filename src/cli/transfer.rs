//! `qnav transfer`: learned policies under other dynamics, robots, backends and sensing.

use crate::error::Result;
use crate::experiment::transfer::{Sweep, TransferConfig, transfer};
use crate::sim::BackendKind;
use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};
use std::path::PathBuf;

/// Arguments of `qnav transfer`.
#[derive(Debug, Args)]
#[command(
    after_help = "Every combination of --policy, --world, --backend, --robot, --dynamics, the --sweep values and the noise seeds is one cell: a greedy run from every start. Finished cells are kept in DIR/cells, so the same command continues a study. Policies trained under different dynamics give the train-under/test-under matrix (DIR/figures/matrix-REPR.svg).\n\nExample: qnav transfer --policy runs/grlpr/seed-*/policy.qnav --policy runs/rlpr/seed-*/policy.qnav --sweep translation_noise_frac=0,0.1,0.2,0.4 --backend planar,full --seeds 3 --out transfer"
)]
pub struct TransferArgs {
    /// Policy files (repeatable; several training seeds per representation give intervals over
    /// policies).
    #[arg(long, required = true, num_args = 1..)]
    pub policy: Vec<PathBuf>,
    /// Worlds to test in (default: each policy's own).
    #[arg(long, value_delimiter = ',')]
    pub world: Vec<String>,
    /// Test profiles the swept fields are set on: names from robots/dynamics.toml or .toml files.
    #[arg(long, value_delimiter = ',', default_value = "paper")]
    pub dynamics: Vec<String>,
    /// A dynamics field and its values, FIELD=V1,V2,... (repeatable: a grid).
    #[arg(long, value_name = "FIELD=V1,V2")]
    pub sweep: Vec<String>,
    /// Backends.
    #[arg(long, value_enum, value_delimiter = ',', default_value = "planar")]
    pub backend: Vec<BackendKind>,
    /// Robots to run the policies on (default: each policy's own).
    #[arg(long, value_delimiter = ',')]
    pub robot: Vec<String>,
    /// Noise seeds per cell.
    #[arg(long, default_value_t = 3)]
    pub seeds: u64,
    /// Landmarks: on, or off.
    #[arg(long, value_enum, default_value_t = super::OnOff::On)]
    pub landmarks: super::OnOff,
    /// Basic actions per run at most (default: each policy's episode cap).
    #[arg(long)]
    pub max_actions: Option<usize>,
    /// Output directory: transfer.csv, summary.json, figures/, cells/.
    #[arg(long)]
    pub out: PathBuf,
    /// Cells at once (default: one per core).
    #[arg(long, value_name = "N")]
    pub threads: Option<usize>,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
}

/// Runs `qnav transfer`.
pub fn run(a: TransferArgs) -> Result<()> {
    let threads = match a.threads {
        Some(0) => return Err(crate::Error::usage("--threads", "0; expected at least 1")),
        Some(n) => n,
        None => std::thread::available_parallelism().map_or(1, std::num::NonZero::get),
    };
    if a.max_actions == Some(0) {
        return Err(crate::Error::usage(
            "--max-actions",
            "0; expected at least 1",
        ));
    }
    let sweeps = a
        .sweep
        .iter()
        .map(|s| Sweep::parse(s))
        .collect::<Result<Vec<_>>>()?;
    let config = TransferConfig {
        policies: a
            .policy
            .iter()
            .map(|p| std::path::absolute(p).unwrap_or_else(|_| p.clone()))
            .collect(),
        worlds: a.world.clone(),
        profiles: a.dynamics.clone(),
        sweeps,
        backends: a.backend.clone(),
        robots: a.robot.clone(),
        noise_seeds: a.seeds,
        landmarks: a.landmarks.is_on(),
        max_basic_actions: a.max_actions,
    };
    let pb = if a.quiet {
        ProgressBar::hidden()
    } else {
        ProgressBar::new(1)
    };
    pb.set_style(
        ProgressStyle::with_template(
            "transfer [{bar:40}] {pos}/{len} cells  {elapsed_precise} (about {eta} left)",
        )
        .unwrap_or_else(|_| ProgressStyle::default_bar())
        .progress_chars("=> "),
    );
    super::stop_on_signal();
    let result = transfer(&config, &a.out, threads, &|done, total| {
        pb.set_length(total as u64);
        pb.set_position(done as u64);
    });
    pb.finish();
    let summary = result?;
    for g in &summary.groups {
        let s = &g.setting;
        let values: Vec<String> = config
            .sweeps
            .iter()
            .zip(&s.values)
            .map(|(w, v)| format!(" {}={v}", w.field))
            .collect();
        outln!(
            "{} trained {} in {} on {} ({}) under {}{}: {} reach the goal, {:.1} % collide ({} policies)",
            s.repr.name(),
            s.trained_under,
            s.world,
            s.backend.name(),
            s.robot,
            s.profile,
            values.join(""),
            g.success,
            100.0 * g.collision.rate,
            g.policies
        )?;
    }
    outln!("-> {}", a.out.join("transfer.csv").display())?;
    Ok(())
}
