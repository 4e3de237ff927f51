//! qnav: qualitative spatial navigation with reinforcement learning.
#![doc = include_str!("../README.md")]
#![warn(missing_docs)]

pub mod agent;
pub mod bench;
pub mod bundled;
#[doc(hidden)] // the `qnav` binary's; use the library's modules from code
pub mod cli;
pub mod env;
pub mod error;
pub mod geom;
pub mod learn;
pub mod plot;
pub mod record;
pub mod repr;
pub mod rng;
pub mod robot;
pub mod run;
pub mod sensors;
pub mod sim;
pub mod stats;
pub mod studies;
pub mod sweep;
pub mod tiles;
pub mod world;

pub use error::{Error, Result};

// The front door: what a library user needs to step an environment, train and run studies, at
// the root; the modules hold the rest.
pub use agent::episode::{draw_start, random_start_space};
pub use agent::setup::{AgentSpec, build_env};
pub use bundled::{ROBOTS, WORLDS, robot as load_robot, world as load_world};
pub use env::{EnvConfig, EpisodeObserver, NavEnv, NullObserver, Outcome, Step, episode_seed};
pub use geom::Pose2;
pub use learn::QLambdaParams;
pub use repr::{Encoded, Encoding, ObsKey, ReprConfig, ReprKind, SegmentSource};
pub use robot::DiffDrive;
pub use run::config::TrainConfig;
pub use run::eval::{EvalConfig, EvalResult, Evaluation, evaluate};
pub use run::observe::{ObserveConfig, Observed, observe_at};
pub use run::policy_file::PolicyFile;
pub use run::stop::StopToken;
pub use run::summary::Summary;
pub use run::train::{Progress, TrainOptions, train};
pub use sensors::SensorConfig;
pub use sim::{ActionSpec, BackendKind, BasicAction, DynamicsProfile};
pub use studies::reproduce::{ReproduceConfig, reproduce};
pub use studies::seeds::{SeedRun, SeedsOptions, seed_runs, train_seeds};
pub use studies::transfer::{Sweep, TransferConfig, transfer};
pub use sweep::SweepOptions;
pub use world::World;
pub use world::free_space::FreeSpace;
