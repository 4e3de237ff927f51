//! `qnav inspect`: what a policy's decisions are made of along its greedy runs.

use crate::error::Result;
use crate::run::inspect::inspect;
use clap::Args;

/// Arguments of `qnav inspect`.
#[derive(Debug, Args)]
#[command(
    after_help = "Example: qnav inspect --policy runs/corridors/best-policy.qnav --world unknown --landmarks off --no-goal --max-actions 1500"
)]
pub struct InspectArgs {
    /// The policy and where to run it.
    #[command(flatten)]
    pub run: super::eval::PolicyRunArgs,
    /// Print JSON.
    #[arg(long)]
    pub json: bool,
}

/// Runs `qnav inspect`.
pub fn run(a: InspectArgs) -> Result<()> {
    let (policy, world_name, config) = a.run.load()?;
    let i = inspect(&policy, &config)?;
    if a.json {
        let text = serde_json::to_string_pretty(&i).unwrap_or_default();
        outln!("{text}")?;
        return Ok(());
    }
    outln!(
        "{} ({}) in {world_name}{}{}: {} runs, {} reached the goal, {} collided",
        a.run.policy.display(),
        policy.spec.repr.kind.name(),
        if config.landmarks {
            ""
        } else {
            ", landmarks off"
        },
        if config.goal { "" } else { ", no goal" },
        i.runs,
        i.successes,
        i.collisions
    )?;
    outln!(
        "{} decisions: {:.1} % at an observation with nothing trained, {:.1} % with something untrained; {} runs met an unseen observation, {} collided on the action chosen there",
        i.decisions,
        100.0 * i.unseen,
        100.0 * i.partly_unseen,
        i.runs_meeting_unseen,
        i.collisions_after_unseen
    )?;
    if !i.tilings.is_empty() {
        outln!("tiling  trained  mean |w|  mean spread  agrees with the policy")?;
        for t in &i.tilings {
            outln!(
                "{:>6}  {:>6.1} %  {:>8.4}  {:>11.4}  {:>6.1} %",
                t.tiling,
                100.0 * t.trained,
                t.mean_abs_weight,
                t.mean_spread,
                100.0 * t.agrees
            )?;
        }
    }
    Ok(())
}
