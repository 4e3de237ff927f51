//! An agent (value function + Q(lambda)) acting in the environment: training episodes and greedy
//! test runs.

use crate::env::{EpisodeObserver, NavEnv, Outcome, episode_seed, lend};
use crate::error::Result;
use crate::geom::Pose2;
use crate::learn::{QLambda, QLambdaParams, ValueFunction};
use crate::repr::ReprKind;
use crate::rng::{Stream, stream};
use serde::Serialize;

/// A learning agent.
#[derive(Debug, Clone)]
pub struct Agent {
    /// Action values.
    pub value: ValueFunction,
    /// The learner and its traces.
    pub learner: QLambda,
    /// (observation, action) pairs taken in the last learning episode, hashed.
    visited: Vec<u64>,
}

impl Agent {
    /// A fresh agent for a representation: tabular for discrete keys, tile-coded otherwise.
    pub fn new(
        kind: ReprKind,
        tiles_per_input: usize,
        table_size: usize,
        params: QLambdaParams,
    ) -> Self {
        let actions = crate::sim::BasicAction::ALL.len();
        let value = if kind.is_tile_coded() {
            ValueFunction::tile_coded(actions, table_size, tiles_per_input)
        } else {
            ValueFunction::tabular(actions)
        };
        Self::from_parts(value, QLambda::new(params))
    }

    /// An agent from a value function (loaded from a file) and a learner.
    pub fn from_parts(value: ValueFunction, learner: QLambda) -> Self {
        Self {
            value,
            learner,
            visited: Vec::new(),
        }
    }

    /// The (observation, action) pairs the last learning episode took, hashed.
    pub fn last_pairs(&mut self) -> impl Iterator<Item = u64> + '_ {
        self.visited.drain(..)
    }

    fn visit(&mut self, f: &crate::learn::Features, a: usize) {
        let mut coords: Vec<i64> = f.0.iter().map(|x| i64::from(*x)).collect();
        coords.push(a as i64);
        self.visited.push(crate::tiles::hash_coords(&coords));
    }
}

/// What one episode did.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EpisodeResult {
    /// How it ended.
    pub outcome: Outcome,
    /// Qualitative actions.
    pub qualitative_actions: usize,
    /// Basic actions.
    pub basic_actions: usize,
    /// Return (sum of rewards).
    pub reward: f64,
}

/// Runs one episode from `start`. With `learn`, the agent explores epsilon-greedily and updates
/// with Watkins Q(lambda); without, it acts greedily and changes nothing (a test run). All of the
/// episode's randomness comes from (`seed`, `episode`).
pub fn run_episode(
    env: &mut NavEnv,
    agent: &mut Agent,
    seed: u64,
    episode: u64,
    start: Pose2,
    learn: bool,
) -> Result<EpisodeResult> {
    run_episode_observed(env, agent, seed, episode, start, learn, None)
}

/// [`run_episode`], shown to `observer` as it runs (every basic action, and every qualitative
/// action with the action values it was chosen by). The episode is the same with or without one.
pub fn run_episode_observed(
    env: &mut NavEnv,
    agent: &mut Agent,
    seed: u64,
    episode: u64,
    start: Pose2,
    learn: bool,
    mut observer: Option<&mut dyn EpisodeObserver>,
) -> Result<EpisodeResult> {
    let ep_seed = episode_seed(seed, episode);
    let mut rng = stream(ep_seed, Stream::Policy);
    let mut enc = env.reset(ep_seed, start)?;
    if let Some(o) = lend(&mut observer) {
        o.begin_episode(episode, env.snapshot());
    }
    agent.learner.begin_episode();
    agent.visited.clear();
    let mut s = if learn {
        agent.value.features(&enc.encoded)
    } else {
        agent.value.features_readonly(&enc.encoded)
    };
    let mut a = if learn {
        agent.learner.choose(&agent.value, &s, &mut rng).0
    } else {
        agent.learner.greedy(&agent.value, &s, &mut rng)
    };
    let mut result = EpisodeResult {
        outcome: Outcome::Running,
        qualitative_actions: 0,
        basic_actions: 0,
        reward: 0.0,
    };
    loop {
        // Only an observer needs the values again, taken before the update changes them.
        let q = observer.is_some().then(|| agent.value.q_all(&s));
        let step = env.step_observed(a, lend(&mut observer));
        if let Some(o) = lend(&mut observer) {
            o.qualitative_action(a, q.as_deref(), &step);
        }
        result.qualitative_actions += 1;
        result.basic_actions += step.basic_actions;
        result.reward += step.reward;
        enc = step.encoding;
        if !learn {
            if step.terminated || step.truncated {
                result.outcome = step.outcome;
                return Ok(result);
            }
            s = agent.value.features_readonly(&enc.encoded);
            a = agent.learner.greedy(&agent.value, &s, &mut rng);
            continue;
        }
        agent.visit(&s, a);
        let next = agent.value.features(&enc.encoded);
        agent.learner.update(
            &mut agent.value,
            &s,
            a,
            step.reward,
            (!step.terminated).then_some(&next),
        );
        if step.terminated || step.truncated {
            result.outcome = step.outcome;
            return Ok(result);
        }
        let (next_a, was_greedy) = agent.learner.choose(&agent.value, &next, &mut rng);
        agent.learner.after_choice(was_greedy);
        s = next;
        a = next_a;
    }
}

/// Greedy test runs from every start.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TestResult {
    /// Runs that reached the goal.
    pub successes: usize,
    /// Runs that ended in a collision.
    pub collisions: usize,
    /// Runs cut by the action cap.
    pub truncations: usize,
    /// Number of runs (starts).
    pub runs: usize,
    /// Mean qualitative actions per run.
    pub mean_qualitative_actions: f64,
    /// Mean basic actions per run.
    pub mean_basic_actions: f64,
    /// Each run.
    pub per_run: Vec<EpisodeResult>,
}

/// Runs the greedy policy from each start once (test episodes use seeds apart from training's).
pub fn test_all(
    env: &mut NavEnv,
    agent: &mut Agent,
    seed: u64,
    starts: &[Pose2],
) -> Result<TestResult> {
    let mut per_run = Vec::with_capacity(starts.len());
    for (i, start) in starts.iter().enumerate() {
        per_run.push(run_episode(
            env,
            agent,
            seed ^ 0x7e57_7e57,
            i as u64,
            *start,
            false,
        )?);
    }
    Ok(summarize_runs(per_run))
}

/// Totals over runs.
pub fn summarize_runs(per_run: Vec<EpisodeResult>) -> TestResult {
    let n = per_run.len().max(1) as f64;
    TestResult {
        successes: per_run
            .iter()
            .filter(|r| r.outcome == Outcome::Goal)
            .count(),
        collisions: per_run
            .iter()
            .filter(|r| r.outcome == Outcome::Collision)
            .count(),
        truncations: per_run
            .iter()
            .filter(|r| r.outcome == Outcome::Truncated)
            .count(),
        runs: per_run.len(),
        mean_qualitative_actions: per_run
            .iter()
            .map(|r| r.qualitative_actions as f64)
            .sum::<f64>()
            / n,
        mean_basic_actions: per_run.iter().map(|r| r.basic_actions as f64).sum::<f64>() / n,
        per_run,
    }
}
