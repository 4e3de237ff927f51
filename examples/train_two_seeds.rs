//! Trains color-RLPR in `office` with two seeds in parallel and evaluates each final policy in
//! the landmark-free `office`, through the library alone (no command line):
//!
//! ```text
//! cargo run --release --example train_two_seeds -- runs/example
//! ```

use qnav::{
    EvalConfig, PolicyFile, ReprKind, SeedsOptions, TrainConfig, evaluate, seed_runs, train_seeds,
};
use std::path::PathBuf;

fn main() -> qnav::Result<()> {
    let out = std::env::args_os()
        .nth(1)
        .map_or_else(|| PathBuf::from("runs/example"), PathBuf::from);
    let base = TrainConfig {
        episodes: 1500,
        ..TrainConfig::paper("office", ReprKind::ColorRlpr)?
    };
    let runs = seed_runs(&base, &[0, 1], &out);
    let options = SeedsOptions {
        // Continue runs that a previous invocation left, instead of refusing them.
        resume: true,
        ..SeedsOptions::default()
    };
    for (run, s) in train_seeds(&runs, &options)? {
        let policy = PolicyFile::load(&run.dir.join("policy.qnav"))?;
        let mut eval = EvalConfig::for_run(&s.config)?;
        let with = evaluate(&policy, &eval)?.test;
        eval.landmarks = false;
        let without = evaluate(&policy, &eval)?.test;
        println!(
            "{}: {}/{} reach the goal with landmarks, {}/{} without ({} collide)",
            s.name, with.successes, with.runs, without.successes, without.runs, without.collisions
        );
    }
    Ok(())
}
