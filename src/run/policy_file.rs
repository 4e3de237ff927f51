//! `policy.qnav`: a versioned JSON file with everything needed to run a policy again: the
//! representation, sensors, actions and episode rules it was trained with, the learning
//! parameters, the training progress, and the value function.

use super::curve::CurveRow;
use crate::agent::episode::{EpisodeResult, TestResult};
use crate::agent::setup::AgentSpec;
use crate::env::Outcome;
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
    /// Wall-clock seconds spent so far (over all sessions of the run). Never written (the clock
    /// lives in `timing.json`, so that identical runs write identical policies); read from the
    /// policies of older versions, which carried it.
    #[serde(default, skip_serializing)]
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
    pub last_test: Option<CurveRow>,
}

impl TrainCounters {
    /// Counts a training episode.
    pub fn add_episode(&mut self, r: &EpisodeResult) {
        self.episodes += 1;
        self.train_collisions += u64::from(r.outcome == Outcome::Collision);
        self.train_successes += u64::from(r.outcome == Outcome::Goal);
        self.basic_actions += r.basic_actions as u64;
        self.qualitative_actions += r.qualitative_actions as u64;
    }

    /// Counts a greedy test after the episodes so far, at `wall_time_s` of the whole run: its
    /// curve row (kept as `last_test`), and whether it beat the best test (then the best).
    pub fn add_test(&mut self, test: &TestResult, wall_time_s: f64) -> (CurveRow, bool) {
        self.test_collisions += test.collisions as u64;
        if test.successes == test.runs {
            self.first_full_success.get_or_insert(self.episodes);
            self.full_success_since.get_or_insert(self.episodes);
        } else {
            self.full_success_since = None;
        }
        let this = BestTest {
            episode: self.episodes,
            successes: test.successes,
            runs: test.runs,
            mean_basic_actions: test.mean_basic_actions,
        };
        let improved = self.best.is_none_or(|b| this.beats(&b));
        if improved {
            self.best = Some(this);
        }
        self.wall_time_s = wall_time_s;
        let row = CurveRow {
            episode: self.episodes,
            train_collisions: self.train_collisions,
            train_successes: self.train_successes,
            test_successes: test.successes,
            test_starts: test.runs,
            test_collisions: test.collisions,
            test_truncations: test.truncations,
            mean_qualitative_actions: test.mean_qualitative_actions,
            mean_basic_actions: test.mean_basic_actions,
        };
        self.last_test = Some(row.clone());
        (row, improved)
    }

    /// Successes of the last test and its starts, (0, 0) before one.
    pub fn last_test_successes(&self) -> (usize, usize) {
        self.last_test
            .as_ref()
            .map_or((0, 0), |r| (r.test_successes, r.test_starts))
    }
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

/// The field a policy file's checksum is stored in.
const CHECKSUM: &str = "checksum";

/// FNV-1a over the file's body, as `fnv1a64:` and 16 hex digits: enough to catch damage, not
/// meant to resist tampering.
pub(super) fn checksum(body: &str) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in body.bytes() {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    format!("fnv1a64:{h:016x}")
}

/// The body `save` computed the checksum of: the text before its `,"checksum":"..."}` ending,
/// closed again; `None` if the text does not end that way.
fn written_body(text: &str) -> Option<String> {
    let text = text.trim_end();
    let start = text.rfind(&format!(",\"{CHECKSUM}\":\""))?;
    let tail = &text[start..];
    // The ending is the checksum field and the closing brace, nothing else.
    let value = tail
        .strip_prefix(&format!(",\"{CHECKSUM}\":\""))?
        .strip_suffix("\"}")?;
    (!value.contains('"')).then(|| format!("{}}}", &text[..start]))
}

impl PolicyFile {
    /// The file of a training run with `config` at `counters`.
    pub fn of_run(
        config: &super::config::TrainConfig,
        counters: &TrainCounters,
        value: &ValueFunction,
    ) -> Self {
        Self {
            format: FORMAT.into(),
            version: VERSION,
            world: config.world.clone(),
            robot: config.robot.clone(),
            xacro_args: config.xacro_args.clone(),
            seed: config.seed,
            spec: config.spec.clone(),
            params: config.params.clone(),
            counters: counters.clone(),
            value: value.clone(),
        }
    }

    /// Writes the file atomically.
    /// The file ends with a checksum of everything before it, so that a damaged file (a flipped
    /// digit that still parses) is refused instead of silently evaluated.
    pub fn save(&self, path: &Path) -> Result<()> {
        let body = serde_json::to_string(self)
            .map_err(|e| Error::invalid(path, "-", format!("cannot serialise the policy: {e}")))?;
        let Some(open) = body.strip_suffix('}') else {
            return Err(Error::invalid(
                path,
                "-",
                "the policy did not serialise to an object",
            ));
        };
        let text = format!("{open},\"{CHECKSUM}\":\"{}\"}}", checksum(&body));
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
        let version = head.get("version");
        if version.and_then(serde_json::Value::as_u64) != Some(u64::from(VERSION)) {
            let found = match version {
                None => "missing".to_owned(),
                Some(serde_json::Value::String(s)) => format!("{s:?}, a string"),
                Some(v) => v.to_string(),
            };
            return Err(Error::invalid(
                path,
                "version",
                format!("{found}; this qnav reads version {VERSION} (the number)"),
            ));
        }
        let mut head = head;
        let stored = head
            .as_object_mut()
            .and_then(|o| o.remove(CHECKSUM))
            .map(|c| c.as_str().map(str::to_owned));
        let file: Self =
            serde_json::from_value(head).map_err(|e| Error::invalid(path, "-", e.to_string()))?;
        // Files from before the checksum have none; a file with one must match it. The checksum
        // covers the bytes `save` wrote before it, so a file stays valid when a later qnav adds a
        // field with a default; a file that was only re-formatted is checked against its content
        // written again as `save` writes it (every number reads back to the value it was written
        // from: `float_roundtrip`).
        if let Some(stored) = stored {
            let written = written_body(&text);
            let again = || serde_json::to_string(&file).map(|b| checksum(&b));
            let matches = stored.as_deref().is_some_and(|s| {
                written.is_some_and(|b| checksum(&b) == s) || again().is_ok_and(|c| c == s)
            });
            if !matches {
                return Err(Error::invalid(
                    path,
                    CHECKSUM,
                    "the content does not match its checksum: the file was damaged or edited; \
                     train again, or delete the checksum field to load an edited file anyway",
                ));
            }
        }
        file.spec.validate().map_err(|e| e.in_file(path, "spec"))?;
        // Its fields are named from the file's top already (`params.alpha`).
        file.params.validate().map_err(|e| e.in_file(path, "-"))?;
        file.spec
            .check_value(&file.value)
            .map_err(|e| e.in_file(path, "-"))?;
        Ok(file)
    }
}
