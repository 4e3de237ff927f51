//! `qnav plot`: learning curves of several runs in one figure.

use super::write_output;
use crate::error::Result;
use crate::plot::curves::{Metric, mean_curve, render_curves};
use crate::run::curve::{read_curve, run_dirs};
use clap::Args;
use std::path::PathBuf;

/// Arguments of `qnav plot`.
#[derive(Debug, Args)]
#[command(after_help = "Example: qnav plot runs/rlpr runs/grlpr -o curves.svg")]
pub struct PlotArgs {
    /// Run directories (with curve.csv), or directories of seed-K runs.
    #[arg(required = true)]
    pub dirs: Vec<PathBuf>,
    /// Output SVG.
    #[arg(short, long)]
    pub output: PathBuf,
    /// What to plot.
    #[arg(long, value_enum, default_value_t = Metric::Successes)]
    pub metric: Metric,
    /// Title.
    #[arg(long, default_value = "Test runs reaching the goal")]
    pub title: String,
    /// Draw one curve per directory: the mean over its seed runs.
    #[arg(long)]
    pub mean: bool,
}

/// Runs `qnav plot`.
pub fn run(a: PlotArgs) -> Result<()> {
    let metric = a.metric;
    let mut curves = Vec::new();
    for d in &a.dirs {
        let runs = run_dirs(d)?;
        let several = runs.len() > 1;
        if a.mean && several {
            let each: Vec<_> = runs
                .iter()
                .map(|r| read_curve(r, metric))
                .collect::<Result<_>>()?;
            let label = format!(
                "{} (mean of {})",
                d.file_name()
                    .map_or_else(String::new, |n| n.to_string_lossy().into_owned()),
                each.len()
            );
            curves.push(mean_curve(&each, label));
            continue;
        }
        for r in runs {
            let mut c = read_curve(&r, metric)?;
            if several {
                c.label = format!(
                    "{}/{}",
                    d.file_name()
                        .map_or_else(String::new, |n| n.to_string_lossy().into_owned()),
                    c.label
                );
            }
            curves.push(c);
        }
    }
    write_output(
        &a.output,
        render_curves(&curves, metric, &a.title).as_bytes(),
    )
}
