//! Sweeps: many cells of runs on disk, split into shards, merged from what is on disk.

pub mod record;
pub mod shard;
