//! The navigation environment, Gymnasium-shaped: `reset(seed, start)` gives the first observation,
//! `step(action)` runs one *qualitative* action and gives the next observation, the reward, and
//! whether the episode terminated (goal, collision) or was truncated (action cap).
//!
//! A qualitative action (the paper's Sec. 3) repeats one basic action until the representation's
//! observation changes, the episode ends, or `max_repeats` is hit, so the learner never sees a
//! transition from an observation to itself.

use crate::error::Result;
use crate::geom::Pose2;
use crate::repr::{Encoded, Encoder, Encoding};
use crate::rng::{Rng, Stream};
use crate::sensors::{Observation, Sensors};
use crate::sim::{ActionOutcome, BasicAction, Simulator};
use crate::world::World;
use serde::{Deserialize, Serialize};

/// Episode rules.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct EnvConfig {
    /// Basic actions per episode before it is truncated.
    pub max_basic_actions: usize,
    /// Basic actions per qualitative action at most (in open space or turning on the spot the
    /// observation may not change for a long time).
    pub max_repeats: usize,
    /// Whether reaching the goal ends the episode (off: the paper's Fig. 8/9 runs).
    pub goal: bool,
}

impl Default for EnvConfig {
    fn default() -> Self {
        Self {
            max_basic_actions: 1500,
            max_repeats: 50,
            goal: true,
        }
    }
}

/// Rewards (Eq. 7).
pub const GOAL_REWARD: f64 = 1.0;
/// Reward for wall contact.
pub const COLLISION_REWARD: f64 = -1.0;

/// How an episode ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Outcome {
    /// Still running.
    Running,
    /// Reached the goal (terminated, +1).
    Goal,
    /// Touched a wall (terminated, -1).
    Collision,
    /// Hit the action cap (truncated).
    Truncated,
}

/// One qualitative step.
#[derive(Debug, Clone)]
pub struct Step {
    /// The observation after the step, encoded.
    pub encoding: Encoding,
    /// Reward.
    pub reward: f64,
    /// Goal or collision: a true end of the task (no bootstrap).
    pub terminated: bool,
    /// Action cap: the task went on (bootstrap).
    pub truncated: bool,
    /// How the episode stands.
    pub outcome: Outcome,
    /// Basic actions this qualitative action took.
    pub basic_actions: usize,
}

/// What an [`EpisodeObserver`] sees at one instant: the simulator, the raw observation and, when a
/// representation encoded it, what the learner saw.
#[derive(Clone, Copy)]
pub struct Snapshot<'a> {
    /// The simulator (pose, robot, backend).
    pub sim: &'a Simulator,
    /// What the sensors read.
    pub observation: &'a Observation,
    /// The observation as the learner's representation encoded it (none in open-loop drives).
    pub encoding: Option<&'a Encoding>,
}

/// Watches episodes as they run, to record them (see `crate::record`). It only looks: the
/// episode is the same with or without one. Runs pass it explicitly
/// ([`NavEnv::step_observed`]), so a run that records nothing pays one branch per basic action.
pub trait EpisodeObserver {
    /// Whether it looks at all: runs skip the work only an observer needs (the action values
    /// again, an extra lidar scan) when it does not.
    fn active(&self) -> bool {
        true
    }
    /// An episode began: the robot stands at rest at its start. `episode` numbers it in its run.
    fn begin_episode(&mut self, _episode: u64, _now: Snapshot<'_>) {}
    /// A basic action ended; `ended` is how the episode ended with it, if it did.
    fn basic_action(
        &mut self,
        _action: BasicAction,
        _outcome: &ActionOutcome,
        _ended: Option<Outcome>,
        _now: Snapshot<'_>,
    ) {
    }
    /// A qualitative action ended, after its last basic action: `action` is the learner's action
    /// index and `q` the action values it was chosen by, if a learner chose it.
    fn qualitative_action(&mut self, _action: usize, _q: Option<&[f64]>, _step: &Step) {}
}

/// An observer that looks at nothing: what a run without a recording passes.
#[derive(Debug, Clone, Copy, Default)]
pub struct NullObserver;

impl EpisodeObserver for NullObserver {
    fn active(&self) -> bool {
        false
    }
}

/// An observer whose output is completed when its episode is over (a recording file).
pub trait ClosingObserver: EpisodeObserver {
    /// Completes the output.
    fn close(self: Box<Self>) -> Result<()>;
}

/// The environment.
pub struct NavEnv {
    sim: Simulator,
    sensors: Sensors,
    encoder: Encoder,
    world: World,
    config: EnvConfig,
    rng_dynamics: Rng,
    rng_sensors: Rng,
    basic_actions: usize,
    observation: Observation,
    encoding: Encoding,
    /// The encoding before the current step's basic actions, kept to reuse its buffer.
    before: Encoded,
    trajectory: Option<Vec<Pose2>>,
    /// The representation reads no lidar and the lidar draws no noise: steps without an
    /// observer leave the scan out (see [`Sensors::observe_landmarks`]).
    landmarks_suffice: bool,
}

impl NavEnv {
    /// An environment; the robot waits at the world's first start until `reset`.
    pub fn new(
        sim: Simulator,
        sensors: Sensors,
        encoder: Encoder,
        world: World,
        config: EnvConfig,
    ) -> Self {
        let rng_dynamics = crate::rng::stream(0, Stream::Dynamics);
        let mut rng_sensors = crate::rng::stream(0, Stream::Sensors);
        let observation = sensors.observe(sim.backend(), &mut rng_sensors);
        let encoding = encoder.encode(&observation);
        let landmarks_suffice = !encoder.reads_lidar() && sensors.lidar_draws_nothing();
        Self {
            landmarks_suffice,
            sim,
            sensors,
            encoder,
            world,
            config,
            rng_dynamics,
            rng_sensors,
            basic_actions: 0,
            observation,
            before: encoding.encoded.clone(),
            encoding,
            trajectory: None,
        }
    }

    /// Records the pose after every basic action (for pictures and replays).
    pub fn record_trajectory(&mut self, on: bool) {
        self.trajectory = on.then(Vec::new);
    }

    /// Whether the poses of each episode are being recorded.
    pub fn is_recording_trajectory(&self) -> bool {
        self.trajectory.is_some()
    }

    /// The recorded poses of the current episode.
    pub fn trajectory(&self) -> &[Pose2] {
        self.trajectory.as_deref().unwrap_or(&[])
    }

    /// The episode rules.
    pub fn config(&self) -> &EnvConfig {
        &self.config
    }

    /// Changes the episode rules.
    pub fn set_config(&mut self, config: EnvConfig) {
        self.config = config;
    }

    /// The world.
    pub fn world(&self) -> &World {
        &self.world
    }

    /// The encoder.
    pub fn encoder(&self) -> &Encoder {
        &self.encoder
    }

    /// The simulator.
    pub fn sim(&self) -> &Simulator {
        &self.sim
    }

    /// The sensors.
    pub fn sensors(&self) -> &Sensors {
        &self.sensors
    }

    /// The current instant, for an [`EpisodeObserver`].
    pub fn snapshot(&self) -> Snapshot<'_> {
        Snapshot {
            sim: &self.sim,
            observation: &self.observation,
            encoding: Some(&self.encoding),
        }
    }

    /// The latest raw observation. After a step without an observer, a representation that
    /// reads no lidar leaves its scan empty.
    pub fn observation(&self) -> &Observation {
        &self.observation
    }

    /// Basic actions since the reset.
    pub fn basic_actions(&self) -> usize {
        self.basic_actions
    }

    /// Starts an episode at `start`. The episode's noise comes from `seed` alone, so an episode
    /// can be replayed from its seed.
    pub fn reset(&mut self, seed: u64, start: Pose2) -> Result<Encoding> {
        self.rng_dynamics = crate::rng::stream(seed, Stream::Dynamics);
        self.rng_sensors = crate::rng::stream(seed, Stream::Sensors);
        self.sim.reset(start);
        self.basic_actions = 0;
        self.sensors.observe_into(
            self.sim.backend(),
            &mut self.rng_sensors,
            &mut self.observation,
        );
        self.encoder
            .encode_into(&self.observation, &mut self.encoding);
        if let Some(t) = &mut self.trajectory {
            t.clear();
            t.push(self.sim.pose());
        }
        Ok(self.encoding.clone())
    }

    /// Runs one qualitative action (index into [`BasicAction::ALL`]).
    pub fn step(&mut self, action: usize) -> Step {
        self.step_observed(action, &mut NullObserver)
    }

    /// Runs one qualitative action and shows every basic action of it to `observer`.
    pub fn step_observed(&mut self, action: usize, observer: &mut dyn EpisodeObserver) -> Step {
        // An index past the actions is the caller's bug (a learner with another action count),
        // never an input to guess at.
        assert!(
            action < BasicAction::ALL.len(),
            "action index {action}; expected below {}",
            BasicAction::ALL.len()
        );
        let basic = BasicAction::ALL[action];
        self.before.copy_from(&self.encoding.encoded);
        let mut taken = 0;
        let outcome = loop {
            let out = self.sim.act(basic, &mut self.rng_dynamics);
            taken += 1;
            self.basic_actions += 1;
            if let Some(t) = &mut self.trajectory {
                t.push(out.pose);
            }
            // A scan that neither the learner nor an observer reads is not taken.
            let (backend, obs) = (self.sim.backend(), &mut self.observation);
            if self.landmarks_suffice && !observer.active() {
                self.sensors
                    .observe_landmarks_into(backend, &mut self.rng_sensors, obs);
            } else {
                self.sensors
                    .observe_into(backend, &mut self.rng_sensors, obs);
            }
            obs.contact |= out.contact;
            self.encoder
                .encode_into(&self.observation, &mut self.encoding);
            // A collision ends the task even if the goal was touched in the same action.
            let ended = if out.contact {
                Some(Outcome::Collision)
            } else if self.config.goal && self.world.goal.contains(&out.pose.position()) {
                Some(Outcome::Goal)
            } else if self.basic_actions >= self.config.max_basic_actions {
                Some(Outcome::Truncated)
            } else {
                None
            };
            observer.basic_action(basic, &out, ended, self.snapshot());
            if let Some(end) = ended {
                break end;
            }
            if self.encoding.encoded != self.before || taken >= self.config.max_repeats {
                break Outcome::Running;
            }
        };
        let reward = match outcome {
            Outcome::Goal => GOAL_REWARD,
            Outcome::Collision => COLLISION_REWARD,
            _ => 0.0,
        };
        Step {
            encoding: self.encoding.clone(),
            reward,
            terminated: matches!(outcome, Outcome::Goal | Outcome::Collision),
            truncated: outcome == Outcome::Truncated,
            outcome,
            basic_actions: taken,
        }
    }
}

/// The seed of episode `episode` of a run with seed `seed`: episodes draw from their own streams,
/// so a resumed run replays exactly what an uninterrupted one would have done.
pub fn episode_seed(seed: u64, episode: u64) -> u64 {
    let mut z = seed ^ episode.wrapping_mul(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}
