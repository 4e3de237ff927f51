//! `qnav eval`: greedy runs of a saved policy from every start of a world.

use crate::env::NullObserver;
use crate::error::Result;
use crate::record::{RecordingSetup, RunKind};
use crate::run::eval::{EvalConfig, Evaluation};
use crate::run::policy_file::PolicyFile;
use clap::Args;
use std::path::PathBuf;

/// A saved policy and where and how to run it: shared by `qnav eval` and `qnav inspect`.
#[derive(Debug, Args)]
pub struct PolicyRunArgs {
    /// The policy file (policy.qnav or best-policy.qnav of a training run).
    #[arg(long)]
    pub policy: PathBuf,
    /// World file or bundled name (default: the one it was trained in).
    #[arg(long)]
    pub world: Option<String>,
    /// Robot URDF or bundled name (default: the one it was trained with).
    #[arg(long)]
    pub robot: Option<String>,
    /// Values for the robot description's xacro arguments (default: those it was trained with,
    /// unless --robot is given).
    #[command(flatten)]
    pub xacro: super::XacroArgFlags,
    /// Landmarks: on, or off (every reading the unknown colour).
    #[arg(long, value_enum, default_value_t = super::OnOff::On)]
    pub landmarks: super::OnOff,
    /// Run without a goal: runs end only by collision or the action cap.
    #[arg(long)]
    pub no_goal: bool,
    /// Basic actions per run at most (default: the policy's episode cap).
    #[arg(long)]
    pub max_actions: Option<usize>,
    /// Backend and dynamics.
    #[command(flatten)]
    pub physics: super::PhysicsArgs,
    /// Seed for the runs' noise.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
}

impl PolicyRunArgs {
    /// The policy, the world's name and the evaluation's configuration.
    pub fn load(&self) -> Result<(PolicyFile, String, EvalConfig)> {
        let policy = PolicyFile::load(&self.policy)?;
        let world_name = self.world.clone().unwrap_or_else(|| policy.world.clone());
        if self.max_actions == Some(0) {
            return Err(crate::Error::usage(
                "--max-actions",
                "0; expected at least 1",
            ));
        }
        let (world, regions) =
            crate::bundled::world_annotated(&world_name).map_err(|e| match (&self.world, e) {
                // The policy's own world, by a path that does not lead there from here.
                (None, crate::Error::Config { message, .. }) => crate::Error::invalid(
                    &self.policy,
                    "world",
                    format!("{message}; give the world with --world"),
                ),
                (_, e) => e,
            })?;
        let config = EvalConfig {
            world,
            regions,
            robot: self.robot.clone().unwrap_or_else(|| policy.robot.clone()),
            // A policy's robot is the one it was trained with, arguments and all; another
            // --robot or any --xacro-arg starts from the file's defaults instead.
            xacro_args: if self.robot.is_none() && self.xacro.xacro_arg.is_empty() {
                policy.xacro_args.clone()
            } else {
                self.xacro.args()?
            },
            backend: self.physics.backend,
            dynamics: self.physics.profile()?,
            landmarks: self.landmarks.is_on(),
            goal: !self.no_goal,
            max_basic_actions: self.max_actions,
            seed: self.seed,
        };
        Ok((policy, world_name, config))
    }
}

/// Arguments of `qnav eval`.
#[derive(Debug, Args)]
#[command(
    after_help = "Example: qnav eval --policy runs/grlpr/policy.qnav --world corridors --landmarks off --no-goal --svg runs.svg --mcap runs.mcap"
)]
pub struct EvalArgs {
    /// The policy and where to run it.
    #[command(flatten)]
    pub run: PolicyRunArgs,
    /// Print JSON.
    #[arg(long)]
    pub json: bool,
    /// Draw the trajectories on the world as SVG (over the occupancy-grid map an imported world
    /// came from; a PNG beside an .svg).
    #[arg(long)]
    pub svg: Option<PathBuf>,
    /// Recording (every run from every start, one after another) and live view.
    #[command(flatten)]
    pub record: super::sim::RecordArgs,
}

/// Runs `qnav eval`.
pub fn run(a: EvalArgs) -> Result<()> {
    let (policy, world_name, config) = a.run.load()?;
    let world = config.world.clone();
    let evaluation = Evaluation::new(&policy, &config)?;
    let mut recorder = a.record.recorder(|| {
        Ok(RecordingSetup::for_env(
            evaluation.env(),
            RunKind::Evaluation,
        ))
    })?;
    let mut null = NullObserver;
    let stop = super::stop_on_signal();
    let mut evaluation = evaluation.stop_on(&stop);
    let r = evaluation.run(match recorder.as_mut() {
        Some(r) => r,
        None => &mut null,
    });
    let r = super::sim::finish_recording(recorder, &a.record, r)?;
    if stop.requested() {
        return Err(crate::Error::Interrupted {
            message: format!(
                "{} of {} runs done; no figure or JSON written",
                r.test.runs,
                world.starts.len()
            ),
        });
    }
    let t = &r.test;
    if a.json {
        let runs: Vec<serde_json::Value> = t
            .per_run
            .iter()
            .enumerate()
            .map(|(i, run)| {
                let s = world.starts[i];
                serde_json::json!({
                    "start": i,
                    "pose": [s.x_m, s.y_m, s.heading_rad.to_degrees()],
                    "outcome": run.outcome,
                    "qualitative_actions": run.qualitative_actions,
                    "basic_actions": run.basic_actions,
                })
            })
            .collect();
        let v = serde_json::json!({
            "policy": a.run.policy.display().to_string(),
            "repr": policy.spec.repr.kind.name(),
            "world": world.name,
            "landmarks": config.landmarks,
            "goal": config.goal,
            "backend": config.backend.name(),
            "runs": t.runs,
            "successes": t.successes,
            "collisions": t.collisions,
            "truncations": t.truncations,
            "mean_qualitative_actions": t.mean_qualitative_actions,
            "mean_basic_actions": t.mean_basic_actions,
            "per_run": runs,
        });
        outln!("{}", serde_json::to_string_pretty(&v).unwrap_or_default())?;
    } else {
        for (i, run) in t.per_run.iter().enumerate() {
            outln!(
                "start {i:>2}: {:<10} {:>4} qualitative / {:>5} basic actions",
                format!("{:?}", run.outcome).to_lowercase(),
                run.qualitative_actions,
                run.basic_actions
            )?;
        }
        outln!(
            "{} ({}) in {}: {}/{} reached the goal, {} collisions, {} truncated; mean {:.1} qualitative / {:.1} basic actions",
            a.run.policy.display(),
            policy.spec.repr.kind.name(),
            world.name,
            t.successes,
            t.runs,
            t.collisions,
            t.truncations,
            t.mean_qualitative_actions,
            t.mean_basic_actions
        )?;
    }
    if let Some(path) = &a.svg {
        let runs: Vec<_> = r
            .trajectories
            .into_iter()
            .zip(t.per_run.iter().map(|x| x.outcome))
            .collect();
        let caption = format!(
            "{} in {}{}{}: {}/{} goal (green), {} collisions (red), {} truncated (grey)",
            policy.spec.repr.kind.name(),
            world.name,
            if config.landmarks {
                ""
            } else {
                ", landmarks off"
            },
            if config.goal { "" } else { ", no goal" },
            t.successes,
            t.runs,
            t.collisions,
            t.truncations
        );
        // Over the occupancy-grid map an imported world came from, as `qnav world render` draws
        // it; a map that is gone leaves the trajectories on the walls alone, not the runs unsaved.
        let choice = super::world::MapChoice::Recorded;
        let under = super::world::backdrop(&world_name, &world, &choice).unwrap_or_else(|e| {
            crate::error::note!("note: {e}; the trajectories are drawn without it");
            None
        });
        let shapes = crate::plot::trajectories::trajectory_shapes(&runs);
        super::world::write_picture(path, &world, under.as_ref(), &shapes, caption)?;
    }
    Ok(())
}
