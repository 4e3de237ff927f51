//! An agent in its environment: what a policy must be run with and building its environment
//! ([`setup`]), and the learning agent's episodes, training and greedy ([`episode`]).

pub mod episode;
pub mod setup;
