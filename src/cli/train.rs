//! `qnav train`: Watkins Q(lambda) on a representation, with periodic greedy tests.

use crate::agent::setup::AgentSpec;
use crate::env::EnvConfig;
use crate::error::{Error, Result};
use crate::learn::QLambdaParams;
use crate::learn::policy::TieBreak;
use crate::repr::{CoordinateTiling, DistanceTiling, ReprConfig, ReprKind, SegmentSource};
use crate::run::config::{InitFrom, TestNoise, TrainConfig, run_name};
use crate::run::figures::draw_run;
use crate::run::policy_file::PolicyFile;
use crate::run::record_every::RecordEvery;
use crate::run::train::{EpisodeRecorder, Progress};
use crate::studies::seeds::{
    SeedRun, SeedsOptions, SeedsStudy, TrainSeeds, guard_fresh, seed_runs, train_seeds,
};
use crate::sweep::shard::Shard;
use crate::sweep::{self, Outcome, SweepOptions};
use crate::tiles::Displacement;
use clap::Args;
use indicatif::{MultiProgress, ProgressBar, ProgressStyle};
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
    /// Values for the robot description's xacro arguments.
    #[command(flatten)]
    pub xacro: super::XacroArgFlags,
    /// Representation.
    #[arg(long, value_enum, default_value_t = ReprKind::ColorGrlpr)]
    pub repr: ReprKind,
    /// Training episodes.
    #[arg(long, default_value_t = TrainConfig::EPISODES)]
    pub episodes: u64,
    /// Seed of the run.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Several seeds, run in parallel into OUT/seed-K: N (the seeds 0 to N-1) or A..B (the
    /// seeds A to B-1), as every command's --seeds.
    #[arg(long, value_name = "N|A..B", value_parser = super::seed_list::parse, conflicts_with = "seed")]
    pub seeds: Option<super::seed_list::Seeds>,
    /// With --seeds, run only shard K of N: the seeds i of the list with i mod N = K (resuming
    /// what is there, as a requeued batch task must).
    #[arg(long, value_name = "K/N", requires = "seeds")]
    pub shard: Option<String>,
    /// With --seeds, shards in all, with this process's index from the batch system
    /// (SLURM_ARRAY_TASK_ID or JOB_COMPLETION_INDEX).
    #[arg(long, value_name = "N", requires = "seeds")]
    pub shards: Option<usize>,
    /// Output directory.
    #[arg(long)]
    pub out: PathBuf,
    /// Greedy test from every start every this many episodes.
    #[arg(long, default_value_t = TrainConfig::TEST_EVERY)]
    pub test_every: u64,
    /// Backend and dynamics.
    #[command(flatten)]
    pub physics: super::PhysicsArgs,
    /// Continue the run in --out from its last test.
    #[arg(long)]
    pub resume: bool,
    /// Start from what a GRLPR policy learnt about structure (background knowledge, the paper's
    /// Sec. 6), for another world or goal. Its landmark-independent values carry over: for each
    /// RLPR pattern and action, the sum over tilings of the mean weight of the policy's tiles
    /// with that pattern (its colours averaged out); each new tile starts at that value divided
    /// by this run's tilings when first touched, so a new state has the pattern's structural Q.
    /// No tile is copied, so no landmark's value reaches this world. The policy must be of this
    /// run's representation (color-grlpr for color-grlpr, near-grlpr for near-grlpr), with the
    /// same --near-depth, --segments, sensors, --actions and --robot; colours, offsets,
    /// --landmarks and learning parameters may differ. Recorded (path, hash) in config.json.
    #[arg(long, value_name = "POLICY")]
    pub init_from: Option<PathBuf>,
    /// Start training episodes at random free poses instead of the world's starts.
    #[arg(long)]
    pub random_starts: bool,
    /// Landmarks: on, or off (every reading the unknown colour).
    #[arg(long, value_enum, default_value_t = super::OnOff::On)]
    pub landmarks: super::OnOff,
    /// Where RLPR's segments come from.
    #[arg(long, value_enum, default_value_t = SegmentSource::default())]
    pub segments: SegmentSource,
    /// Depth of the near regions R9..R13 beyond the robot's box, robot sizes d (the paper: "a
    /// property of the agent [that] depends on its size and system dynamics").
    #[arg(long, default_value_t = ReprConfig::new(ReprKind::ColorRlpr).near_depth_d)]
    pub near_depth: f64,
    /// GRLPR: the number N of colours expected; the colour scale is i / N and there are N tilings
    /// (Sec. 4.3). Default: the paper's 25; `world` counts the training world's none, landmark
    /// colours and the unknown colour (24 for office, 14 for corridors).
    #[arg(long, value_name = "N|world", value_parser = parse_colors)]
    pub grlpr_colors: Option<Colors>,
    /// GRLPR: how its colour tilings are displaced against each other.
    #[arg(long, value_enum, default_value_t = Displacement::Asymmetric)]
    pub grlpr_offsets: Displacement,
    /// How ties between equal action values are broken, in training and in greedy tests.
    #[arg(long, value_enum, default_value_t = TieBreak::default())]
    pub ties: TieBreak,
    /// Step size alpha.
    #[arg(long, default_value_t = QLambdaParams::default().alpha)]
    pub alpha: f64,
    /// Discount gamma.
    #[arg(long, default_value_t = QLambdaParams::default().gamma)]
    pub gamma: f64,
    /// Trace decay lambda.
    #[arg(long, default_value_t = QLambdaParams::default().lambda)]
    pub lambda: f64,
    /// Exploration rate epsilon.
    #[arg(long, default_value_t = QLambdaParams::default().epsilon)]
    pub epsilon: f64,
    /// Action spec file (TOML with forward_d, turn_deg, turn_forward_d, control_period_s,
    /// physics_dt_s); default: qnav's sizes (the paper gives none: a 20-degree turn with 0.05
    /// robot sizes forward, 0.25 forward), listed in protocols/paper.toml.
    #[arg(long)]
    pub actions: Option<PathBuf>,
    /// Sensor config file (TOML, every field optional: landmark_angles_deg, landmark_range_d,
    /// lidar_rays, lidar_range_d and a [line_extraction] table, lengths in robot sizes d);
    /// default: the paper's 7 landmark rays from -90 to 90 degrees and qnav's 72-ray lidar, both
    /// 20 d. Saved with the policy, so eval and transfer read the same way.
    #[arg(long)]
    pub sensors: Option<PathBuf>,
    /// Basic actions per episode before truncation.
    #[arg(long, default_value_t = EnvConfig::default().max_basic_actions)]
    pub max_actions: usize,
    /// Basic actions per qualitative action at most.
    #[arg(long, default_value_t = EnvConfig::default().max_repeats)]
    pub max_repeats: usize,
    /// Keep the policy after every K episodes in OUT/checkpoints/policy-EEEEEEE.qnav (K a
    /// multiple of --test-every).
    #[arg(long, value_name = "K")]
    pub checkpoint_every: Option<u64>,
    /// Metric baselines' tilings (the paper reports their best over a parameter sweep).
    #[command(flatten)]
    pub metric: MetricTilingArgs,
    /// Noise of the periodic tests: fresh for every test, or the first test's repeated.
    #[arg(long, value_enum, default_value_t = TestNoise::Fresh)]
    pub test_noise: TestNoise,
    /// Draw a dynamics field per training episode from LO..HI, like wheel_slip_frac=0..0.2
    /// (repeatable; domain randomisation). Tests run under --dynamics itself.
    #[arg(long, value_name = "FIELD=LO..HI")]
    pub randomize: Vec<String>,
    /// Runs trained at once with --seeds (default: one per core).
    #[arg(long, value_name = "N")]
    pub threads: Option<usize>,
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

/// A path that names a file, made absolute, so that a run's policy finds its world and robot
/// from any directory; a bundled name stays a name.
fn absolute_if_file(name_or_path: &str) -> String {
    let path = Path::new(name_or_path);
    if path.is_file()
        && let Ok(abs) = std::path::absolute(path)
    {
        return abs.display().to_string();
    }
    name_or_path.to_owned()
}

/// `--grlpr-colors`: a count, or the training world's.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Colors {
    /// N colours and tilings.
    Count(usize),
    /// [`ReprConfig::for_world`].
    World,
}

fn parse_colors(s: &str) -> std::result::Result<Colors, String> {
    if s == "world" {
        return Ok(Colors::World);
    }
    s.parse().map(Colors::Count).map_err(|_| {
        format!("{s:?}; expected a number of colours (the paper's 25) or `world` (the training world's count)")
    })
}

/// The most seeds one `--seeds` runs: each holds a world, a backend and a value function in memory.
const MAX_SEEDS: u64 = 1024;

/// The seeds of `--seeds`, at most [`MAX_SEEDS`].
fn seed_list(s: super::seed_list::Seeds) -> Result<Vec<u64>> {
    s.at_most("--seeds", MAX_SEEDS, "run at once")
}

/// The tile settings of `coordinates` and `color-distance`.
#[derive(Debug, Args)]
pub struct MetricTilingArgs {
    /// coordinates: number of tilings.
    #[arg(long, default_value_t = CoordinateTiling::default().tilings)]
    pub coord_tilings: usize,
    /// coordinates: tile width in x and y, metres.
    #[arg(long, default_value_t = CoordinateTiling::default().tile_m)]
    pub coord_tile: f64,
    /// coordinates: tile width in heading, degrees (360 a multiple of it).
    #[arg(long, default_value_t = CoordinateTiling::default().tile_heading_deg)]
    pub coord_heading_tile: f64,
    /// color-distance: number of tilings.
    #[arg(long, default_value_t = DistanceTiling::default().tilings)]
    pub distance_tilings: usize,
    /// color-distance: tile width of the distances, metres.
    #[arg(long, default_value_t = DistanceTiling::default().tile_m)]
    pub distance_tile: f64,
    /// color-distance: rays whose distances are used (0: the landmark rays).
    #[arg(long, default_value_t = DistanceTiling::default().rays)]
    pub distance_rays: usize,
}

impl MetricTilingArgs {
    /// Sets `repr`'s metric tilings.
    pub fn apply(&self, repr: &mut ReprConfig) {
        repr.coordinates = CoordinateTiling {
            tilings: self.coord_tilings,
            tile_m: self.coord_tile,
            tile_heading_deg: self.coord_heading_tile,
        };
        repr.distance = DistanceTiling {
            rays: self.distance_rays,
            tilings: self.distance_tilings,
            tile_m: self.distance_tile,
        };
    }
}

impl TrainArgs {
    /// The validated configuration for one seed.
    pub fn config(&self, seed: u64) -> Result<TrainConfig> {
        let world = crate::bundled::world(&self.world)?;
        let mut repr = match self.grlpr_colors {
            Some(Colors::World) => ReprConfig::for_world(self.repr, &world),
            _ => ReprConfig::new(self.repr),
        };
        repr.landmarks = self.landmarks.is_on();
        repr.segments = self.segments;
        repr.grlpr_offsets = self.grlpr_offsets;
        repr.near_depth_d = self.near_depth;
        self.metric.apply(&mut repr);
        if let Some(Colors::Count(n)) = self.grlpr_colors {
            repr.grlpr_colors = n;
        }
        let params = QLambdaParams {
            alpha: self.alpha,
            gamma: self.gamma,
            lambda: self.lambda,
            epsilon: self.epsilon,
            ties: self.ties,
            ..QLambdaParams::default()
        };
        params.validate()?;
        let mut config = TrainConfig {
            world: absolute_if_file(&self.world),
            robot: absolute_if_file(&self.robot),
            xacro_args: self.xacro.args()?,
            backend: self.physics.backend,
            dynamics: self.physics.profile()?,
            spec: AgentSpec {
                repr,
                sensors: crate::agent::setup::load_sensors(self.sensors.as_deref())?,
                actions: crate::agent::setup::load_actions(self.actions.as_deref())?,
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
            test_noise: self.test_noise,
            randomize: crate::sim::randomize::Randomize::parse_all(&self.randomize)?,
            init_from: None,
        };
        if let Some(policy) = &self.init_from {
            let path = std::path::absolute(policy).unwrap_or_else(|_| policy.clone());
            config.init_from = Some(InitFrom::read(&path, &config)?);
        }
        Ok(config)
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

fn on_progress(pb: &ProgressBar, p: Progress) {
    pb.set_position(p.episode);
    if let Some((s, n)) = p.last_test {
        pb.set_message(format!("test {s}/{n}"));
    }
}

/// Runs `qnav train`; returns the run directories.
pub fn run(a: TrainArgs) -> Result<Vec<PathBuf>> {
    if a.threads == Some(0) {
        return Err(Error::usage("--threads", "0; expected at least 1"));
    }
    let multi = MultiProgress::new();
    // A plain run inside a batch task (`--seed $SLURM_ARRAY_TASK_ID`) is not a shard of anything.
    let (shard, sweep) = match &a.seeds {
        Some(s) => (
            Shard::from_args(a.shard.as_deref(), a.shards)?,
            Some(TrainSeeds {
                base: a.config(0)?,
                seeds: seed_list(*s)?,
            }),
        ),
        None => (Shard::WHOLE, None),
    };
    let runs: Vec<SeedRun> = match &sweep {
        Some(s) => seed_runs(&s.base, &s.seeds, &a.out)
            .into_iter()
            .enumerate()
            .filter(|(i, _)| shard.owns(*i))
            .map(|(_, r)| r)
            .collect(),
        None => vec![SeedRun {
            config: a.config(a.seed)?,
            dir: a.out.clone(),
        }],
    };
    // A shard is run again by its batch system (requeued, retried): it continues what is there.
    let resume = a.resume || shard.is_partial();

    let recording = match (a.record_every, &a.mcap_dir) {
        (Some(every), Some(dir)) => Some(RecordEvery::new(every, dir)?),
        _ => None,
    };
    guard_fresh(&runs, resume).map_err(|e| match e {
        Error::Config { message, .. } => Error::usage(
            "--out",
            format!("{message}: use --resume to continue it, or another --out"),
        ),
        e => e,
    })?;
    if resume {
        for r in &runs {
            let policy = r.dir.join(crate::run::config::POLICY_FILE);
            if policy.exists() {
                let done = PolicyFile::load(&policy)?.counters.episodes;
                if done >= r.config.episodes {
                    crate::error::note!(
                        "note: {} is already complete: {done} episodes trained, {} asked for; nothing to do",
                        r.dir.display(),
                        r.config.episodes
                    );
                }
            }
        }
    }
    let bars: Vec<ProgressBar> = runs
        .iter()
        .map(|r| bar(&multi, &run_name(&r.config), r.config.episodes, a.quiet))
        .collect();
    let progress = |i: usize, p: Progress| on_progress(&bars[i], p);
    let stop = super::stop_on_signal();
    let options = SeedsOptions {
        resume,
        threads: a.threads,
        recorder: recording.as_ref().map(|r| r as &dyn EpisodeRecorder),
        progress: Some(&progress),
        stop: stop.clone(),
    };
    let trained = match sweep {
        Some(seeds) => {
            let study = SeedsStudy { seeds, options };
            let sweep_options = SweepOptions {
                threads: a.threads,
                shard,
                stop: stop.clone(),
                progress: None,
            };
            sweep::run(&study, &a.out, &sweep_options).map(|s| (s.ran, Some(s.outcome)))
        }
        None => train_seeds(&runs, &options).map(|t| {
            let ran = t.into_iter().map(|(r, s)| (r.clone(), s)).collect();
            (ran, None)
        }),
    };
    bars.iter().for_each(ProgressBar::finish);
    let (trained, outcome) = trained?;
    let mut dirs = Vec::new();
    for (run, s) in &trained {
        let dir = &run.dir;
        let figures = draw_run(s, dir, &stop)?;
        outln!(
            "{}: {} episodes in {:.1} s ({:.0} episodes/s, {:.0} basic actions/s); final test {}/{}; collisions: {} training, {} test; {} states, {} state-action pairs this session -> {}",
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
            s.state_action_pairs_this_session,
            display(dir)
        )?;
        outln!(
            "  figures: {}",
            figures
                .iter()
                .map(|p| display(p))
                .collect::<Vec<_>>()
                .join(", ")
        )?;
        dirs.push(dir.clone());
    }
    if trained.iter().any(|(_, s)| s.interrupted) || outcome == Some(Outcome::Stopped) {
        return Err(Error::Interrupted {
            message: format!(
                "every run committed its last episode; continue with the same command and --resume \
                 ({})",
                a.out.display()
            ),
        });
    }
    match outcome {
        Some(Outcome::Complete(Some(curves))) => outln!("all seeds: {}", display(&curves))?,
        Some(Outcome::Waiting { missing, cells }) => {
            super::waiting(missing.len(), cells, &a.out.join("curves.svg"), &a.out)?;
        }
        _ => {}
    }
    Ok(dirs)
}

fn display(p: &Path) -> String {
    p.display().to_string()
}
