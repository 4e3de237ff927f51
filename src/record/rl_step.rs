//! `/rl/step`: one qualitative action of a learner as JSON, so that Foxglove's plot and raw
//! message panels (and any JSON tool) read it without a schema compiler. Times are Foxglove's
//! `{sec, nsec}` objects.

use crate::env::{Outcome, Step};
use crate::geom::Pose2;
use crate::repr::UNKNOWN_CODE;
use crate::sim::BasicAction;
use crate::world::LandmarkId;
use serde::Serialize;
use serde_json::{Value, json};

/// The schema's name.
pub const SCHEMA_NAME: &str = "qnav.RlStep";

/// The JSON Schema of `/rl/step` messages.
pub fn json_schema() -> String {
    let number = json!({"type": "number"});
    let schema = json!({
        "$schema": "http://json-schema.org/draft-07/schema#",
        "title": SCHEMA_NAME,
        "description": "One qualitative action: a basic action repeated until the observation changed or the episode ended.",
        "type": "object",
        "required": ["timestamp", "episode", "step", "action", "basic_action", "repeats",
                     "basic_actions", "reward", "return", "q_values", "observation", "outcome",
                     "terminated", "truncated", "pose"],
        "properties": {
            "timestamp": {
                "type": "object",
                "required": ["sec", "nsec"],
                "properties": {"sec": {"type": "integer"}, "nsec": {"type": "integer"}}
            },
            "episode": {"type": "integer", "description": "Episode number in its run"},
            "step": {"type": "integer", "description": "Qualitative actions so far in the episode, this one included"},
            "action": {"type": "integer", "description": "The learner's action index"},
            "basic_action": {"type": "string", "enum": ["forward", "left", "right"]},
            "repeats": {"type": "integer", "description": "Basic actions this qualitative action took"},
            "basic_actions": {"type": "integer", "description": "Basic actions so far in the episode"},
            "reward": number,
            "return": {"type": "number", "description": "Sum of rewards so far in the episode"},
            "q_values": {
                "description": "Action values of the state the action was chosen in, by basic action",
                "type": ["object", "null"],
                "additionalProperties": number
            },
            "observation": {
                "type": "object",
                "required": ["landmarks", "rlpr", "rlpr_bits"],
                "properties": {
                    "landmarks": {
                        "description": "Per landmark ray as the learner saw it: a landmark id, \"unknown\" (landmarks off), or null (nothing)",
                        "type": "array",
                        "items": {"type": ["integer", "string", "null"]}
                    },
                    "rlpr": {"type": "array", "items": {"type": "integer", "minimum": 0, "maximum": 1}},
                    "rlpr_bits": {"type": "string", "description": "psi'_b as tau'(R1..R6), a space, tau(R9..R13)"}
                }
            },
            "outcome": {"type": "string", "enum": ["running", "goal", "collision", "truncated"]},
            "terminated": {"type": "boolean"},
            "truncated": {"type": "boolean"},
            "pose": {
                "type": "object",
                "required": ["x_m", "y_m", "heading_deg"],
                "properties": {"x_m": number, "y_m": number, "heading_deg": number}
            }
        }
    });
    schema.to_string()
}

/// The episode so far, as the recorder counts it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EpisodeCount {
    /// Episode number in its run.
    pub episode: u64,
    /// Qualitative actions so far, this one included.
    pub step: u64,
    /// Basic actions so far.
    pub basic_actions: u64,
    /// Sum of rewards so far.
    pub return_so_far: f64,
}

#[derive(Serialize)]
struct Time {
    sec: u32,
    nsec: u32,
}

#[derive(Serialize)]
struct Message {
    timestamp: Time,
    episode: u64,
    step: u64,
    action: usize,
    basic_action: &'static str,
    repeats: usize,
    basic_actions: u64,
    reward: f64,
    #[serde(rename = "return")]
    return_so_far: f64,
    q_values: Option<serde_json::Map<String, Value>>,
    observation: Observation,
    outcome: Outcome,
    terminated: bool,
    truncated: bool,
    pose: PoseJson,
}

#[derive(Serialize)]
struct Observation {
    landmarks: Vec<Value>,
    rlpr: [u8; 11],
    rlpr_bits: String,
}

#[derive(Serialize)]
struct PoseJson {
    x_m: f64,
    y_m: f64,
    heading_deg: f64,
}

/// Writes one `/rl/step` message into `buf` (cleared first).
#[allow(clippy::too_many_arguments)] // the parts of one message, each from a different owner
pub fn write(
    buf: &mut Vec<u8>,
    now_ns: u64,
    count: EpisodeCount,
    action: usize,
    q: Option<&[f64]>,
    step: &Step,
    pose: &Pose2,
) -> serde_json::Result<()> {
    let basic = BasicAction::ALL[action.min(BasicAction::ALL.len() - 1)];
    let q_values = q.map(|q| {
        q.iter()
            .enumerate()
            .map(|(i, v)| {
                let name = BasicAction::ALL
                    .get(i)
                    .map_or_else(|| format!("action-{i}"), |a| a.name().to_owned());
                (name, json!(v))
            })
            .collect()
    });
    let ts = super::convert::timestamp(now_ns);
    let msg = Message {
        timestamp: Time {
            sec: ts.sec(),
            nsec: ts.nsec(),
        },
        episode: count.episode,
        step: count.step,
        action,
        basic_action: basic.name(),
        repeats: step.basic_actions,
        basic_actions: count.basic_actions,
        reward: step.reward,
        return_so_far: count.return_so_far,
        q_values,
        observation: Observation {
            landmarks: step
                .encoding
                .landmarks
                .iter()
                .map(|l| reading(*l))
                .collect(),
            rlpr: step.encoding.rlpr.to_array(),
            rlpr_bits: step.encoding.rlpr.to_string(),
        },
        outcome: step.outcome,
        terminated: step.terminated,
        truncated: step.truncated,
        pose: PoseJson {
            x_m: pose.x_m,
            y_m: pose.y_m,
            heading_deg: pose.heading_rad.to_degrees(),
        },
    };
    buf.clear();
    serde_json::to_writer(buf, &msg)
}

fn reading(l: Option<LandmarkId>) -> Value {
    match l {
        None => Value::Null,
        Some(UNKNOWN_CODE) => json!("unknown"),
        Some(id) => json!(id),
    }
}
