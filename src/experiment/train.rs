//! The training protocol of the paper's Sec. 5: epsilon-greedy Watkins Q(lambda) episodes from the
//! world's starts, and every `test_every` episodes a greedy test from every start (no exploration,
//! no learning). Results are written as they come, atomically, so that an interrupted run leaves a
//! valid directory that `resume` continues exactly where the last test left it.
//!
//! Files in the run directory:
//! - `config.json`: the run's configuration;
//! - `curve.csv`: one row per test;
//! - `summary.json`: the figures so far;
//! - `policy.qnav`: the policy at the last test, committed at most every [`COMMIT_EVERY_S`]
//!   while the run goes on and always at its end or a stop (see [`super::policy_file`]);
//! - `best-policy.qnav`: the policy at the best test so far: the most successes, then the fewest
//!   basic actions per run (the paper evaluates "the strategy that took the least number of steps
//!   to the goal in the training environment", Sec. 5.2);
//! - `checkpoints/policy-EEEEEEE.qnav` with `checkpoint_every`: the policy after every K-th
//!   episode, to study how what is learnt changes with training time.

use super::agent::{Agent, test_all, train_episode};
use super::curve::{self, CurveRow};
use super::policy_file::{BestTest, PolicyFile, TrainCounters};
use super::setup::{AgentSpec, build_env};
pub use super::summary::Summary;
use super::summary::make_summary;
use crate::env::{ClosingObserver, EpisodeObserver, NavEnv, NullObserver, Outcome};
use crate::error::{Error, Result, write_json};
use crate::learn::QLambdaParams;
use crate::rng::{Stream, stream};
use crate::robot::urdf::XacroArgs;
use crate::sim::{BackendKind, DynamicsProfile};
use crate::world::free_space::FreeSpace;
use rand::Rng;
use serde::{Deserialize, Serialize};
use std::collections::HashSet;
use std::path::Path;
use std::time::Instant;

/// A training run's configuration.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrainConfig {
    /// World (name or path).
    pub world: String,
    /// Robot (name or path).
    pub robot: String,
    /// Values for the robot description's `<xacro:arg>`s.
    #[serde(default, skip_serializing_if = "XacroArgs::is_empty")]
    pub xacro_args: XacroArgs,
    /// Backend.
    pub backend: BackendKind,
    /// Dynamics profile.
    pub dynamics: DynamicsProfile,
    /// Representation, sensors, actions, episode rules.
    pub spec: AgentSpec,
    /// Learning parameters.
    pub params: QLambdaParams,
    /// Training episodes.
    pub episodes: u64,
    /// Test every this many episodes.
    pub test_every: u64,
    /// Seed.
    pub seed: u64,
    /// Start training episodes from random free poses instead of the world's starts.
    pub random_starts: bool,
    /// Keep the policy after every this many episodes in `checkpoints/` (a multiple of
    /// `test_every`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub checkpoint_every: Option<u64>,
    /// Whether each test draws new noise or every test repeats the first one's. Runs written
    /// before it was a setting repeated it.
    #[serde(default = "TestNoise::legacy")]
    pub test_noise: TestNoise,
    /// Dynamics fields drawn per training episode (domain randomisation); tests run under
    /// `dynamics` itself.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub randomize: Vec<crate::sim::randomize::Randomize>,
}

/// The noise of the periodic greedy tests.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum TestNoise {
    /// Every test draws noise of its own: a curve shows the policy, not one lucky or unlucky draw
    /// repeated at every point.
    #[default]
    Fresh,
    /// Every test repeats the noise of the first (qnav before this setting).
    Repeated,
}

impl TestNoise {
    fn legacy() -> Self {
        TestNoise::Repeated
    }

    /// The episode number of the first run of the test after `episodes` training episodes, for
    /// `starts` starts: tests never share a noise draw with each other unless repeated.
    pub fn first_run(self, episodes: u64, starts: usize) -> u64 {
        match self {
            TestNoise::Fresh => episodes.saturating_mul(starts as u64),
            TestNoise::Repeated => 0,
        }
    }
}

impl TrainConfig {
    /// Training episodes of a run unless told otherwise.
    pub const EPISODES: u64 = 3000;
    /// Episodes between greedy tests unless told otherwise.
    pub const TEST_EVERY: u64 = 100;

    /// The paper's set-up for `kind` in `world` (a bundled name or a path): the bundled
    /// `diffbot`, the planar backend under the `paper` dynamics, the paper's learning parameters,
    /// GRLPR's N from the world, [`Self::EPISODES`] episodes tested every [`Self::TEST_EVERY`],
    /// seed 0.
    pub fn paper(world: &str, kind: crate::repr::ReprKind) -> Result<Self> {
        let mut repr = crate::repr::ReprConfig::new(kind);
        repr.grlpr_colors = crate::repr::colors_expected(&crate::bundled::world(world)?);
        Ok(Self {
            world: world.to_owned(),
            robot: "diffbot".to_owned(),
            xacro_args: XacroArgs::new(),
            backend: BackendKind::Planar,
            dynamics: DynamicsProfile::resolve("paper")?,
            spec: AgentSpec {
                repr,
                sensors: crate::sensors::SensorConfig::default(),
                actions: crate::sim::ActionSpec::default(),
                env: crate::env::EnvConfig::default(),
            },
            params: QLambdaParams::default(),
            episodes: Self::EPISODES,
            test_every: Self::TEST_EVERY,
            seed: 0,
            random_starts: false,
            checkpoint_every: None,
            test_noise: TestNoise::Fresh,
            randomize: Vec::new(),
        })
    }
}

/// Progress reported after each episode.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Progress {
    /// Episodes done.
    pub episode: u64,
    /// Of this many.
    pub episodes: u64,
    /// Successes in the latest test (and its number of starts), once there was one.
    pub last_test: Option<(usize, usize)>,
}

/// The run's name: world, representation, seed.
pub fn run_name(config: &TrainConfig) -> String {
    let world = Path::new(&config.world).file_stem().map_or_else(
        || config.world.clone(),
        |s| s.to_string_lossy().into_owned(),
    );
    let off = if config.spec.repr.landmarks {
        ""
    } else {
        "-nolandmarks"
    };
    format!(
        "{world}_{}{off}_seed{}",
        config.spec.repr.kind.name(),
        config.seed
    )
}

/// The file name of a run's best policy.
pub const BEST_POLICY: &str = "best-policy.qnav";

/// Where the checkpoint after `episodes` episodes of the run in `dir` is kept.
pub fn checkpoint_path(dir: &Path, episodes: u64) -> std::path::PathBuf {
    dir.join("checkpoints")
        .join(format!("policy-{episodes:07}.qnav"))
}

/// Chooses training episodes to observe (`qnav train --record-every`); shared by the seeds
/// that train in parallel.
pub trait EpisodeRecorder: Sync {
    /// An observer for training episode `episode` (counted from 0) of the run named `run`, or
    /// none to leave the episode unobserved.
    fn open(
        &self,
        env: &NavEnv,
        run: &str,
        episode: u64,
    ) -> Result<Option<Box<dyn ClosingObserver>>>;
}

/// Seconds between rewrites of `policy.qnav` at tests (always at the end, a checkpoint or a stop):
/// color-distance's reaches 46 MB, and a run killed outright trains again what followed, identically.
pub const COMMIT_EVERY_S: f64 = 10.0;

/// Trains into `dir`. With `resume`, continues the run in `dir` from its last test.
pub fn train(
    config: &TrainConfig,
    dir: &Path,
    resume: bool,
    progress: &(dyn Fn(Progress) + Sync),
) -> Result<Summary> {
    train_recorded(config, dir, resume, progress, None)
}

/// [`train`], with the training episodes that `recorder` chooses shown to its observers.
pub fn train_recorded(
    config: &TrainConfig,
    dir: &Path,
    resume: bool,
    progress: &(dyn Fn(Progress) + Sync),
    recorder: Option<&dyn EpisodeRecorder>,
) -> Result<Summary> {
    config.params.validate()?;
    config.spec.validate()?;
    if config.episodes == 0 {
        return Err(Error::config("episodes", "0; expected at least 1"));
    }
    for r in &config.randomize {
        r.validate(&config.dynamics)?;
    }
    if config.test_every == 0 {
        return Err(Error::config("test_every", "0; expected at least 1"));
    }
    if let Some(k) = config.checkpoint_every
        && (k == 0 || !k.is_multiple_of(config.test_every))
    {
        return Err(Error::config(
            "checkpoint_every",
            format!(
                "{k}; expected a positive multiple of test_every ({})",
                config.test_every
            ),
        ));
    }
    let world = crate::bundled::world(&config.world)?;
    let robot = crate::bundled::robot_with_args(&config.robot, &config.xacro_args)?;
    crate::world::file::check_clearance(
        &world,
        robot.radius_m(),
        Path::new(&config.world),
        &robot.name,
    )?;
    let mut env = build_env(
        &config.spec,
        &world,
        &robot,
        config.backend,
        &config.dynamics,
    )?;
    // Held until the run returns: a second run on `dir` fails instead of interleaving files.
    let _lock = super::run_lock::RunLock::acquire(dir)?;
    super::run_lock::remove_stale_temporaries(dir)?;
    let (config_path, curve_path, policy_path, summary_path) = (
        dir.join("config.json"),
        dir.join(curve::CURVE_FILE),
        dir.join("policy.qnav"),
        dir.join("summary.json"),
    );

    if !resume && policy_path.exists() {
        // Another process finished a run here between the caller's look and the lock.
        return Err(Error::config(
            "out",
            format!("{} already holds a run", dir.display()),
        ));
    }
    let (mut agent, mut counters) = if resume && policy_path.exists() {
        let old: TrainConfig = serde_json::from_str(&crate::error::read_to_string(&config_path)?)
            .map_err(|e| Error::invalid(&config_path, "-", e.to_string()))?;
        let same = TrainConfig {
            episodes: config.episodes,
            ..old.clone()
        };
        if &same != config {
            return Err(Error::config(
                "resume",
                format!(
                    "{} was trained with another configuration; only --episodes may change",
                    dir.display()
                ),
            ));
        }
        let p = PolicyFile::load(&policy_path)?;
        curve::truncate(&curve_path, p.counters.episodes)?;
        // Killed between the policy and its curve row: the row is in the policy.
        let last = curve::read_rows(&curve_path)?.pop().map(|r| r.episode);
        if let Some(row) = &p.counters.last_test
            && last != Some(row.episode)
        {
            curve::append(&curve_path, row)?;
        }
        (
            Agent::from_parts(p.value, crate::learn::QLambda::new(config.params.clone())),
            p.counters,
        )
    } else {
        if resume {
            crate::error::note!("note: {} has no policy yet; starting afresh", dir.display());
        }
        let enc = env.encoder();
        let agent = Agent::new(
            config.spec.repr.kind,
            enc.tiles_per_input(),
            config.spec.repr.table_size,
            config.params.clone(),
        );
        write_json(&config_path, config)?;
        curve::create(&curve_path)?;
        (agent, TrainCounters::default())
    };

    let free = config
        .random_starts
        .then(|| FreeSpace::new(&world, robot.radius_m() + 0.05, 0.1));
    let name = run_name(config);
    let session_start = Instant::now();
    let wall_before = counters.wall_time_s;
    let mut pairs: HashSet<u64> = HashSet::new();
    let mut last_test = None;
    let mut summary = None;
    let (mut last_commit, mut committed) = (Instant::now(), counters.episodes);
    while counters.episodes < config.episodes {
        let episode = counters.episodes;
        let mut rng = stream(
            crate::env::episode_seed(config.seed, episode),
            Stream::Starts,
        );
        let start = match &free {
            Some(f) => f.sample(&world, &mut rng).unwrap_or(world.starts[0]),
            None => world.starts[rng.random_range(0..world.starts.len())],
        };
        let mut observer = match recorder {
            Some(r) => r.open(&env, &name, episode)?,
            None => None,
        };
        let mut null = NullObserver;
        let looking: &mut dyn EpisodeObserver = match observer.as_deref_mut() {
            Some(o) => o,
            None => &mut null,
        };
        // Randomised dynamics: this episode in an environment of its own draw.
        let mut drawn = None;
        if !config.randomize.is_empty() {
            let mut rng = stream(
                crate::env::episode_seed(config.seed, episode),
                Stream::Randomize,
            );
            let dynamics =
                crate::sim::randomize::draw(&config.dynamics, &config.randomize, &mut rng)?;
            drawn = Some(build_env(
                &config.spec,
                &world,
                &robot,
                config.backend,
                &dynamics,
            )?);
        }
        let r = train_episode(
            drawn.as_mut().unwrap_or(&mut env),
            &mut agent,
            config.seed,
            episode,
            start,
            looking,
        )?;
        pairs.extend(agent.last_pairs());
        if let Some(o) = observer {
            o.close()?;
        }
        if agent.value.overflowed() {
            return Err(Error::invalid(
                dir,
                "spec.repr.table_size",
                format!(
                    "the value function holds its capacity of {} tiles and cannot learn more \
                     (episode {episode}); train with a larger table_size",
                    config.spec.repr.table_size
                ),
            ));
        }
        counters.episodes += 1;
        counters.train_collisions += u64::from(r.outcome == Outcome::Collision);
        counters.train_successes += u64::from(r.outcome == Outcome::Goal);
        counters.basic_actions += r.basic_actions as u64;
        counters.qualitative_actions += r.qualitative_actions as u64;
        let due =
            counters.episodes % config.test_every == 0 || counters.episodes == config.episodes;
        if due {
            let first_run = config
                .test_noise
                .first_run(counters.episodes, world.starts.len());
            let test = test_all(&mut env, &mut agent, config.seed, first_run, &world.starts)?;
            counters.test_collisions += test.collisions as u64;
            if test.successes == test.runs {
                counters.first_full_success.get_or_insert(counters.episodes);
                counters.full_success_since.get_or_insert(counters.episodes);
            } else {
                counters.full_success_since = None;
            }
            let this = BestTest {
                episode: counters.episodes,
                successes: test.successes,
                runs: test.runs,
                mean_basic_actions: test.mean_basic_actions,
            };
            let improved = counters.best.is_none_or(|b| this.beats(&b));
            if improved {
                counters.best = Some(this);
            }
            counters.wall_time_s = wall_before + session_start.elapsed().as_secs_f64();
            let row = CurveRow {
                episode: counters.episodes,
                train_collisions: counters.train_collisions,
                train_successes: counters.train_successes,
                test_successes: test.successes,
                test_starts: test.runs,
                test_collisions: test.collisions,
                test_truncations: test.truncations,
                mean_qualitative_actions: test.mean_qualitative_actions,
                mean_basic_actions: test.mean_basic_actions,
            };
            counters.last_test = Some(row.clone());
            let checkpoint = config
                .checkpoint_every
                .is_some_and(|k| counters.episodes.is_multiple_of(k));
            let commit = counters.episodes == config.episodes
                || checkpoint
                || super::stop::requested()
                || last_commit.elapsed().as_secs_f64() >= COMMIT_EVERY_S;
            if improved || checkpoint || commit {
                let file = PolicyFile::of_run(config, &counters, &agent.value);
                // The best policy and any checkpoint before `policy.qnav`: a run killed in
                // between resumes from the previous commit and writes them again, identically.
                if improved {
                    file.save(&dir.join(BEST_POLICY))?;
                }
                if checkpoint {
                    let ck = dir.join("checkpoints");
                    std::fs::create_dir_all(&ck).map_err(|e| Error::io(&ck, e))?;
                    file.save(&checkpoint_path(dir, counters.episodes))?;
                }
                if commit {
                    file.save(&policy_path)?;
                    last_commit = Instant::now();
                    committed = counters.episodes;
                }
            }
            // The commit point is `policy.qnav`: it holds this row, so a run killed before the
            // row is written resumes with it, and rows after it are trained again, identically.
            curve::append(&curve_path, &row)?;
            let (ok, runs) = (test.successes, test.runs);
            let s = make_summary(config, &counters, &agent, ok, runs, pairs.len());
            write_json(&summary_path, &s)?;
            summary = Some(s);
            last_test = Some((test.successes, test.runs));
        }
        progress(Progress {
            episode: counters.episodes,
            episodes: config.episodes,
            last_test,
        });
        if counters.episodes < config.episodes && super::stop::requested() {
            // Stopped where the policy was not committed yet: committed here.
            if committed != counters.episodes {
                counters.wall_time_s = wall_before + session_start.elapsed().as_secs_f64();
                PolicyFile::of_run(config, &counters, &agent.value).save(&policy_path)?;
            }
            let (successes, starts) = counters
                .last_test
                .as_ref()
                .map_or((0, 0), |r| (r.test_successes, r.test_starts));
            let mut s = make_summary(config, &counters, &agent, successes, starts, pairs.len());
            s.interrupted = true;
            write_json(&summary_path, &s)?;
            return Ok(s);
        }
    }
    match summary {
        Some(s) => Ok(s),
        // Nothing left to do (resumed a finished run): report what is on disk.
        None => {
            let p = PolicyFile::load(&policy_path)?;
            let last = curve::read_rows(&curve_path)?.pop();
            let (successes, starts) = last.map_or((0, 0), |r| (r.test_successes, r.test_starts));
            Ok(make_summary(
                config,
                &p.counters,
                &agent,
                successes,
                starts,
                0,
            ))
        }
    }
}
