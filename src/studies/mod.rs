//! The studies qnav runs as sweeps: the paper's Section 5 ([`reproduce`]), transfer to other
//! dynamics, robots and sensing ([`transfer`]), and one training set-up over several seeds
//! ([`seeds`]).

pub mod reproduce;
pub mod seeds;
pub mod transfer;
