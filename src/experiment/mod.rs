//! Protocols that run the simulator end to end and produce result files.

pub mod agent;
pub mod bench;
pub mod cluster;
pub mod curve;
pub mod drive;
pub mod eval;
pub mod figures;
pub mod inspect;
pub mod observe;
pub mod policy_file;
pub mod record_every;
pub mod reproduce;
pub mod run_lock;
pub mod seeds;
pub mod setup;
pub mod shard;
pub mod stats;
pub mod stop;
pub mod summary;
pub mod sweep;
pub mod train;
pub mod transfer;
