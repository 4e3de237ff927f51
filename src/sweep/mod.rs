//! Sweeps: many cells of runs on disk, split into shards, merged from what is on disk.

pub mod cells;
pub mod pool;
pub mod record;
pub mod shard;

/// Progress of a sweep in work units (a study says what a unit is: for a reproduction a training
/// episode is one and an evaluation 50), with its training runs and evaluations counted apart.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Work {
    /// Units done (finished cells count from the start).
    pub done: u64,
    /// Units in all.
    pub total: u64,
    /// Training runs finished, of `trainings`.
    pub trained: usize,
    /// Training runs.
    pub trainings: usize,
    /// Evaluations finished, of `evals`.
    pub evaluated: usize,
    /// Evaluations.
    pub evals: usize,
}
