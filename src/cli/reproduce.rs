//! `qnav reproduce`: the paper's Section 5 in one command.

use crate::cli::cluster::{BatchJob, Engine};
use crate::error::{Error, Result};
use crate::sim::BackendKind;
use crate::studies::reproduce::protocol::Override;
use crate::studies::reproduce::{Part, ReproduceConfig, Reproduction, Results, Work};
use crate::sweep::shard::Shard;
use crate::sweep::{self, Outcome, SweepOptions};
use clap::Args;
use indicatif::ProgressBar;
use std::path::PathBuf;

/// Arguments of `qnav reproduce`.
#[derive(Debug, Args)]
#[command(
    after_help = "Runs what is missing and skips what is finished: the same command continues an interrupted reproduction, and a larger --seeds adds seeds to it. Episode counts are the paper's (15,000 in office, 40,000 for transfer, 200 for the early test); noise seeds, action caps, the test interval and the sweep are qnav's choices, listed in the report.\n\nExample: qnav reproduce --out repro\n         qnav reproduce --out calibration --seeds 0..10\n         qnav reproduce --out quick --quick --only table1,fig8"
)]
pub struct ReproduceArgs {
    /// Output directory: REPORT.md, results.json, figures/, runs/, evals/.
    #[arg(long)]
    pub out: PathBuf,
    /// Training seeds of every representation (the paper ran 2): N (the seeds 0 to N-1) or A..B
    /// (the seeds A to B-1), as every command's --seeds [default: the pre-registered
    /// confirmation block 1000..1010; 1000..1002 with --quick]. 0..10 is the calibration block.
    #[arg(long, value_name = "N|A..B", value_parser = super::seed_list::parse)]
    pub seeds: Option<super::seed_list::Seeds>,
    /// Only these experiments (comma-separated).
    #[arg(long, value_enum, value_delimiter = ',')]
    pub only: Vec<Part>,
    /// Small episode counts, through the same code: to try it, and for CI.
    #[arg(long)]
    pub quick: bool,
    /// The protocol: every parameter of every run, each the paper's or qnav's with its reason
    /// (a bundled name, or a TOML file like protocols/paper.toml).
    #[arg(long, value_name = "NAME|FILE", default_value = "paper")]
    pub protocol: String,
    /// Replace one entry of the protocol, KEY=VALUE (repeatable), like
    /// spec.actions.turn_deg=10; recorded in --out, which then holds only runs with it.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
    /// Backend of every run (the same as --set backend=B) [default: the protocol's, planar].
    #[arg(long, value_enum)]
    pub backend: Option<BackendKind>,
    /// Where RLPR's segments come from in every run (the same as --set spec.repr.segments=S)
    /// [default: the protocol's, extracted].
    #[arg(long, value_enum)]
    pub segments: Option<crate::repr::SegmentSource>,
    /// A finished reproduction of the calibration block (--seeds 0..10, every other setting
    /// this one's): its verdicts are shown beside this run's, labelled, never counted as
    /// evidence.
    #[arg(long, value_name = "DIR")]
    pub calibration: Option<PathBuf>,
    /// A finished reproduction of the calibration block with one calibrated parameter at another
    /// value (--seeds 0..10 and --set KEY=VALUE, every other setting this one's), repeatable: the
    /// report's sensitivity table gives every claim's verdict under each, never as evidence.
    #[arg(long, value_name = "DIR")]
    pub sensitivity: Vec<PathBuf>,
    /// Runs at once (default: one per core).
    #[arg(long, value_name = "N")]
    pub threads: Option<usize>,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
    /// Run only shard K of N: the training runs i of the canonical order with i mod N = K, each
    /// with the evaluations of its policies.
    #[arg(long, value_name = "K/N")]
    pub shard: Option<String>,
    /// Shards in all, with this process's index from the batch system: SLURM_ARRAY_TASK_ID or
    /// JOB_COMPLETION_INDEX. (A task of a whole Slurm array 0-(N-1) needs neither flag.)
    #[arg(long, value_name = "N")]
    pub shards: Option<usize>,
    /// Run nothing: write the results from the cells in --out, or list the missing ones with the
    /// shards to run again.
    #[arg(long, conflicts_with_all = ["shard", "emit"])]
    pub merge: bool,
    /// Run nothing: write a job file into --out that runs this reproduction on a batch system as
    /// --shards N tasks (default: one per training run).
    #[arg(long, value_enum, conflicts_with = "shard")]
    pub emit: Option<Engine>,
    /// The job's name (--emit).
    #[arg(long, default_value = "qnav-reproduce")]
    pub job_name: String,
    /// The container image with qnav on its PATH (--emit k8s).
    #[arg(long, default_value = "qnav:latest")]
    pub image: String,
    /// The ReadWriteMany PersistentVolumeClaim the pods share --out on (--emit k8s).
    #[arg(long, default_value = "qnav-sweeps")]
    pub claim: String,
}

/// The arguments after `qnav` that run `config` again (without --out and the shard flags).
fn command_args(config: &ReproduceConfig) -> Vec<String> {
    let parts: Vec<&str> = config.parts.iter().map(|p| p.name()).collect();
    let mut args: Vec<String> = [
        "reproduce",
        "--seeds",
        &crate::studies::reproduce::blocks::describe(&config.seeds),
        "--only",
        &parts.join(","),
        "--protocol",
        &config.protocol,
    ]
    .map(str::to_owned)
    .to_vec();
    for o in &config.overrides {
        args.extend(["--set".to_owned(), o.text()]);
    }
    if config.quick {
        args.push("--quick".into());
    }
    args
}

/// The command line REPORT.md names as the one that reproduces it.
pub(crate) fn report_command(config: &ReproduceConfig, out: &std::path::Path) -> String {
    let sets: String = (config.overrides.iter())
        .map(|o| format!(" --set {}", o.text()))
        .collect();
    // A reproduction of some experiments names them: run again without, it would run them all.
    let only = if config.parts == crate::studies::reproduce::Part::ALL {
        String::new()
    } else {
        let names: Vec<&str> = config.parts.iter().map(|p| p.name()).collect();
        format!(" --only {}", names.join(","))
    };
    format!(
        "qnav reproduce --out {} --seeds {}{}{only} --protocol {}{sets}",
        out.display(),
        crate::studies::reproduce::blocks::describe(&config.seeds),
        if config.quick { " --quick" } else { "" },
        config.protocol,
    )
}

fn emit(a: &ReproduceArgs, config: &ReproduceConfig, engine: Engine) -> Result<()> {
    config.validate()?;
    let shards = match a.shards {
        Some(n) => n,
        None => config.plan()?.trainings.len(),
    };
    // Made by `emit`, once the job's values are checked: a refused job writes nothing.
    let out = std::path::absolute(&a.out).map_err(|e| Error::io(&a.out, e))?;
    let qnav = std::env::current_exe()
        .map_err(|e| Error::io("qnav", e))?
        .canonicalize()
        .map_err(|e| Error::io("qnav", e))?;
    let job = BatchJob {
        name: a.job_name.clone(),
        args: command_args(config),
        out: out.clone(),
        shards,
        cpus: a.threads.unwrap_or(1),
        qnav,
        image: a.image.clone(),
        claim: a.claim.clone(),
    };
    let path = job.emit(engine)?;
    match engine {
        Engine::Slurm => outln!(
            "wrote {}: {shards} array tasks; submit with `sbatch {}`; {} must be on a file system every node shares",
            path.display(),
            path.display(),
            out.display()
        ),
        Engine::K8s => outln!(
            "wrote {}: an Indexed Job of {shards} completions; start it with `kubectl apply -f {}`; its pods mount the claim {} at {} (see docs/cluster.md)",
            path.display(),
            path.display(),
            a.claim,
            crate::cli::cluster::K8S_MOUNT
        ),
    }
}

fn on_work(pb: &ProgressBar, w: Work) {
    pb.set_length(w.total);
    pb.set_position(w.done);
    pb.set_message(format!(
        "runs {}/{}, evaluations {}/{}",
        w.trained, w.trainings, w.evaluated, w.evals
    ));
}

/// The protocol's entries that --set, --backend and --segments replace, in that order.
fn overrides(a: &ReproduceArgs) -> Result<Vec<Override>> {
    let mut v = (a.set.iter())
        .map(|s| Override::parse(s).map_err(|e| super::as_error_of("--set", "reproduce.set", e)))
        .collect::<Result<Vec<_>>>()?;
    if let Some(b) = a.backend {
        v.push(Override::parse(&format!("backend={}", b.name()))?);
    }
    if let Some(s) = a.segments {
        v.push(Override::parse(&format!(
            "spec.repr.segments={}",
            s.name()
        ))?);
    }
    Ok(v)
}

/// Runs `qnav reproduce`.
pub fn run(a: ReproduceArgs) -> Result<()> {
    let mut parts = if a.only.is_empty() {
        Part::ALL.to_vec()
    } else {
        a.only.clone()
    };
    parts.sort();
    parts.dedup();
    let base = if a.quick {
        ReproduceConfig::quick()
    } else {
        ReproduceConfig::paper()
    };
    let config = ReproduceConfig {
        seeds: match a.seeds {
            Some(s) => s.at_most("--seeds", 100, "per representation")?,
            None => base.seeds,
        },
        parts,
        protocol: a.protocol.clone(),
        overrides: overrides(&a)?,
        ..base
    };
    // Before --emit, whose job would ask for 0 cores a task.
    if a.threads == Some(0) {
        return Err(Error::usage("--threads", "0; expected at least 1"));
    }
    // Before any cell runs: a wrong directory is found at once, not after the reproduction.
    let calibration = match &a.calibration {
        Some(dir) => Some(
            crate::studies::reproduce::Calibration::load(dir, &config)
                .map_err(|e| super::as_error_of("--calibration", "reproduce.calibration", e))?,
        ),
        None => None,
    };
    let sensitivity = a
        .sensitivity
        .iter()
        .map(|dir| {
            crate::studies::reproduce::Calibration::load_variant(dir, &config)
                .map_err(|e| super::as_error_of("--sensitivity", "reproduce.sensitivity", e))
        })
        .collect::<Result<Vec<_>>>()?;
    let study = |config: &ReproduceConfig| -> Result<Reproduction> {
        let study = Reproduction::new(config)?
            .with_command(report_command(config, &a.out))
            .with_sensitivity(sensitivity.clone());
        Ok(match &calibration {
            Some(c) => study.with_calibration(c.clone()),
            None => study,
        })
    };
    if let Some(engine) = a.emit {
        return emit(&a, &config, engine);
    }
    let outcome = if a.merge {
        let shards = super::merge_shards(a.shards, &a.out)?;
        Outcome::Complete(sweep::merge(&study(&config)?, &a.out, shards)?)
    } else {
        let shard = Shard::from_args(a.shard.as_deref(), a.shards)?;
        let pb = super::work_bar(
            a.quiet,
            "reproduce [{bar:40}] {percent:>3}%  {elapsed_precise} (about {eta} left)  {msg}",
        );
        let options = SweepOptions {
            threads: a.threads,
            shard,
            stop: super::stop_on_signal(),
            progress: Some(&|w| on_work(&pb, w)),
        };
        let result = study(&config).and_then(|study| sweep::run(&study, &a.out, &options));
        pb.finish();
        result?.outcome
    };
    report_outcome(&outcome, &a.out)
}

/// Tells what a reproduction (or one shard of it, or a merge) left in `out`.
pub(crate) fn report_outcome(outcome: &Outcome<Box<Results>>, out: &std::path::Path) -> Result<()> {
    match outcome {
        Outcome::Complete(results) => {
            let parts: Vec<&str> = results.settings.parts.iter().map(|p| p.name()).collect();
            outln!(
                "reproduced {} with seeds {} ({} block) -> {}",
                parts.join(", "),
                crate::studies::reproduce::blocks::describe(&results.settings.seeds),
                results.block.name(),
                out.join("REPORT.md").display()
            )
        }
        Outcome::Waiting { missing, cells } => {
            super::waiting(missing.len(), *cells, &out.join("REPORT.md"), out)
        }
        Outcome::Stopped => Err(Error::Interrupted {
            message: "every finished cell is kept and an unfinished training run is committed at \
                      its last episode; run the same command again to continue"
                .into(),
        }),
    }
}
