//! Recordings of runs as MCAP files that open in Foxglove with no set-up, and (with the `live`
//! feature) the same topics served live over the Foxglove WebSocket protocol.
//!
//! A [`Recorder`] is an [`EpisodeObserver`](crate::env::EpisodeObserver): a run shows it every
//! episode start, basic action and qualitative action, and it writes Foxglove's well-known
//! schemas (protobuf) on the topics of [`Topic`], plus `/rl/step` as JSON, to its sinks. Every
//! time is simulation time (see [`recorder`]), so the same seed gives the same file, byte for
//! byte. [`repair`] rewrites a file that was cut short (a killed run) or damaged into a complete one,
//! keeping every intact chunk. This module is the only one that imports `mcap`, `zstd` and
//! `foxglove`.

pub mod convert;
pub mod frame;
#[cfg(feature = "live")]
pub mod live;
pub mod mcap_file;
mod path;
pub mod recorder;
mod repair;
pub mod rl_step;
pub mod scene;
pub mod setup;
pub mod sink;
pub mod topics;

pub use mcap_file::{McapSink, MemoryFile};
pub use path::TRAJECTORY_MAX_POSES;
pub use recorder::{Recorder, RecordingStats, TopicStats};
pub use repair::{Damage, MAX_CHUNK_BYTES, MAX_RECORD_BYTES, RepairReport, repair};
pub use setup::{RecordingSetup, RunKind};
pub use sink::Sink;
pub use topics::{EPISODE_GAP_NS, EPOCH_NS, Schema, Topic};
