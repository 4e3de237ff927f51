//! Protocols that run the simulator end to end and produce result files.

pub mod agent;
pub mod bench;
pub mod drive;
pub mod eval;
pub mod inspect;
pub mod policy_file;
pub mod setup;
pub mod train;
