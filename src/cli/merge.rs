//! `qnav merge`: the results of a sweep whose cells several processes ran.

use crate::error::Result;
use crate::experiment::reproduce::{Outcome, merge};
use crate::experiment::sweep::{Sweep, recorded};
use clap::Args;
use std::path::PathBuf;

/// Arguments of `qnav merge`.
#[derive(Debug, Args)]
#[command(
    after_help = "Reads the sweep's settings from DIR/sweep.json (written by every shard), checks every cell in canonical order, and writes REPORT.md, results.json and the figures exactly as an unsharded run would; the results do not depend on how many shards ran. Missing cells are listed with the shards that own them, and nothing is written.\n\nExample: qnav merge repro"
)]
pub struct MergeArgs {
    /// The sweep's directory (the --out of its shards).
    pub dir: PathBuf,
    /// Shards the sweep ran as, for the list of shards to run again [default: the recorded].
    #[arg(long, value_name = "N")]
    pub shards: Option<usize>,
}

/// Runs `qnav merge`.
pub fn run(a: MergeArgs) -> Result<()> {
    let record = recorded(&a.dir)?;
    let shards = super::merge_shards(a.shards, &a.dir)?;
    match record.sweep {
        Sweep::Reproduce(config) => {
            let results = merge(&config, &a.dir, shards)?;
            super::reproduce::report_outcome(&Outcome::Complete(Box::new(results)), &a.dir)
        }
        Sweep::Transfer(config) => {
            let summary = crate::experiment::transfer::merge(&config, &a.dir, shards)?;
            super::transfer::report_outcome(
                &crate::experiment::transfer::Outcome::Complete(Box::new(summary)),
                &config,
                &a.dir,
            )
        }
        Sweep::Train(seeds) => {
            let path = crate::experiment::seeds::merge(&seeds, &a.dir, shards)?;
            outln!("all seeds: {}", path.display())
        }
    }
}
