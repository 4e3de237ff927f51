//! `qnav merge`: the results of a sweep whose cells several processes ran.

use crate::error::Result;
use crate::studies::reproduce::Reproduction;
use crate::studies::seeds::{SeedsOptions, SeedsStudy};
use crate::studies::{StudyConfig, recorded};
use crate::sweep::{self, Outcome};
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
    match record.study {
        StudyConfig::Reproduce(config) => {
            let command = super::reproduce::report_command(&config, &a.dir);
            let study = Reproduction::new(&config)?.with_command(command);
            let results = sweep::merge(&study, &a.dir, shards)?;
            super::reproduce::report_outcome(&Outcome::Complete(results), &a.dir)
        }
        StudyConfig::Transfer(config) => {
            let summary = sweep::merge(config.as_ref(), &a.dir, shards)?;
            super::transfer::report_outcome(&Outcome::Complete(summary), &config, &a.dir)
        }
        StudyConfig::Train(seeds) => {
            let study = SeedsStudy {
                seeds: *seeds,
                options: SeedsOptions::default(),
            };
            match sweep::merge(&study, &a.dir, shards)? {
                Some(path) => outln!("all seeds: {}", path.display()),
                None => Ok(()),
            }
        }
    }
}
