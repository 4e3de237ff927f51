//! qnav's integration tests, as one binary: each file beside this one is a module of it, so that
//! rapier2d, rapier3d and foxglove are linked once instead of once per file. Run one file's tests
//! with `cargo test --test main cli_train::`, the long learning checks with
//! `cargo test --release --test main -- --ignored`.

// Helpers outside #[test] functions unwrap too: a failed unwrap is a failed test.
#![allow(clippy::unwrap_used)]

mod common;

mod architecture;

mod angle_family;
mod backends_agree;
mod background;
mod cli;
mod cli_bench;
mod cli_train;
mod cli_values;
mod dynamics;
mod free_space;
mod full_backend;
mod fuzz;
mod issue_5_full_robot_frozen_after_reset;
mod learning;
mod learning_long;
mod library;
mod planar_shortcut;
mod record;
mod record_cli;
mod record_live;
mod reliability;
mod repr;
mod reproduce;
mod rlpr_golden;
mod rlpr_properties;
mod robot_urdf;
mod segments_agreement;
mod sensors;
mod sensors_extract;
mod shards;
mod sweep_files;
mod trajectory_measures;
mod transfer;
mod transfer_long;
mod transfer_worlds;
mod world_file;
mod world_generate;
mod world_import;
mod world_regions;
mod world_transform;
