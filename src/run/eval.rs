//! Evaluating a saved policy: greedy runs from every start of a world, possibly another world than
//! the one it was trained in, with landmarks off, without a goal, on another backend.

use super::policy_file::PolicyFile;
use super::stop::StopToken;
use crate::agent::episode::{Agent, TestResult, summarize_runs, test_episode};
use crate::agent::setup::build_env;
use crate::env::{EpisodeObserver, NavEnv, NullObserver};
use crate::error::Result;
use crate::geom::Pose2;
use crate::learn::QLambda;
use crate::sim::{BackendKind, DynamicsProfile};
use crate::world::World;
use crate::world::regions::Region;

/// How to evaluate.
#[derive(Debug, Clone)]
pub struct EvalConfig {
    /// World to run in.
    pub world: World,
    /// Its regions, for the measures of the runs' trajectories (the runs never see them).
    pub regions: Vec<Region>,
    /// Robot (name or path).
    pub robot: String,
    /// Values for the robot description's `<xacro:arg>`s.
    pub xacro_args: crate::robot::urdf::XacroArgs,
    /// Backend.
    pub backend: BackendKind,
    /// Dynamics.
    pub dynamics: DynamicsProfile,
    /// See landmarks (false: the unknown colour everywhere).
    pub landmarks: bool,
    /// Whether the goal ends a run.
    pub goal: bool,
    /// Basic actions per run at most (default: the policy's episode cap).
    pub max_basic_actions: Option<usize>,
    /// Seed for the runs' noise.
    pub seed: u64,
}

impl EvalConfig {
    /// A greedy test as the training run of `config` tested: its world, robot, backend and
    /// dynamics, landmarks on, the goal ending a run, the run's seed.
    pub fn for_run(config: &super::config::TrainConfig) -> Result<Self> {
        let (world, regions) = crate::bundled::world_annotated(&config.world)?;
        Ok(Self {
            world,
            regions,
            robot: config.robot.clone(),
            xacro_args: config.xacro_args.clone(),
            backend: config.backend,
            dynamics: config.dynamics.clone(),
            landmarks: true,
            goal: true,
            max_basic_actions: None,
            seed: config.seed,
        })
    }
}

/// The runs and their trajectories.
#[derive(Debug, Clone)]
pub struct EvalResult {
    /// Totals and per-run outcomes.
    pub test: TestResult,
    /// Each run's poses after every basic action.
    pub trajectories: Vec<Vec<Pose2>>,
}

/// An evaluation ready to run: the environment and the agent built from a policy file.
pub struct Evaluation {
    env: NavEnv,
    agent: Agent,
    config: EvalConfig,
    stop: StopToken,
}

impl Evaluation {
    /// Builds the environment the policy is evaluated in.
    pub fn new(policy: &PolicyFile, config: &EvalConfig) -> Result<Self> {
        let robot = crate::bundled::robot_with_args(&config.robot, &config.xacro_args)?;
        let mut spec = policy.spec.clone();
        spec.repr.landmarks = spec.repr.landmarks && config.landmarks;
        spec.env.goal = config.goal;
        if let Some(n) = config.max_basic_actions {
            spec.env.max_basic_actions = n;
        }
        let mut env = build_env(
            &spec,
            &config.world,
            &robot,
            config.backend,
            &config.dynamics,
        )?;
        env.record_trajectory(true);
        policy.spec.check_value(&policy.value)?;
        let tilings = env.encoder().tiles_per_input();
        if policy.value.features_per_state() != tilings {
            return Err(crate::Error::config(
                "value.tilings",
                format!(
                    "{} active features per state, but its representation has {tilings} in {}",
                    policy.value.features_per_state(),
                    config.world.name
                ),
            ));
        }
        let agent = Agent::from_parts(policy.value.clone(), QLambda::new(policy.params.clone()));
        Ok(Self {
            env,
            agent,
            config: config.clone(),
            stop: StopToken::new(),
        })
    }

    /// The evaluation, stopping before its next run once `stop` is set: the runs so far are the
    /// result (fewer than the world's starts), and a recording of them stays whole.
    pub fn stop_on(mut self, stop: &StopToken) -> Self {
        self.stop = stop.clone();
        self
    }

    /// The environment (what a recording of the runs needs to know).
    pub fn env(&self) -> &NavEnv {
        &self.env
    }

    /// Runs the policy greedily from every start of the world, one run after another, each
    /// shown to `observer` as run `i` for start `i`.
    pub fn run(&mut self, observer: &mut dyn EpisodeObserver) -> Result<EvalResult> {
        let mut runs = Vec::new();
        let mut trajectories = Vec::new();
        for (i, start) in self.config.world.starts.iter().enumerate() {
            if self.stop.requested() {
                break;
            }
            runs.push(test_episode(
                &mut self.env,
                &mut self.agent,
                self.config.seed,
                i as u64,
                *start,
                observer,
            )?);
            trajectories.push(self.env.trajectory().to_vec());
        }
        Ok(EvalResult {
            test: summarize_runs(runs),
            trajectories,
        })
    }
}

/// Runs the policy greedily from every start of the world.
pub fn evaluate(policy: &PolicyFile, config: &EvalConfig) -> Result<EvalResult> {
    Evaluation::new(policy, config)?.run(&mut NullObserver)
}
