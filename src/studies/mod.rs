//! The studies qnav runs as sweeps: the paper's Section 5 ([`reproduce`]), transfer to other
//! dynamics, robots and sensing ([`transfer`]), and one training set-up over several seeds
//! ([`seeds`]).

pub mod reproduce;
pub mod seeds;
pub mod transfer;

use crate::error::Result;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// What a sweep's `sweep.json` holds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SweepRecord {
    /// Shards the last invocation was one of (1: unsharded).
    pub shards: usize,
    /// The study.
    #[serde(flatten)]
    pub study: StudyConfig,
}

/// A study's configuration, as the command that ran it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case", tag = "command")]
pub enum StudyConfig {
    /// `qnav reproduce`.
    Reproduce(reproduce::ReproduceConfig),
    /// `qnav transfer`.
    Transfer(Box<transfer::TransferConfig>),
    /// `qnav train --seeds`: one run per seed, into `seed-K`.
    Train(Box<seeds::TrainSeeds>),
}

/// Records `study` as the sweep in `out`, one of `shards` shards.
pub fn record(out: &Path, study: &StudyConfig, shards: usize) -> Result<()> {
    crate::sweep::record::save(
        out,
        &SweepRecord {
            shards,
            study: study.clone(),
        },
    )
}

/// The sweep recorded in `out`.
pub fn recorded(out: &Path) -> Result<SweepRecord> {
    crate::sweep::record::load(out)
}
