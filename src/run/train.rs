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

use super::config::{
    BEST_POLICY, CONFIG_FILE, POLICY_FILE, SUMMARY_FILE, TrainConfig, checkpoint_path, run_name,
};
use super::curve::{self, CurveRow};
use super::policy_file::{BestTest, PolicyFile, TrainCounters};
use super::stop::StopToken;
use super::summary::{Summary, make_summary};
use crate::agent::episode::{Agent, test_all, train_episode};
use crate::agent::setup::build_env;
use crate::env::{ClosingObserver, EpisodeObserver, NavEnv, NullObserver, Outcome};
use crate::error::{Error, Result, write_json};
use crate::rng::{Stream, stream};
use crate::world::free_space::FreeSpace;
use rand::Rng;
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

/// Seconds between rewrites of `policy.qnav` at tests (always at the end, a checkpoint or a stop):
/// color-distance's reaches 46 MB, and a run killed outright trains again what followed, identically.
pub const COMMIT_EVERY_S: f64 = 10.0;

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

/// Trains into `dir` as `options` say.
pub fn train(config: &TrainConfig, dir: &Path, options: &TrainOptions<'_>) -> Result<Summary> {
    let TrainOptions {
        resume,
        progress,
        recorder,
        ref stop,
    } = *options;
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
    let _lock = super::lock::RunLock::acquire(dir)?;
    super::lock::remove_stale_temporaries(dir)?;
    let (config_path, curve_path, policy_path, summary_path) = (
        dir.join(CONFIG_FILE),
        dir.join(curve::CURVE_FILE),
        dir.join(POLICY_FILE),
        dir.join(SUMMARY_FILE),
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
                    "{} was trained with another configuration; only `episodes` may change",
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
            eprintln!("note: {} has no policy yet; starting afresh", dir.display());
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
                || stop.requested()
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
        if let Some(progress) = progress {
            progress(Progress {
                episode: counters.episodes,
                episodes: config.episodes,
                last_test,
            });
        }
        if counters.episodes < config.episodes && stop.requested() {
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
