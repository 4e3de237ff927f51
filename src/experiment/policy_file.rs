//! `policy.qnav`: a versioned JSON file with everything needed to run a policy again: the
//! representation, sensors, actions and episode rules it was trained with, the learning
//! parameters, the training progress, and the value function.

use super::setup::AgentSpec;
use crate::error::{Error, Result};
use crate::learn::{QLambdaParams, ValueFunction};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The file's format tag.
pub const FORMAT: &str = "qnav-policy";
/// The current format version.
pub const VERSION: u32 = 1;

/// Training counters carried in the policy file, so that a resumed run continues them exactly.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrainCounters {
    /// Training episodes done.
    pub episodes: u64,
    /// Training episodes that ended in a collision.
    pub train_collisions: u64,
    /// Training episodes that reached the goal.
    pub train_successes: u64,
    /// Collisions over all test runs so far.
    pub test_collisions: u64,
    /// Basic actions in training.
    pub basic_actions: u64,
    /// Qualitative actions in training.
    pub qualitative_actions: u64,
    /// Wall-clock seconds spent so far (over all sessions of the run).
    pub wall_time_s: f64,
    /// Episode of the first test with every start successful.
    pub first_full_success: Option<u64>,
    /// Episode since which every test has been fully successful.
    pub full_success_since: Option<u64>,
    /// The best test so far (the policy kept as `best-policy.qnav`).
    #[serde(default)]
    pub best: Option<BestTest>,
    /// The curve row of the last test: written into `curve.csv` after this policy, and again on
    /// resume if a run was killed between the two.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub last_test: Option<super::curve::CurveRow>,
}

/// The best greedy test of a run: the most successes, then the fewest basic actions per run (the
/// paper's "strategy that took the least number of steps to the goal", Sec. 5.2); the earliest
/// among equals.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BestTest {
    /// Training episodes done at the test.
    pub episode: u64,
    /// Runs that reached the goal.
    pub successes: usize,
    /// Runs (starts).
    pub runs: usize,
    /// Mean basic actions per run.
    pub mean_basic_actions: f64,
}

impl BestTest {
    /// Whether `self` is strictly better than `other`.
    pub fn beats(&self, other: &BestTest) -> bool {
        self.successes > other.successes
            || (self.successes == other.successes
                && self.mean_basic_actions < other.mean_basic_actions)
    }
}

/// A policy as stored.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PolicyFile {
    /// Always [`FORMAT`].
    pub format: String,
    /// [`VERSION`] when written by this qnav.
    pub version: u32,
    /// World trained in (name or path as given).
    pub world: String,
    /// Robot trained with (name or path as given).
    pub robot: String,
    /// The values its description's `<xacro:arg>`s were given.
    #[serde(
        default,
        skip_serializing_if = "crate::robot::urdf::XacroArgs::is_empty"
    )]
    pub xacro_args: crate::robot::urdf::XacroArgs,
    /// Seed of the training run.
    pub seed: u64,
    /// Representation, sensors, actions, episode rules.
    pub spec: AgentSpec,
    /// Learning parameters.
    pub params: QLambdaParams,
    /// Training progress.
    pub counters: TrainCounters,
    /// The learned action values.
    pub value: ValueFunction,
}

impl PolicyFile {
    /// Writes the file atomically.
    pub fn save(&self, path: &Path) -> Result<()> {
        let text = serde_json::to_string(self)
            .map_err(|e| Error::invalid(path, "-", format!("cannot serialise the policy: {e}")))?;
        crate::error::write_atomic(path, text.as_bytes())
    }

    /// Reads and checks a policy file.
    pub fn load(path: &Path) -> Result<Self> {
        let text = crate::error::read_to_string(path)?;
        let head: serde_json::Value = serde_json::from_str(&text)
            .map_err(|e| Error::invalid(path, "-", format!("not a qnav policy (not JSON: {e})")))?;
        if head.get("format").and_then(|f| f.as_str()) != Some(FORMAT) {
            return Err(Error::invalid(
                path,
                "format",
                format!("expected \"{FORMAT}\"; is this a policy.qnav file?"),
            ));
        }
        match head.get("version").and_then(serde_json::Value::as_u64) {
            Some(v) if v == u64::from(VERSION) => {}
            v => {
                let found = v.map_or_else(|| "missing".to_owned(), |v| v.to_string());
                return Err(Error::invalid(
                    path,
                    "version",
                    format!("{found}; this qnav reads version {VERSION}"),
                ));
            }
        }
        let file: Self =
            serde_json::from_value(head).map_err(|e| Error::invalid(path, "-", e.to_string()))?;
        file.spec.validate().map_err(|e| e.in_file(path, "spec"))?;
        file.params
            .validate()
            .map_err(|e| e.in_file(path, "params"))?;
        file.spec
            .check_value(&file.value)
            .map_err(|e| e.in_file(path, "-"))?;
        Ok(file)
    }
}
