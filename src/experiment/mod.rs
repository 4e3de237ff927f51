//! Protocols that run the simulator end to end and produce result files.

pub mod drive;
