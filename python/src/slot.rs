//! One environment and its episode bookkeeping: the seed and episode number every random draw
//! comes from, as in `qnav train` (episode k of a run with seed s draws from `episode_seed(s, k)`),
//! and whether a step is allowed now.

use crate::layout::ObsData;
use crate::settings::{Shared, StartChoice};
use qnav::Pose2;
use qnav::{EpisodeObserver, NavEnv, Outcome, episode_seed};
use std::sync::Arc;

/// An observer that reads nothing but says it looks, so that `NavEnv` takes the lidar scan on
/// every basic action: the observation needs it (lidar ranges, RLPR bits) even when the
/// representation does not. Taking it draws no random number unless the lidar is noisy, and then
/// the representation-only path is not taken anyway, so the episode is the same.
struct ScanNeeded;

impl EpisodeObserver for ScanNeeded {}

/// Why a step was refused.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Refused {
    /// No reset yet.
    NotReset,
    /// The episode ended; a reset must come first.
    Ended,
}

impl Refused {
    /// What to tell the caller.
    pub fn message(self) -> &'static str {
        match self {
            Refused::NotReset => "call reset() before step()",
            Refused::Ended => {
                "the episode has ended (terminated or truncated); call reset() before step()"
            }
        }
    }
}

/// What `info` reports.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct InfoData {
    /// How the episode stands.
    pub outcome: Outcome,
    /// Basic actions of the last step (0 after a reset).
    pub basic_actions: usize,
    /// Basic actions since the reset.
    pub episode_basic_actions: usize,
    /// Ground-truth pose, heading wrapped to (-pi, pi].
    pub pose: [f64; 3],
    /// The episode's number since the last seeded reset.
    pub episode: u64,
}

/// One transition (or a reset, with reward 0 and neither flag set).
#[derive(Debug, Clone)]
pub struct StepData {
    /// The observation after it.
    pub obs: ObsData,
    /// Reward.
    pub reward: f64,
    /// Goal or collision.
    pub terminated: bool,
    /// The basic-action cap.
    pub truncated: bool,
    /// The info.
    pub info: InfoData,
}

/// One environment.
pub struct Slot {
    shared: Arc<Shared>,
    env: NavEnv,
    /// Built and never reset: a seeded reset may use it as it is.
    fresh: bool,
    run_seed: Option<u64>,
    episode: u64,
    running: Option<bool>,
}

// SAFETY: `NavEnv` is not `Send` only because it holds its backend as `Box<dyn Backend>`; every
// backend it can hold here comes from `BackendKind::build_with` (planar, reference, full), and
// each of those is `Send` (checked below at compile time). A slot is only ever used by one thread
// at a time (behind a mutex or an exclusive borrow).
unsafe impl Send for Slot {}

/// A `NavEnv` that may move to another thread: built by `Shared::build_env`, so its backend is
/// one of the `Send` ones (the same argument as for [`Slot`]).
pub struct SendEnv(pub NavEnv);

// SAFETY: as for `Slot`.
unsafe impl Send for SendEnv {}

/// Fails to compile if a backend or another part of `NavEnv` stops being `Send`.
#[allow(dead_code)]
fn parts_are_send() {
    fn send<T: Send>() {}
    send::<qnav::sim::planar::PlanarBackend>();
    send::<qnav::sim::reference::ReferenceBackend>();
    send::<qnav::sim::full::FullBackend>();
    send::<qnav::sensors::Sensors>();
    send::<qnav::repr::Encoder>();
    send::<qnav::world::World>();
    send::<qnav::sensors::Observation>();
    send::<qnav::repr::Encoding>();
    send::<qnav::rng::Rng>();
    send::<qnav::robot::DiffDrive>();
    send::<qnav::sim::DynamicsProfile>();
}

impl Slot {
    /// A new environment, not reset yet.
    pub fn new(shared: Arc<Shared>) -> qnav::Result<Self> {
        let env = shared.build_env()?;
        Ok(Slot {
            shared,
            env,
            fresh: true,
            run_seed: None,
            episode: 0,
            running: None,
        })
    }

    /// The settings.
    pub fn shared(&self) -> &Shared {
        &self.shared
    }

    /// The environment.
    pub fn env(&self) -> &NavEnv {
        &self.env
    }

    /// Whether it was ever seeded (a reset without a seed then continues its episodes).
    pub fn seeded(&self) -> bool {
        self.run_seed.is_some()
    }

    /// Starts an episode. With a seed: episode 0 of that seed, in a freshly built environment;
    /// without: the next episode. The start is `start` or drawn from the episode's own stream as
    /// `qnav train` draws it (a world start, or a free pose with `random_starts`).
    pub fn reset(
        &mut self,
        seed: Option<u64>,
        start: Option<StartChoice>,
    ) -> qnav::Result<StepData> {
        let run_seed = match (seed, self.run_seed) {
            (Some(s), _) => {
                if !self.fresh {
                    self.env = self.shared.build_env()?;
                }
                self.episode = 0;
                s
            }
            (None, Some(s)) => {
                self.episode += 1;
                s
            }
            (None, None) => {
                return Err(qnav::Error::config(
                    "seed",
                    "the first reset needs a seed (the Python layer draws one)",
                ));
            }
        };
        self.run_seed = Some(run_seed);
        self.fresh = false;
        let ep_seed = episode_seed(run_seed, self.episode);
        let start = match start {
            Some(StartChoice::Index(i)) => self.shared.world.starts[i],
            Some(StartChoice::Pose(p)) => p,
            None => self.shared.draw_start(ep_seed),
        };
        let encoding = self.env.reset(ep_seed, start)?;
        self.running = Some(true);
        Ok(StepData {
            obs: self.obs_data(&encoding),
            reward: 0.0,
            terminated: false,
            truncated: false,
            info: self.info(Outcome::Running, 0),
        })
    }

    /// One action (an index into forward, left, right; checked by the caller).
    pub fn step(&mut self, action: usize) -> Result<StepData, Refused> {
        match self.running {
            None => return Err(Refused::NotReset),
            Some(false) => return Err(Refused::Ended),
            Some(true) => {}
        }
        let step = if self.shared.scan_for_obs() {
            self.env.step_observed(action, &mut ScanNeeded)
        } else {
            self.env.step(action)
        };
        self.running = Some(!(step.terminated || step.truncated));
        Ok(StepData {
            obs: self.obs_data(&step.encoding),
            reward: step.reward,
            terminated: step.terminated,
            truncated: step.truncated,
            info: self.info(step.outcome, step.basic_actions),
        })
    }

    fn obs_data(&self, encoding: &qnav::repr::Encoding) -> ObsData {
        ObsData::new(
            &self.shared.layout,
            &self.env,
            encoding,
            &self.shared.pose_bounds,
        )
    }

    fn info(&self, outcome: Outcome, basic_actions: usize) -> InfoData {
        let p: Pose2 = self.env.sim().pose();
        InfoData {
            outcome,
            basic_actions,
            episode_basic_actions: self.env.basic_actions(),
            pose: [p.x_m, p.y_m, qnav::geom::wrap_angle(p.heading_rad)],
            episode: self.episode,
        }
    }
}

/// The outcome's name as an interned Python string, made once per interpreter.
pub fn outcome_py<'py>(
    py: pyo3::Python<'py>,
    o: Outcome,
) -> &'py pyo3::Bound<'py, pyo3::types::PyString> {
    match o {
        Outcome::Running => pyo3::intern!(py, "running"),
        Outcome::Goal => pyo3::intern!(py, "goal"),
        Outcome::Collision => pyo3::intern!(py, "collision"),
        Outcome::Truncated => pyo3::intern!(py, "truncated"),
    }
}

/// The outcome's name in `info["outcome"]`.
pub fn outcome_name(o: Outcome) -> &'static str {
    match o {
        Outcome::Running => "running",
        Outcome::Goal => "goal",
        Outcome::Collision => "collision",
        Outcome::Truncated => "truncated",
    }
}
