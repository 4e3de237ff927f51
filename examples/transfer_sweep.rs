//! A transfer study through the library alone: trains color-GRLPR and color-RLPR in `office`
//! (two seeds each), then sweeps the action noise of the test dynamics and prints each
//! representation's success with its interval over policies. The same as
//! `qnav transfer --policy ... --sweep translation_noise_frac=0,0.2,0.4`:
//!
//! ```text
//! cargo run --release --example transfer_sweep -- runs/transfer-example
//! ```

use qnav::{
    ReprKind, SeedsOptions, Sweep, SweepOptions, TrainConfig, TransferConfig, seed_runs,
    train_seeds, transfer,
};
use std::path::PathBuf;

fn main() -> qnav::Result<()> {
    let out = std::env::args_os()
        .nth(1)
        .map_or_else(|| PathBuf::from("runs/transfer-example"), PathBuf::from);
    let mut policies = Vec::new();
    for kind in [ReprKind::ColorGrlpr, ReprKind::ColorRlpr] {
        let base = TrainConfig {
            episodes: 3000,
            ..TrainConfig::paper("office", kind)?
        };
        let runs = seed_runs(&base, &[0, 1], &out.join(kind.name()));
        let options = SeedsOptions {
            resume: true,
            ..SeedsOptions::default()
        };
        train_seeds(&runs, &options)?;
        policies.extend(runs.iter().map(|r| r.dir.join("best-policy.qnav")));
    }
    let study = TransferConfig {
        sweeps: vec![Sweep::parse("translation_noise_frac=0,0.2,0.4")?],
        ..TransferConfig::new(policies)
    };
    // One process runs every cell (a batch task would pass its `Shard` in the options).
    let options = SweepOptions {
        threads: Some(2),
        ..SweepOptions::default()
    };
    let summary = transfer(&study, &out.join("study"), &options)?.complete()?;
    for g in &summary.groups {
        println!(
            "{} at translation_noise_frac {}: {} reach the goal",
            g.setting.repr.name(),
            g.setting.values[0],
            g.success
        );
    }
    Ok(())
}
