//! `qnav reproduce`: the paper's Section 5 in one command.

use crate::error::{Error, Result};
use crate::experiment::reproduce::{Part, ReproduceConfig, Work, reproduce};
use crate::sim::BackendKind;
use clap::Args;
use indicatif::ProgressBar;
use std::path::PathBuf;

/// Arguments of `qnav reproduce`.
#[derive(Debug, Args)]
#[command(
    after_help = "Runs what is missing and skips what is finished: the same command continues an interrupted reproduction, and a larger --seeds adds seeds to it. Episode counts are the paper's (15,000 in office, 40,000 for transfer, 200 for the early test); noise seeds, action caps, the test interval and the sweep are qnav's choices, listed in the report.\n\nExample: qnav reproduce --out repro --seeds 10\n         qnav reproduce --out quick --quick --only table1,fig8"
)]
pub struct ReproduceArgs {
    /// Output directory: REPORT.md, results.json, figures/, runs/, evals/.
    #[arg(long)]
    pub out: PathBuf,
    /// Training seeds per representation (the paper ran 2) [default: 10; 2 with --quick].
    #[arg(long, value_name = "K")]
    pub seeds: Option<u64>,
    /// Only these experiments (comma-separated).
    #[arg(long, value_enum, value_delimiter = ',')]
    pub only: Vec<Part>,
    /// Small episode counts, through the same code: to try it, and for CI.
    #[arg(long)]
    pub quick: bool,
    /// Backend of every run.
    #[arg(long, value_enum, default_value_t = BackendKind::Planar)]
    pub backend: BackendKind,
    /// Where RLPR's segments come from in every run.
    #[arg(long, value_enum, default_value_t = crate::repr::SegmentSource::default())]
    pub segments: crate::repr::SegmentSource,
    /// Runs at once (default: one per core).
    #[arg(long, value_name = "N")]
    pub threads: Option<usize>,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
}

fn on_work(pb: &ProgressBar, w: Work) {
    pb.set_length(w.total);
    pb.set_position(w.done);
    pb.set_message(format!(
        "runs {}/{}, evaluations {}/{}",
        w.trained, w.trainings, w.evaluated, w.evals
    ));
}

/// Runs `qnav reproduce`.
pub fn run(a: ReproduceArgs) -> Result<()> {
    let mut parts = if a.only.is_empty() {
        Part::ALL.to_vec()
    } else {
        a.only.clone()
    };
    parts.sort();
    parts.dedup();
    let config = ReproduceConfig {
        seeds: a.seeds.unwrap_or(if a.quick { 2 } else { 10 }),
        parts,
        quick: a.quick,
        backend: a.backend,
        segments: a.segments,
    };
    let pb = super::work_bar(
        a.quiet,
        "reproduce [{bar:40}] {percent:>3}%  {elapsed_precise} (about {eta} left)  {msg}",
    );
    super::stop_on_signal();
    let result = reproduce(&config, &a.out, a.threads, &|w| on_work(&pb, w));
    pb.finish();
    let results = result.map_err(|e| match e {
        Error::Config { field, message } if field == "out" => Error::usage("--out", message),
        e => e,
    })?;
    let parts: Vec<&str> = results
        .settings
        .parts
        .iter()
        .map(|p| match p {
            Part::Table1 => "table1",
            Part::Baselines => "baselines",
            Part::Table2 => "table2",
            Part::Fig8 => "fig8",
            Part::Fig9 => "fig9",
            Part::Ablation => "ablation",
        })
        .collect();
    outln!(
        "reproduced {} with {} seeds -> {}",
        parts.join(", "),
        results.settings.seeds,
        a.out.join("REPORT.md").display()
    )?;
    Ok(())
}
