//! qnav: qualitative spatial navigation with reinforcement learning.
#![doc = include_str!("../README.md")]
#![warn(missing_docs)]

pub mod bundled;
pub mod cli;
pub mod env;
pub mod error;
pub mod experiment;
pub mod geom;
pub mod learn;
pub mod plot;
pub mod record;
pub mod repr;
pub mod rng;
pub mod robot;
pub mod sensors;
pub mod sim;
pub mod tiles;
pub mod world;

pub use error::{Error, Result};
