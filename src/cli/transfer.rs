//! `qnav transfer`: learned policies under other dynamics, robots, backends and sensing.

use crate::error::Result;
use crate::sim::BackendKind;
use crate::sim::randomize::Randomize;
use crate::studies::transfer::table::Summary;
use crate::studies::transfer::train_grid::TrainGrid;
use crate::studies::transfer::{Sweep, TransferConfig, expand_worlds, merge, transfer};
use crate::sweep::shard::Shard;
use crate::sweep::{Outcome, SweepOptions};
use clap::Args;
use std::path::PathBuf;

/// Arguments of `qnav transfer`.
#[derive(Debug, Args)]
#[command(
    after_help = "Every combination of --policy, --world, --backend, --robot, --dynamics, the --sweep values and the noise seeds is one cell: a greedy run from every start. Finished cells are kept in DIR/cells, so the same command continues a study. Policies trained under different dynamics give the train-under/test-under matrix (DIR/figures/matrix-REPR.svg); --train-profiles trains them first (on the first --backend), with --train-randomize also under randomised dynamics.\n\nExample: qnav transfer --train-profiles ideal,paper,noisy --train-randomize wheel_slip_frac=0..0.3 --test-profiles ideal,paper,noisy,slippery --backend planar,full --out matrix\n         qnav transfer --policy runs/grlpr/seed-*/policy.qnav --policy runs/rlpr/seed-*/policy.qnav --sweep translation_noise_frac=0,0.1,0.2,0.4 --backend planar,full --seeds 3 --out transfer"
)]
pub struct TransferArgs {
    /// Policy files (repeatable; several training seeds per representation give intervals over
    /// policies).
    #[arg(long, num_args = 1.., required_unless_present = "train_profiles")]
    pub policy: Vec<PathBuf>,
    /// Train policies under each of these profiles first, for a train-under/test-under matrix
    /// (DIR/train; their best policies join --policy).
    #[arg(long, value_delimiter = ',', value_name = "PROFILES")]
    pub train_profiles: Vec<String>,
    /// Representations trained for the matrix.
    #[arg(long, value_enum, value_delimiter = ',', default_value = "color-grlpr")]
    pub train_repr: Vec<crate::repr::ReprKind>,
    /// Training seeds per profile and representation: N (the seeds 0 to N-1) or A..B (the
    /// seeds A to B-1), as every command's --seeds.
    #[arg(long, value_name = "N|A..B", default_value = "3", value_parser = super::seed_list::parse)]
    pub train_seeds: super::seed_list::Seeds,
    /// Episodes per training run.
    #[arg(long, default_value_t = crate::run::config::TrainConfig::EPISODES)]
    pub train_episodes: u64,
    /// World the matrix's policies are trained in.
    #[arg(long, default_value = "office")]
    pub train_world: String,
    /// Also train each profile with these fields drawn per episode, FIELD=LO..HI (repeatable):
    /// rows "PROFILE~randomized" of the matrix.
    #[arg(long, value_name = "FIELD=LO..HI")]
    pub train_randomize: Vec<String>,
    /// Worlds to test in (default: each policy's own): names, files, a directory (each .toml in
    /// it), or generated:KIND:K (the K worlds generated-KIND-0.. of `qnav world generate`).
    #[arg(long, value_delimiter = ',')]
    pub world: Vec<String>,
    /// Test profiles the swept fields are set on: names from robots/dynamics.toml or .toml files.
    #[arg(
        long,
        alias = "test-profiles",
        value_delimiter = ',',
        default_value = "paper"
    )]
    pub dynamics: Vec<String>,
    /// A dynamics field and its values, FIELD=V1,V2,... (repeatable: a grid).
    #[arg(long, value_name = "FIELD=V1,V2")]
    pub sweep: Vec<String>,
    /// Backends.
    #[arg(long, value_enum, value_delimiter = ',', default_value = "planar")]
    pub backend: Vec<BackendKind>,
    /// Robots to run the policies on (default: each policy's own).
    #[arg(long, value_delimiter = ',')]
    pub robot: Vec<String>,
    /// Noise seeds of every cell: N (the seeds 0 to N-1) or A..B (the seeds A to B-1), as every
    /// command's --seeds.
    #[arg(long, value_name = "N|A..B", default_value = "3", value_parser = super::seed_list::parse)]
    pub seeds: super::seed_list::Seeds,
    /// Landmarks: on, or off.
    #[arg(long, value_enum, default_value_t = super::OnOff::On)]
    pub landmarks: super::OnOff,
    /// No goal: a run ends by collision or at the action cap (as in the paper's Fig. 8/9); the
    /// study measures collisions and the share of the world explored.
    #[arg(long)]
    pub no_goal: bool,
    /// Basic actions per run at most (default: each policy's episode cap).
    #[arg(long)]
    pub max_actions: Option<usize>,
    /// Output directory: transfer.csv, summary.json, figures/, cells/.
    #[arg(long)]
    pub out: PathBuf,
    /// Cells at once (default: one per core).
    #[arg(long, value_name = "N")]
    pub threads: Option<usize>,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
    /// Run only shard K of N: the units i of the study's order with i mod N = K (the matrix's
    /// training runs, each with its policy's evaluations, then each evaluation of --policy).
    #[arg(long, value_name = "K/N")]
    pub shard: Option<String>,
    /// Shards in all, with this process's index from the batch system: SLURM_ARRAY_TASK_ID or
    /// JOB_COMPLETION_INDEX.
    #[arg(long, value_name = "N")]
    pub shards: Option<usize>,
    /// Run nothing: write the table, summary and figures from the cells in --out, or list the
    /// missing ones with the shards to run again.
    #[arg(long, conflicts_with = "shard")]
    pub merge: bool,
}

/// Runs `qnav transfer`.
pub fn run(a: TransferArgs) -> Result<()> {
    if a.threads == Some(0) {
        return Err(crate::Error::usage("--threads", "0; expected at least 1"));
    }
    if a.max_actions == Some(0) {
        return Err(crate::Error::usage(
            "--max-actions",
            "0; expected at least 1",
        ));
    }
    // Named here, where the flag is known: the library names the profile list `dynamics`.
    for p in &a.train_profiles {
        crate::sim::DynamicsProfile::resolve(p)
            .map_err(|e| super::as_error_of("--train-profiles", "dynamics", e))?;
    }
    if a.train_episodes == 0 {
        return Err(crate::Error::usage(
            "--train-episodes",
            "0; expected at least 1",
        ));
    }
    let sweeps = a
        .sweep
        .iter()
        .map(|s| Sweep::parse(s).map_err(|e| super::as_error_of("--sweep", "transfer.sweep", e)))
        .collect::<Result<Vec<_>>>()?;
    let config = TransferConfig {
        policies: a
            .policy
            .iter()
            .map(|p| std::path::absolute(p).unwrap_or_else(|_| p.clone()))
            .collect(),
        worlds: expand_worlds(&a.world)
            .map_err(|e| super::as_error_of("--world", "transfer.worlds", e))?,
        profiles: a.dynamics.clone(),
        sweeps,
        backends: a.backend.clone(),
        robots: a.robot.clone(),
        noise_seeds: a.seeds.at_most("--seeds", 1000, "per cell")?,
        landmarks: a.landmarks.is_on(),
        goal: !a.no_goal,
        max_basic_actions: a.max_actions,
        train: (!a.train_profiles.is_empty())
            .then(|| -> Result<TrainGrid> {
                Ok(TrainGrid {
                    world: a.train_world.clone(),
                    reprs: a.train_repr.clone(),
                    profiles: a.train_profiles.clone(),
                    randomize: Randomize::parse_all(&a.train_randomize)
                        .map_err(|e| super::as_error_of("--train-randomize", "randomize", e))?,
                    seeds: a
                        .train_seeds
                        .at_most("--train-seeds", 1000, "per profile")?,
                    episodes: a.train_episodes,
                    backend: a.backend.first().copied().unwrap_or(BackendKind::Planar),
                })
            })
            .transpose()?,
    };
    let outcome = if a.merge {
        let shards = super::merge_shards(a.shards, &a.out)?;
        Outcome::Complete(merge(&config, &a.out, shards)?)
    } else {
        let shard = Shard::from_args(a.shard.as_deref(), a.shards)?;
        let pb = super::work_bar(
            a.quiet,
            "transfer [{bar:40}] {pos}/{len} cells  {elapsed_precise} (about {eta} left)",
        );
        let options = SweepOptions {
            threads: a.threads,
            shard,
            stop: super::stop_on_signal(),
            progress: Some(&|w| {
                pb.set_length(w.evals as u64);
                pb.set_position(w.evaluated as u64);
            }),
        };
        let result = transfer(&config, &a.out, &options);
        pb.finish();
        result?
    };
    report_outcome(&outcome, &config, &a.out)
}

/// Tells what a study (or one shard of it, or a merge) left in `out`.
pub(crate) fn report_outcome(
    outcome: &Outcome<Box<Summary>>,
    config: &TransferConfig,
    out: &std::path::Path,
) -> Result<()> {
    let summary = match outcome {
        Outcome::Complete(s) => s,
        Outcome::Waiting { missing, cells } => {
            return super::waiting(missing.len(), *cells, &out.join("transfer.csv"), out);
        }
        Outcome::Stopped => {
            return Err(crate::Error::Interrupted {
                message: "every finished cell is kept; run the same command again to continue"
                    .into(),
            });
        }
    };
    for g in summary.groups.iter().chain(&summary.over_worlds) {
        let s = &g.setting;
        let values: Vec<String> = config
            .sweeps
            .iter()
            .zip(&s.values)
            .map(|(w, v)| format!(" {}={v}", w.field))
            .collect();
        let found = if config.goal {
            format!("{} reach the goal", g.success)
        } else {
            let explored = g.explored_over_policies.map_or(0.0, |e| e.mean);
            format!("{:.1} % of the world explored", 100.0 * explored)
        };
        outln!(
            "{} trained {} in {} on {} ({}) under {}{}: {found}, {:.1} % collide ({} policies)",
            s.repr.name(),
            s.trained_under,
            s.world,
            s.backend.name(),
            s.robot,
            s.profile,
            values.join(""),
            100.0 * g.collision.rate,
            g.policies
        )?;
    }
    outln!("-> {}", out.join("transfer.csv").display())?;
    Ok(())
}
