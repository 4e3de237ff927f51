//! What a sweep's directory says about the sweep: `sweep.json`, the whole configuration of the
//! last command that ran into it and the number of shards it was one of, so that `qnav merge DIR`
//! can collect the cells without being told the arguments again.

use crate::error::{Error, Result, json_text, write_atomic};
use crate::run::train::TrainConfig;
use crate::studies::reproduce::ReproduceConfig;
use crate::studies::transfer::TransferConfig;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The file in a sweep's directory.
pub const SWEEP_FILE: &str = "sweep.json";

/// A sweep's record.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SweepRecord {
    /// Shards the last invocation was one of (1: unsharded).
    pub shards: usize,
    /// The sweep.
    #[serde(flatten)]
    pub sweep: Sweep,
}

/// A sweep command's configuration.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case", tag = "command")]
pub enum Sweep {
    /// `qnav reproduce`.
    Reproduce(ReproduceConfig),
    /// `qnav transfer`.
    Transfer(Box<TransferConfig>),
    /// `qnav train --seeds`: one run per seed, into `seed-K`.
    Train(Box<TrainSeeds>),
}

/// The runs of `qnav train --seeds`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TrainSeeds {
    /// Every run's configuration but its seed.
    pub base: TrainConfig,
    /// The seeds, in the order given.
    pub seeds: Vec<u64>,
}

/// Records `sweep` in `out` (created). Every shard of one sweep writes the same bytes, so the file
/// is rewritten only when they differ.
pub fn record(out: &Path, sweep: &Sweep, shards: usize) -> Result<()> {
    let path = out.join(SWEEP_FILE);
    let json = json_text(
        &path,
        &SweepRecord {
            shards,
            sweep: sweep.clone(),
        },
    )?;
    if std::fs::read(&path).is_ok_and(|have| have == json.as_bytes()) {
        return Ok(());
    }
    std::fs::create_dir_all(out).map_err(|e| Error::io(out, e))?;
    write_atomic(&path, json.as_bytes())
}

/// The sweep recorded in `out`.
pub fn recorded(out: &Path) -> Result<SweepRecord> {
    let path = out.join(SWEEP_FILE);
    if !path.exists() {
        return Err(Error::config(
            "out",
            format!(
                "{} holds no sweep ({SWEEP_FILE} is missing); give the directory a sweep command \
                 (reproduce, transfer, train --seeds) wrote into",
                out.display()
            ),
        ));
    }
    serde_json::from_str(&crate::error::read_to_string(&path)?)
        .map_err(|e| Error::invalid(&path, "-", e.to_string()))
}
