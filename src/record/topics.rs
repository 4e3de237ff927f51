//! The topics of a recording, their schemas, and the frames they live in. Everything a layout or
//! a checker has to agree on is named here once.

use foxglove::Encode;
use foxglove::messages::{FrameTransforms, LaserScan, Log, PoseInFrame, PosesInFrame, SceneUpdate};

/// The world frame (REP 105): the walls, the goal, the trajectory.
pub const MAP_FRAME: &str = "map";
/// The odometry frame; `map -> odom` is the identity (ground truth, no drift).
pub const ODOM_FRAME: &str = "odom";
/// The robot frame: the ground point under the axle midpoint, x forward, y left.
pub const BASE_FRAME: &str = "base_link";

/// Log times start here, nanoseconds: a fixed epoch of one second, so that no time is zero and
/// Foxglove's timeline does not open on the Unix epoch itself.
pub const EPOCH_NS: u64 = 1_000_000_000;
/// Time left between two episodes of one recording, nanoseconds, so that they do not touch.
pub const EPISODE_GAP_NS: u64 = 1_000_000_000;

/// One topic of a recording.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Topic {
    /// `foxglove.FrameTransforms`: map -> odom -> base_link -> sensor (and the wheels in `full`).
    Tf,
    /// `foxglove.SceneUpdate`: every wall as a cube in its colour, with its landmark id.
    Walls,
    /// `foxglove.SceneUpdate`: the goal region.
    Goal,
    /// `foxglove.SceneUpdate`: the robot's footprint, locked to `base_link`.
    Robot,
    /// `foxglove.LaserScan` of the lidar (lines in a `foxglove.SceneUpdate` if its rays were
    /// not evenly spaced).
    Scan,
    /// `foxglove.SceneUpdate`: the landmark rays, coloured by what they saw.
    Landmarks,
    /// `foxglove.SceneUpdate`: the 13 RLPR regions, shaded by their bits, locked to the robot.
    Rlpr,
    /// `foxglove.PosesInFrame`: the episode's path so far.
    Trajectory,
    /// `foxglove.PoseInFrame`: the robot's pose.
    Pose,
    /// JSON: one qualitative action of a learner (see [`super::rl_step`]).
    RlStep,
    /// `foxglove.Log`: episode starts and ends, wall contacts.
    Log,
}

impl Topic {
    /// Every topic, in the order channels are declared.
    pub const ALL: [Topic; 11] = [
        Topic::Tf,
        Topic::Walls,
        Topic::Goal,
        Topic::Robot,
        Topic::Scan,
        Topic::Landmarks,
        Topic::Rlpr,
        Topic::Trajectory,
        Topic::Pose,
        Topic::RlStep,
        Topic::Log,
    ];

    /// The topic name.
    pub fn name(self) -> &'static str {
        match self {
            Topic::Tf => "/tf",
            Topic::Walls => "/scene/walls",
            Topic::Goal => "/scene/goal",
            Topic::Robot => "/scene/robot",
            Topic::Scan => "/scan",
            Topic::Landmarks => "/landmarks",
            Topic::Rlpr => "/rlpr",
            Topic::Trajectory => "/trajectory",
            Topic::Pose => "/pose",
            Topic::RlStep => "/rl/step",
            Topic::Log => "/log",
        }
    }

    /// The schema of the topic's messages; `/scan` depends on how the lidar's rays are laid out.
    pub fn schema(self, scan_as_lines: bool) -> Schema {
        match self {
            Topic::Tf => Schema::of::<FrameTransforms>(),
            Topic::Walls | Topic::Goal | Topic::Robot | Topic::Landmarks | Topic::Rlpr => {
                Schema::of::<SceneUpdate>()
            }
            Topic::Scan if scan_as_lines => Schema::of::<SceneUpdate>(),
            Topic::Scan => Schema::of::<LaserScan>(),
            Topic::Trajectory => Schema::of::<PosesInFrame>(),
            Topic::Pose => Schema::of::<PoseInFrame>(),
            Topic::RlStep => Schema {
                name: super::rl_step::SCHEMA_NAME.to_owned(),
                encoding: "jsonschema".to_owned(),
                data: super::rl_step::json_schema().into_bytes(),
                message_encoding: "json".to_owned(),
            },
            Topic::Log => Schema::of::<Log>(),
        }
    }
}

/// A channel's schema and message encoding, as MCAP and the Foxglove protocol declare them.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Schema {
    /// Schema name, like `foxglove.LaserScan`: Foxglove recognises its well-known schemas by it.
    pub name: String,
    /// Schema encoding: `protobuf` (a FileDescriptorSet) or `jsonschema`.
    pub encoding: String,
    /// The schema itself.
    pub data: Vec<u8>,
    /// Message encoding: `protobuf` or `json`.
    pub message_encoding: String,
}

impl Schema {
    /// The schema of one of Foxglove's well-known message types.
    pub fn of<T: Encode>() -> Self {
        // Every type in foxglove::messages has a schema; an empty one would still decode as bytes.
        let (name, encoding, data) = match T::get_schema() {
            Some(s) => (s.name, s.encoding, s.data.into_owned()),
            None => (String::new(), String::new(), Vec::new()),
        };
        Self {
            name,
            encoding,
            data,
            message_encoding: T::get_message_encoding(),
        }
    }
}
