//! The training protocol of the paper's Sec. 5: epsilon-greedy Watkins Q(lambda) episodes from the
//! world's starts, and every `test_every` episodes a greedy test from every start (no exploration,
//! no learning). Results are written as they come, atomically, so that an interrupted run leaves a
//! valid directory that `resume` continues exactly where the last test left it.
//!
//! Files in the run directory:
//! - `config.json`: the run's configuration;
//! - `curve.csv`: one row per test;
//! - `summary.json`: the figures so far;
//! - `policy.qnav`: the policy at the last test, committed at most every
//!   [`super::commit::COMMIT_EVERY_S`] while the run goes on and always at its end, a checkpoint
//!   or a stop (see [`super::policy_file`] and [`super::commit`]);
//! - `best-policy.qnav`: the policy at the best test so far: the most successes, then the fewest
//!   basic actions per run (the paper evaluates "the strategy that took the least number of steps
//!   to the goal in the training environment", Sec. 5.2);
//! - `checkpoints/policy-EEEEEEE.qnav` with `checkpoint_every`: the policy after every K-th
//!   episode, to study how what is learnt changes with training time.

use super::commit::Commits;
use super::config::{TrainConfig, run_name};
use super::curve::{self, CURVE_FILE};
use super::policy_file::TrainCounters;
use super::run_dir::RunDir;
use super::stop::StopToken;
use super::summary::{Summary, make_summary};
use crate::agent::episode::{draw_start, random_start_space, test_all_traced, train_episode};
use crate::agent::setup::build_env;
use crate::env::{ClosingObserver, EpisodeObserver, NavEnv, NullObserver};
use crate::error::{Error, Result};
use crate::rng::{Stream, stream};
use crate::robot::DiffDrive;
use crate::world::World;
use crate::world::free_space::FreeSpace;
use std::collections::HashSet;
use std::path::Path;
use std::time::Instant;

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

/// How a training run is run (its configuration says what it is).
#[derive(Clone, Default)]
pub struct TrainOptions<'a> {
    /// Continue the run in the directory from its last test; without, a directory that holds a
    /// run is refused.
    pub resume: bool,
    /// Told after every episode.
    pub progress: Option<&'a (dyn Fn(Progress) + Sync)>,
    /// Chooses training episodes to show to observers (recordings).
    pub recorder: Option<&'a dyn EpisodeRecorder>,
    /// Set, the run stops after its current episode with everything committed, and its summary
    /// says `interrupted`.
    pub stop: StopToken,
}

/// Trains into `dir` as `options` say: the run's directory opened (a fresh start or a resume),
/// then episodes until `config.episodes`, each from a start drawn from its own stream and, with
/// randomised dynamics, in an environment of its own draw; every `test_every` episodes and at the
/// end a greedy test from every start, its row in the curve and what is due committed.
pub fn train(config: &TrainConfig, dir: &Path, options: &TrainOptions<'_>) -> Result<Summary> {
    config.validate()?;
    let mut setting = Setting::load(config)?;
    // Background knowledge is read only for a fresh start: a resumed run's prior is in its policy.
    let prior = || match &config.init_from {
        Some(source) => source.prior(config),
        None => Ok(crate::learn::value::Prior::new()),
    };
    let mut run = RunDir::open(config, dir, options.resume, &setting.env, prior)?;
    let mut commits = Commits::new(config, dir, run.counters.episodes);
    let mut session = Session::new(&run.counters);
    let name = run_name(config);
    let (mut summary, mut last_test) = (None, None);
    while run.counters.episodes < config.episodes {
        let episode = run.counters.episodes;
        let ep_seed = crate::env::episode_seed(config.seed, episode);
        let start = draw_start(&setting.world, setting.free.as_ref(), ep_seed);
        let mut observer = match options.recorder {
            Some(r) => r.open(&setting.env, &name, episode)?,
            None => None,
        };
        let mut drawn = setting.drawn_env(config, ep_seed)?;
        let env = drawn.as_mut().unwrap_or(&mut setting.env);
        let looking: &mut dyn EpisodeObserver = match observer.as_deref_mut() {
            Some(o) => o,
            None => &mut NullObserver,
        };
        let r = train_episode(env, &mut run.agent, config.seed, episode, start, looking)?;
        session.pairs.extend(run.agent.last_pairs());
        if let Some(o) = observer {
            o.close()?;
        }
        check_capacity(config, &run, episode)?;
        run.counters.add_episode(&r);
        let episodes = run.counters.episodes;
        if episodes.is_multiple_of(config.test_every) || episodes == config.episodes {
            let first_run = config
                .test_noise
                .first_run(episodes, setting.world.starts.len());
            // The last test is traced: the run's trajectory figure draws it.
            let (test, traced) = test_all_traced(
                &mut setting.env,
                &mut run.agent,
                config.seed,
                first_run,
                &setting.world.starts,
                episodes == config.episodes,
            )?;
            let (row, improved) = run.counters.add_test(&test, session.wall_time_s());
            let stopping = options.stop.requested();
            commits.after_test(&run.counters, &run.agent.value, improved, stopping)?;
            // The commit point is `policy.qnav`: it holds this row, so a run killed before the
            // row is written resumes with it, and rows after it are trained again, identically.
            curve::append(&run.file(CURVE_FILE), &row)?;
            let mut s = session.summary(config, &run, (test.successes, test.runs));
            run.write_summary(&s)?;
            s.final_test_runs = traced.map(|t| {
                let outcomes = test.per_run.iter().map(|r| r.outcome);
                t.into_iter().zip(outcomes).collect()
            });
            summary = Some(s);
            last_test = Some((test.successes, test.runs));
        }
        if let Some(progress) = options.progress {
            progress(Progress {
                episode: episodes,
                episodes: config.episodes,
                last_test,
            });
        }
        if episodes < config.episodes && options.stop.requested() {
            // Stopped where the policy was not committed yet: committed here.
            commits.at_stop(&mut run.counters, &run.agent.value, session.wall_time_s())?;
            let mut s = session.summary(config, &run, run.counters.last_test_successes());
            s.interrupted = true;
            run.write_summary(&s)?;
            return Ok(s);
        }
    }
    match summary {
        Some(s) => Ok(s),
        // Nothing left to do (resumed a finished run): report what is on disk.
        None => {
            let last = curve::read_rows(&run.file(CURVE_FILE))?.pop();
            let last = last.map_or((0, 0), |r| (r.test_successes, r.test_starts));
            Ok(make_summary(config, &run.counters, &run.agent, last, 0))
        }
    }
}

/// What a run trains in: its world and robot, the environment of its dynamics, and the free
/// space random starts are drawn from.
struct Setting {
    world: World,
    robot: DiffDrive,
    env: NavEnv,
    free: Option<FreeSpace>,
}

impl Setting {
    fn load(config: &TrainConfig) -> Result<Self> {
        let world = crate::bundled::world(&config.world)?;
        let robot = crate::bundled::robot_with_args(&config.robot, &config.xacro_args)?;
        crate::world::file::check_clearance(
            &world,
            robot.radius_m(),
            Path::new(&config.world),
            &robot.name,
        )?;
        let env = build_env(
            &config.spec,
            &world,
            &robot,
            config.backend,
            &config.dynamics,
        )?;
        let free = config
            .random_starts
            .then(|| random_start_space(&world, &robot));
        Ok(Self {
            world,
            robot,
            env,
            free,
        })
    }

    /// With randomised dynamics, the environment of the episode with seed `ep_seed`: dynamics
    /// drawn from its own stream (tests run in `env`, under the run's dynamics themselves).
    fn drawn_env(&self, config: &TrainConfig, ep_seed: u64) -> Result<Option<NavEnv>> {
        if config.randomize.is_empty() {
            return Ok(None);
        }
        let mut rng = stream(ep_seed, Stream::Randomize);
        let dynamics = crate::sim::randomize::draw(&config.dynamics, &config.randomize, &mut rng)?;
        build_env(
            &config.spec,
            &self.world,
            &self.robot,
            config.backend,
            &dynamics,
        )
        .map(Some)
    }
}

/// This process's part of a run: its wall-clock time on top of the sessions before, and the
/// (observation, action) pairs it trained.
struct Session {
    started: Instant,
    wall_before_s: f64,
    pairs: HashSet<u64>,
}

impl Session {
    fn new(counters: &TrainCounters) -> Self {
        Self {
            started: Instant::now(),
            wall_before_s: counters.wall_time_s,
            pairs: HashSet::new(),
        }
    }

    /// The run's wall-clock time over every session, now.
    fn wall_time_s(&self) -> f64 {
        self.wall_before_s + self.started.elapsed().as_secs_f64()
    }

    /// The run's summary now, its last test `successes` of `starts`.
    fn summary(&self, config: &TrainConfig, run: &RunDir, last_test: (usize, usize)) -> Summary {
        make_summary(
            config,
            &run.counters,
            &run.agent,
            last_test,
            self.pairs.len(),
        )
    }
}

/// A value function that filled its table cannot learn more: the run stops with an error.
fn check_capacity(config: &TrainConfig, run: &RunDir, episode: u64) -> Result<()> {
    if !run.agent.value.overflowed() {
        return Ok(());
    }
    Err(Error::invalid(
        &run.dir,
        "spec.repr.table_size",
        format!(
            "the value function holds its capacity of {} tiles and cannot learn more \
             (episode {episode}); train with a larger table_size",
            config.spec.repr.table_size
        ),
    ))
}
