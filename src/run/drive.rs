//! Open-loop drives: a fixed or random policy over basic actions, recorded per action. This is
//! `qnav sim`: the way to look at a backend, a robot and a world before learning anything.

use super::stop::StopToken;
use crate::env::{EpisodeObserver, NullObserver, Outcome, Snapshot};
use crate::error::{Error, Result};
use crate::geom::Pose2;
use crate::rng::{Stream, stream};
use crate::sensors::{Observation, Sensors};
use crate::sim::{BasicAction, Simulator};
use crate::world::LandmarkId;
use rand::Rng;
use std::fmt::Write as _;

/// Which actions an open-loop drive takes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DrivePolicy {
    /// Uniformly random basic actions.
    Random,
    /// Always forward.
    Forward,
}

/// What a drive does when an action ends in wall contact.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum OnContact {
    /// Keep going from where the robot stopped (it may stay pinned: turns include a forward move).
    Continue,
    /// End the drive.
    Stop,
    /// Start a new episode from the next start pose, as a learning episode would.
    Restart,
}

impl DrivePolicy {
    /// Both policies.
    pub const ALL: [DrivePolicy; 2] = [DrivePolicy::Random, DrivePolicy::Forward];

    /// Lower-case name.
    pub fn name(self) -> &'static str {
        match self {
            DrivePolicy::Random => "random",
            DrivePolicy::Forward => "forward",
        }
    }
}

impl OnContact {
    /// Every choice.
    pub const ALL: [OnContact; 3] = [OnContact::Continue, OnContact::Stop, OnContact::Restart];

    /// Lower-case name.
    pub fn name(self) -> &'static str {
        match self {
            OnContact::Continue => "continue",
            OnContact::Stop => "stop",
            OnContact::Restart => "restart",
        }
    }
}

/// One row of a drive: the state after an action (row 0: the start).
#[derive(Debug, Clone, PartialEq)]
pub struct DriveRecord {
    /// Actions taken so far.
    pub step: usize,
    /// Episode number: starts at 0 and counts restarts after contact.
    pub episode: usize,
    /// Simulated time, seconds.
    pub time_s: f64,
    /// The action that led here (`None` at the start).
    pub action: Option<BasicAction>,
    /// Pose after the action.
    pub pose: Pose2,
    /// Whether the action ended in wall contact.
    pub contact: bool,
    /// Landmark readings after the action.
    pub landmarks: Vec<Option<LandmarkId>>,
}

/// An open-loop drive: `steps` basic actions from `starts[0]`; after a contact, `on_contact`
/// decides (a restart takes the next pose of `starts`, cycling). All randomness comes from `seed`:
/// the policy, action noise and sensor noise each from their own stream.
#[derive(Debug, Clone, PartialEq)]
pub struct Drive<'a> {
    /// Which actions.
    pub policy: DrivePolicy,
    /// Where episodes start.
    pub starts: &'a [Pose2],
    /// What a contact does.
    pub on_contact: OnContact,
    /// Basic actions in all.
    pub steps: usize,
    /// The drive's seed.
    pub seed: u64,
}

impl Drive<'_> {
    /// Runs the drive.
    pub fn run(&self, sim: &mut Simulator, sensors: &Sensors) -> Result<Vec<DriveRecord>> {
        self.run_observed(sim, sensors, &mut NullObserver, &StopToken::new())
    }
}

/// Salt of the seed of the lidar noise that only an observed drive draws: a drive casts landmark
/// rays alone, and the observer's lidar scans must not shift the drive's own sensor stream.
const OBSERVER_LIDAR_SALT: u64 = 0x6c69_6461_7273_6565;

impl Drive<'_> {
    /// [`Drive::run`], shown to `observer`, until `stop` is set (the drive so far is the result,
    /// and a recording of it stays whole): every start is an episode, every action a basic action
    /// that ends its episode on a contact that stops or restarts the drive, or when the drive is
    /// over. The observer also sees a lidar scan after every action, with noise from its own
    /// stream, so the drive's records are the same with or without one.
    pub fn run_observed(
        &self,
        sim: &mut Simulator,
        sensors: &Sensors,
        observer: &mut dyn EpisodeObserver,
        stop: &StopToken,
    ) -> Result<Vec<DriveRecord>> {
        let Drive {
            policy,
            starts,
            on_contact,
            steps,
            seed,
        } = *self;
        if starts.is_empty() {
            return Err(Error::config("drive.starts", "no start pose to drive from"));
        }
        let mut rng_policy = stream(seed, Stream::Policy);
        let mut rng_dyn = stream(seed, Stream::Dynamics);
        let mut rng_sense = stream(seed, Stream::Sensors);
        let mut rng_lidar = stream(seed ^ OBSERVER_LIDAR_SALT, Stream::Sensors);
        let mut out = Vec::with_capacity(steps + 1);
        let mut time_s = 0.0;
        let mut episode = 0;
        // Only an observed drive scans the lidar, from its own stream.
        let begin = |sim: &mut Simulator,
                     rng: &mut crate::rng::Rng,
                     out: &mut Vec<DriveRecord>,
                     observer: &mut dyn EpisodeObserver,
                     rng_lidar: &mut crate::rng::Rng,
                     episode: usize,
                     step: usize,
                     time_s: f64| {
            sim.reset(starts[episode % starts.len()]);
            let pose = sim.pose();
            let (landmarks, distances) = sensors.landmark_scan(sim.backend(), &pose, rng);
            if observer.active() {
                let obs = observation(sensors, sim, rng_lidar, &landmarks, distances, false);
                observer.begin_episode(episode as u64, snapshot(sim, &obs));
            }
            out.push(DriveRecord {
                step,
                episode,
                time_s,
                action: None,
                pose,
                contact: false,
                landmarks,
            });
        };
        begin(
            sim,
            &mut rng_sense,
            &mut out,
            observer,
            &mut rng_lidar,
            episode,
            0,
            time_s,
        );
        for step in 1..=steps {
            if stop.requested() {
                break;
            }
            let action = match policy {
                DrivePolicy::Forward => BasicAction::Forward,
                DrivePolicy::Random => BasicAction::ALL[rng_policy.random_range(0..3)],
            };
            let outcome = sim.act(action, &mut rng_dyn);
            time_s += outcome.duration_s;
            let (landmarks, distances) =
                sensors.landmark_scan(sim.backend(), &outcome.pose, &mut rng_sense);
            let restart = outcome.contact && on_contact == OnContact::Restart && step < steps;
            if observer.active() {
                let stops = outcome.contact && on_contact != OnContact::Continue;
                let ended = if stops || (outcome.contact && step == steps) {
                    Some(Outcome::Collision)
                } else if step == steps {
                    Some(Outcome::Truncated)
                } else {
                    None
                };
                let obs = observation(
                    sensors,
                    sim,
                    &mut rng_lidar,
                    &landmarks,
                    distances,
                    outcome.contact,
                );
                observer.basic_action(action, &outcome, ended, snapshot(sim, &obs));
            }
            out.push(DriveRecord {
                step,
                episode,
                time_s,
                action: Some(action),
                pose: outcome.pose,
                contact: outcome.contact,
                landmarks,
            });
            if outcome.contact && on_contact == OnContact::Stop {
                break;
            }
            if restart {
                episode += 1;
                begin(
                    sim,
                    &mut rng_sense,
                    &mut out,
                    observer,
                    &mut rng_lidar,
                    episode,
                    step,
                    time_s,
                );
            }
        }
        Ok(out)
    }
}

/// What an observer of a drive sees: the drive's landmark readings and a lidar scan of its own.
fn observation(
    sensors: &Sensors,
    sim: &Simulator,
    rng: &mut crate::rng::Rng,
    landmarks: &[Option<LandmarkId>],
    landmark_distances_m: Vec<Option<f64>>,
    contact: bool,
) -> Observation {
    let pose = sim.pose();
    Observation {
        pose,
        landmarks: landmarks.to_vec(),
        landmark_distances_m,
        scan: sensors.lidar_scan(sim.backend(), &pose, rng),
        contact,
    }
}

fn snapshot<'a>(sim: &'a Simulator, observation: &'a Observation) -> Snapshot<'a> {
    Snapshot {
        sim,
        observation,
        encoding: None,
    }
}

/// The drive as CSV: one row per action, landmark readings as ids or `-` for none.
pub fn to_csv(records: &[DriveRecord], rays: usize) -> String {
    let mut s = String::from("step,episode,time_s,action,x_m,y_m,heading_deg,contact");
    for i in 0..rays {
        let _ = write!(s, ",landmark_{i}");
    }
    s.push('\n');
    for r in records {
        let _ = write!(
            s,
            "{},{},{:.3},{},{:.6},{:.6},{:.4},{}",
            r.step,
            r.episode,
            r.time_s,
            r.action.map_or("-", BasicAction::name),
            r.pose.x_m,
            r.pose.y_m,
            r.pose.heading_rad.to_degrees(),
            u8::from(r.contact)
        );
        for l in &r.landmarks {
            match l {
                Some(id) => {
                    let _ = write!(s, ",{id}");
                }
                None => s.push_str(",-"),
            }
        }
        s.push('\n');
    }
    s
}

/// Summary figures of a drive.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DriveSummary {
    /// Actions taken.
    pub steps: usize,
    /// Actions that ended in contact.
    pub contacts: usize,
    /// Path length, metres.
    pub distance_m: f64,
    /// Simulated time, seconds.
    pub time_s: f64,
    /// Episodes (1 + restarts).
    pub episodes: usize,
}

/// Totals over a drive.
pub fn summarize(records: &[DriveRecord]) -> DriveSummary {
    DriveSummary {
        steps: records.iter().filter(|r| r.action.is_some()).count(),
        contacts: records.iter().filter(|r| r.contact).count(),
        distance_m: records
            .windows(2)
            .filter(|w| w[1].action.is_some())
            .map(|w| (w[1].pose.position() - w[0].pose.position()).norm())
            .sum(),
        episodes: records.last().map_or(0, |r| r.episode + 1),
        time_s: records.last().map_or(0.0, |r| r.time_s),
    }
}

/// Checks that the robot can stand at `pose`: on the map (inside the walls' bounding box) and at
/// least its radius from every wall. `field` is the config field the pose came from, for the
/// error (`drive.pose` for `qnav sim`, `observe.pose` for `qnav observe`).
pub fn check_pose(
    world: &crate::world::World,
    robot: &crate::robot::DiffDrive,
    pose: &Pose2,
    field: &str,
) -> Result<()> {
    let p = pose.position();
    if let Some((lo, hi)) = world.wall_bounds()
        && !world.on_map(&p)
    {
        return Err(Error::config(
            field,
            format!(
                "the pose ({:.3}, {:.3}) is off the map of {}; expected a position inside the walls' \
                 bounding box x {:.3}..{:.3}, y {:.3}..{:.3}",
                p.x, p.y, world.name, lo.x, hi.x, lo.y, hi.y
            ),
        ));
    }
    if let Some((d, w)) = world.nearest_wall(&p)
        && d < robot.radius_m()
    {
        return Err(Error::config(
            field,
            format!(
                "the pose ({:.3}, {:.3}) is {d:.3} m from walls[{w}]; expected at least the robot's radius {:.3} m",
                p.x,
                p.y,
                robot.radius_m()
            ),
        ));
    }
    Ok(())
}

/// The start poses of a drive: `pose` alone, or the world's starts from index `start` on, round
/// (restarts go through them in that order). Each must leave the robot clear of the walls.
pub fn drive_starts(
    world: &crate::world::World,
    robot: &crate::robot::DiffDrive,
    pose: Option<Pose2>,
    start: usize,
) -> Result<Vec<Pose2>> {
    let n = world.starts.len();
    let starts: Vec<Pose2> = match pose {
        Some(p) => vec![p],
        None if start < n => (0..n).map(|i| world.starts[(start + i) % n]).collect(),
        None => {
            return Err(Error::config(
                "drive.start",
                format!(
                    "start {start} does not exist; {} has starts 0..{}",
                    world.name,
                    n.saturating_sub(1)
                ),
            ));
        }
    };
    check_pose(world, robot, &starts[0], "drive.pose")?;
    Ok(starts)
}
