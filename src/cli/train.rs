//! `qnav train`: Watkins Q(lambda) on a representation, with periodic greedy tests.

use crate::env::EnvConfig;
use crate::env::NavEnv;
use crate::error::{Error, Result};
use crate::experiment::eval::{EvalConfig, evaluate};
use crate::experiment::setup::AgentSpec;
use crate::experiment::train::{
    ClosingObserver, EpisodeRecorder, Progress, TrainConfig, run_name, train_recorded,
};
use crate::learn::QLambdaParams;
use crate::plot::curves::{Metric, read_curve, render_curves};
use crate::plot::trajectories::render_trajectories;
use crate::record::{Recorder, RecordingSetup, RunKind};
use crate::repr::{ReprConfig, ReprKind};
use crate::sensors::SensorConfig;
use clap::Args;
use indicatif::{MultiProgress, ProgressBar, ProgressStyle};
use rayon::prelude::*;
use std::path::{Path, PathBuf};

/// Arguments of `qnav train`.
#[derive(Debug, Args)]
#[command(
    after_help = "Example: qnav train --world office --repr color-grlpr --episodes 3000 --seeds 0..3 --out runs/grlpr --record-every 500 --mcap-dir runs/grlpr/mcap"
)]
pub struct TrainArgs {
    /// World file or bundled name.
    #[arg(long, default_value = "office")]
    pub world: String,
    /// Robot URDF or bundled name.
    #[arg(long, default_value = "diffbot")]
    pub robot: String,
    /// Representation: coordinates, color-only, color-distance, color-rlpr, color-grlpr, near-rlpr.
    #[arg(long, default_value = "color-grlpr")]
    pub repr: String,
    /// Training episodes.
    #[arg(long, default_value_t = 3000)]
    pub episodes: u64,
    /// Seed of the run.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Several seeds A..B (B excluded), run in parallel into OUT/seed-K.
    #[arg(long, conflicts_with = "seed")]
    pub seeds: Option<String>,
    /// Output directory.
    #[arg(long)]
    pub out: PathBuf,
    /// Greedy test from every start every this many episodes.
    #[arg(long, default_value_t = 100)]
    pub test_every: u64,
    /// Backend and dynamics.
    #[command(flatten)]
    pub physics: super::PhysicsArgs,
    /// Continue the run in --out from its last test.
    #[arg(long)]
    pub resume: bool,
    /// Start training episodes at random free poses instead of the world's starts.
    #[arg(long)]
    pub random_starts: bool,
    /// Landmarks: on, or off (every reading the unknown colour).
    #[arg(long, default_value = "on")]
    pub landmarks: String,
    /// Where RLPR's segments come from.
    #[arg(long, value_enum, default_value_t = super::observe::SegmentsArg::Lidar)]
    pub segments: super::observe::SegmentsArg,
    /// Depth of the near regions R9..R13 beyond the robot's box, robot sizes d (the paper: "a
    /// property of the agent [that] depends on its size and system dynamics").
    #[arg(long, default_value_t = 1.0)]
    pub near_depth: f64,
    /// GRLPR: the number N of colours expected; the colour scale is i / N and there are N tilings
    /// (Sec. 4.3). Default: the training world's none, landmark colours and the unknown colour
    /// (24 for office, 14 for corridors; the paper used 25).
    #[arg(long)]
    pub grlpr_colors: Option<usize>,
    /// GRLPR: how its colour tilings are displaced against each other.
    #[arg(long, value_enum, default_value_t = OffsetsArg::Asymmetric)]
    pub grlpr_offsets: OffsetsArg,
    /// How ties between equal action values are broken, in training and in greedy tests.
    #[arg(long, value_enum, default_value_t = TiesArg::Random)]
    pub ties: TiesArg,
    /// Step size alpha.
    #[arg(long, default_value_t = 0.2)]
    pub alpha: f64,
    /// Discount gamma.
    #[arg(long, default_value_t = 0.98)]
    pub gamma: f64,
    /// Trace decay lambda.
    #[arg(long, default_value_t = 0.9)]
    pub lambda: f64,
    /// Exploration rate epsilon.
    #[arg(long, default_value_t = 0.15)]
    pub epsilon: f64,
    /// Action spec file (TOML with forward_d, turn_deg, turn_forward_d, control_period_s,
    /// physics_dt_s); defaults from the paper.
    #[arg(long)]
    pub actions: Option<PathBuf>,
    /// Basic actions per episode before truncation.
    #[arg(long, default_value_t = 1500)]
    pub max_actions: usize,
    /// Basic actions per qualitative action at most.
    #[arg(long, default_value_t = 50)]
    pub max_repeats: usize,
    /// Keep the policy after every K episodes in OUT/checkpoints/policy-EEEEEEE.qnav (K a
    /// multiple of --test-every).
    #[arg(long, value_name = "K")]
    pub checkpoint_every: Option<u64>,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
    /// Record training episodes 0, K, 2K, ... (counted from 0) to MCAP files in --mcap-dir.
    #[arg(long, value_name = "K", requires = "mcap_dir")]
    pub record_every: Option<u64>,
    /// Directory of the recordings: RUN_episode-NNNNNN.mcap, RUN being the run's name (like
    /// office_color-grlpr_seed3) and NNNNNN the episode. Created if missing.
    #[arg(long, value_name = "DIR", requires = "record_every")]
    pub mcap_dir: Option<PathBuf>,
}

/// Tile offsets on the command line.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum OffsetsArg {
    /// Tiling t shifts colour k by t (2k + 1) / N of a tile: Sutton's tile-coding software.
    Asymmetric,
    /// Tiling t shifts every colour by t / N of a tile.
    Uniform,
}

impl From<OffsetsArg> for crate::tiles::Displacement {
    fn from(o: OffsetsArg) -> Self {
        match o {
            OffsetsArg::Asymmetric => crate::tiles::Displacement::Asymmetric,
            OffsetsArg::Uniform => crate::tiles::Displacement::Uniform,
        }
    }
}

/// Tie-breaking on the command line.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum TiesArg {
    /// Uniformly at random among the best actions (seeded).
    Random,
    /// The lowest action index (forward first).
    Lowest,
}

impl From<TiesArg> for crate::learn::policy::TieBreak {
    fn from(t: TiesArg) -> Self {
        match t {
            TiesArg::Random => crate::learn::policy::TieBreak::Random,
            TiesArg::Lowest => crate::learn::policy::TieBreak::Lowest,
        }
    }
}

/// Records every K-th training episode to its own file.
struct RecordEvery {
    every: u64,
    dir: PathBuf,
}

impl RecordEvery {
    /// Checks K and makes the directory, so that a bad one fails before training.
    fn new(every: u64, dir: &Path) -> Result<Self> {
        if every == 0 {
            return Err(Error::usage("--record-every", "0; expected at least 1"));
        }
        if dir.exists() && !dir.is_dir() {
            return Err(Error::io(
                dir,
                std::io::Error::new(
                    std::io::ErrorKind::NotADirectory,
                    "is not a directory; --mcap-dir names a directory for the recordings",
                ),
            ));
        }
        std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
        Ok(Self {
            every,
            dir: dir.to_path_buf(),
        })
    }

    /// Where episode `episode` of run `run` is recorded.
    fn path(&self, run: &str, episode: u64) -> PathBuf {
        self.dir.join(format!("{run}_episode-{episode:06}.mcap"))
    }
}

impl EpisodeRecorder for RecordEvery {
    fn open(
        &self,
        env: &NavEnv,
        run: &str,
        episode: u64,
    ) -> Result<Option<Box<dyn ClosingObserver>>> {
        if !episode.is_multiple_of(self.every) {
            return Ok(None);
        }
        let setup = RecordingSetup::for_env(env, RunKind::Training);
        let recorder = Recorder::to_file(setup, &self.path(run, episode))?;
        Ok(Some(Box::new(recorder)))
    }
}

/// `on`/`off`.
pub(crate) fn parse_on_off(option: &str, s: &str) -> Result<bool> {
    match s {
        "on" => Ok(true),
        "off" => Ok(false),
        _ => Err(Error::usage(option, format!("{s:?}; expected on or off"))),
    }
}

/// Parses `A..B`.
fn parse_seeds(s: &str) -> Result<Vec<u64>> {
    let bad = || {
        Error::usage(
            "--seeds",
            format!("{s:?}; expected A..B with A < B, like 0..3"),
        )
    };
    let (a, b) = s.split_once("..").ok_or_else(bad)?;
    let (a, b): (u64, u64) = (
        a.trim().parse().map_err(|_| bad())?,
        b.trim().parse().map_err(|_| bad())?,
    );
    if a >= b || b - a > 1024 {
        return Err(bad());
    }
    Ok((a..b).collect())
}

impl TrainArgs {
    /// The validated configuration for one seed.
    pub fn config(&self, seed: u64) -> Result<TrainConfig> {
        let kind = ReprKind::parse(&self.repr)?;
        let mut repr = ReprConfig::new(kind);
        repr.landmarks = parse_on_off("--landmarks", &self.landmarks)?;
        repr.segments = self.segments.into();
        repr.grlpr_offsets = self.grlpr_offsets.into();
        repr.near_depth_d = self.near_depth;
        repr.grlpr_colors = match self.grlpr_colors {
            Some(n) => n,
            None => crate::repr::colors_expected(&crate::bundled::world(&self.world)?),
        };
        if self.max_actions == 0 || self.max_repeats == 0 {
            return Err(Error::usage(
                "--max-actions/--max-repeats",
                "expected at least 1",
            ));
        }
        let params = QLambdaParams {
            alpha: self.alpha,
            gamma: self.gamma,
            lambda: self.lambda,
            epsilon: self.epsilon,
            ties: self.ties.into(),
            ..QLambdaParams::default()
        };
        params.validate()?;
        Ok(TrainConfig {
            world: self.world.clone(),
            robot: self.robot.clone(),
            backend: self.physics.backend.into(),
            dynamics: self.physics.profile()?,
            spec: AgentSpec {
                repr,
                sensors: SensorConfig::default(),
                actions: super::sim::load_actions(self.actions.as_deref())?,
                env: EnvConfig {
                    max_basic_actions: self.max_actions,
                    max_repeats: self.max_repeats,
                    goal: true,
                },
            },
            params,
            episodes: self.episodes,
            test_every: self.test_every,
            seed,
            random_starts: self.random_starts,
            checkpoint_every: self.checkpoint_every,
        })
    }
}

fn bar(multi: &MultiProgress, name: &str, episodes: u64, quiet: bool) -> ProgressBar {
    if quiet {
        return ProgressBar::hidden();
    }
    let pb = multi.add(ProgressBar::new(episodes));
    pb.set_style(
        ProgressStyle::with_template(
            "{prefix:>32} [{bar:30}] {pos}/{len} episodes  {per_sec:>12}  {msg}",
        )
        .unwrap_or_else(|_| ProgressStyle::default_bar())
        .progress_chars("=> "),
    );
    pb.set_prefix(name.to_owned());
    pb
}

fn on_progress(pb: &ProgressBar) -> impl Fn(Progress) + Sync + '_ {
    move |p: Progress| {
        pb.set_position(p.episode);
        if let Some((s, n)) = p.last_test {
            pb.set_message(format!("test {s}/{n}"));
        }
    }
}

/// Runs `qnav train`; returns the run directories.
pub fn run(a: TrainArgs) -> Result<Vec<PathBuf>> {
    let multi = MultiProgress::new();
    let seeds = match &a.seeds {
        Some(s) => parse_seeds(s)?,
        None => vec![a.seed],
    };
    let configs: Vec<(TrainConfig, PathBuf)> = seeds
        .iter()
        .map(|&seed| {
            let dir = if a.seeds.is_some() {
                a.out.join(format!("seed-{seed}"))
            } else {
                a.out.clone()
            };
            a.config(seed).map(|c| (c, dir))
        })
        .collect::<Result<_>>()?;
    if !a.resume {
        for (_, dir) in &configs {
            if dir.join("policy.qnav").exists() {
                return Err(Error::usage(
                    "--out",
                    format!(
                        "{} already holds a run; use --resume to continue it or another --out",
                        dir.display()
                    ),
                ));
            }
        }
    }
    let recording = match (a.record_every, &a.mcap_dir) {
        (Some(every), Some(dir)) => Some(RecordEvery::new(every, dir)?),
        _ => None,
    };
    let results: Vec<Result<_>> = configs
        .par_iter()
        .map(|(config, dir)| {
            let pb = bar(&multi, &run_name(config), config.episodes, a.quiet);
            let recorder = recording.as_ref().map(|r| r as &dyn EpisodeRecorder);
            let s = train_recorded(config, dir, a.resume, &on_progress(&pb), recorder);
            pb.finish();
            s.map(|s| (s, dir.clone()))
        })
        .collect();
    let mut dirs = Vec::new();
    for r in results {
        let (s, dir) = r?;
        let figures = figures(&s, &dir)?;
        println!(
            "{}: {} episodes in {:.1} s ({:.0} episodes/s, {:.0} basic actions/s); final test {}/{}; collisions: {} training, {} test; {} states, {} state-action pairs -> {}",
            s.name,
            s.episodes,
            s.wall_time_s,
            s.episodes_per_s,
            s.basic_actions_per_s,
            s.final_test_successes,
            s.test_starts,
            s.train_collisions,
            s.test_collisions,
            s.states,
            s.state_action_pairs,
            display(&dir)
        );
        println!(
            "  figures: {}",
            figures
                .iter()
                .map(|p| display(p))
                .collect::<Vec<_>>()
                .join(", ")
        );
        dirs.push(dir);
    }
    if dirs.len() > 1 {
        let curves: Vec<_> = dirs
            .iter()
            .map(|d| read_curve(d, Metric::Successes))
            .collect::<Result<_>>()?;
        let path = a.out.join("curves.svg");
        let title = format!("{} in {}: test runs reaching the goal", a.repr, a.world);
        crate::error::write_atomic(
            &path,
            render_curves(&curves, Metric::Successes, &title).as_bytes(),
        )?;
        println!("all seeds: {}", display(&path));
    }
    Ok(dirs)
}

/// Draws a finished run: its learning curve, and its final policy's greedy runs from every start.
fn figures(s: &crate::experiment::train::Summary, dir: &Path) -> Result<Vec<PathBuf>> {
    let curve = read_curve(dir, Metric::Successes)?;
    let curve_path = dir.join("curve.svg");
    let title = format!("{}: test runs reaching the goal", s.name);
    crate::error::write_atomic(
        &curve_path,
        render_curves(&[curve], Metric::Successes, &title).as_bytes(),
    )?;
    let policy = crate::experiment::policy_file::PolicyFile::load(&dir.join("policy.qnav"))?;
    let world = crate::bundled::world(&s.config.world)?;
    let r = evaluate(
        &policy,
        &EvalConfig {
            world: world.clone(),
            robot: s.config.robot.clone(),
            backend: s.config.backend,
            dynamics: s.config.dynamics.clone(),
            landmarks: true,
            goal: true,
            max_basic_actions: None,
            seed: s.config.seed,
        },
    )?;
    let runs: Vec<_> = r
        .trajectories
        .into_iter()
        .zip(r.test.per_run.iter().map(|x| x.outcome))
        .collect();
    let caption = format!(
        "{} after {} episodes: {}/{} reach the goal (green), {} collide (red)",
        s.name, s.episodes, r.test.successes, r.test.runs, r.test.collisions
    );
    let traj_path = dir.join("trajectories.svg");
    crate::error::write_atomic(
        &traj_path,
        render_trajectories(&world, &runs, &caption).as_bytes(),
    )?;
    Ok(vec![curve_path, traj_path])
}

fn display(p: &Path) -> String {
    p.display().to_string()
}
