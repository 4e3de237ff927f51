//! `timing.json`: how long a run took, kept beside its results rather than in them. The policy
//! files and `summary.json` hold only what the seed and inputs decide, so two runs of the same
//! binary, seed and inputs write them byte for byte the same; the clock goes here.

use crate::error::{Result, read_json, write_json};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The file name of a run's timing.
pub const TIMING_FILE: &str = "timing.json";

/// A run's wall-clock time at its last commit, over every process that trained it, and the rates
/// from it (the one place they are computed).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Timing {
    /// Training episodes committed when this was written.
    pub episodes: u64,
    /// Wall-clock seconds spent on them.
    pub wall_time_s: f64,
    /// Training episodes per wall-clock second.
    pub episodes_per_s: f64,
    /// Basic actions in training per wall-clock second.
    pub basic_actions_per_s: f64,
}

impl Timing {
    /// The timing of `episodes` episodes and `basic_actions` basic actions in `wall_time_s`.
    pub fn new(episodes: u64, basic_actions: u64, wall_time_s: f64) -> Self {
        let wall = wall_time_s.max(1e-9);
        Self {
            episodes,
            wall_time_s,
            episodes_per_s: episodes as f64 / wall,
            basic_actions_per_s: basic_actions as f64 / wall,
        }
    }

    /// Writes it into the run directory `dir`.
    pub fn write(&self, dir: &Path) -> Result<()> {
        write_json(&dir.join(TIMING_FILE), self)
    }

    /// The timing in the run directory `dir`, if it has one (runs of versions before it carried
    /// their time in the policy and the summary instead).
    pub fn read(dir: &Path) -> Result<Option<Self>> {
        let path = dir.join(TIMING_FILE);
        if !path.exists() {
            return Ok(None);
        }
        let t: Self = read_json(&path, "a training run's timing")?;
        if !(t.wall_time_s.is_finite() && t.wall_time_s >= 0.0) {
            return Err(crate::error::Error::invalid(
                &path,
                "wall_time_s",
                format!(
                    "{}; expected seconds, 0 or more",
                    crate::error::num(t.wall_time_s)
                ),
            ));
        }
        Ok(Some(t))
    }
}
