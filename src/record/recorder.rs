//! The recorder: an [`EpisodeObserver`] that turns what it sees into Foxglove messages on the
//! recording's topics, stamped with simulation time, and hands them to its sinks.
//!
//! Time: the first instant is [`EPOCH_NS`]; every basic action advances the clock by its
//! simulated duration; a new episode starts [`EPISODE_GAP_NS`] after the last one ended. So log
//! times increase strictly from instant to instant across the whole recording, and every message's
//! own timestamp is its log time.

use super::frame::{self, ScanLayout, ScanMessage};
use super::path::Path;
use super::rl_step::{self, EpisodeCount};
use super::scene;
use super::setup::RecordingSetup;
use super::sink::Sink;
use super::topics::{EPISODE_GAP_NS, EPOCH_NS, Topic};
use crate::env::{EpisodeObserver, Outcome, Snapshot, Step};
use crate::error::{Error, Result};
use crate::geom::Pose2;
use crate::repr::RlprBits;
use crate::sim::{ActionOutcome, BasicAction};
use foxglove::Encode;
use foxglove::messages::{Log, log};

/// The path is published every this many basic actions (and at the start and end of episodes):
/// it grows with the episode, so publishing it at every action would cost the square of its length.
pub const TRAJECTORY_EVERY: u64 = 10;
/// The RLPR regions R1..R8 are unbounded; they are drawn this many robot sizes out.
pub const RLPR_REACH_D: f64 = 5.0;

/// Messages and bytes written per topic.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct TopicStats {
    /// The topic.
    pub topic: Topic,
    /// Messages.
    pub messages: u64,
    /// Encoded bytes before compression.
    pub bytes: u64,
}

/// What a recording holds.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RecordingStats {
    /// Per topic, in declaration order.
    pub topics: Vec<TopicStats>,
    /// Episodes begun.
    pub episodes: u64,
    /// Basic actions recorded.
    pub basic_actions: u64,
    /// The last log time, nanoseconds.
    pub end_ns: u64,
}

impl RecordingStats {
    /// All messages.
    pub fn messages(&self) -> u64 {
        self.topics.iter().map(|t| t.messages).sum()
    }

    /// All encoded bytes before compression.
    pub fn bytes(&self) -> u64 {
        self.topics.iter().map(|t| t.bytes).sum()
    }
}

struct Slot {
    sink: Box<dyn Sink>,
    failed: Option<Error>,
}

/// Records episodes to its sinks. Attach it to a run as its [`EpisodeObserver`], then
/// [`Recorder::finish`] it: a sink's error stops writing to that sink and is reported there.
pub struct Recorder {
    setup: RecordingSetup,
    topics: Vec<Topic>,
    sinks: Vec<Slot>,
    stats: Vec<TopicStats>,
    clock_ns: Option<u64>,
    count: EpisodeCount,
    episodes: u64,
    basic_actions: u64,
    last_pose: Pose2,
    last_bits: Option<RlprBits>,
    path: Path,
    buf: Vec<u8>,
}

impl Recorder {
    /// A recorder with no sink yet.
    pub fn new(setup: RecordingSetup) -> Self {
        let topics = setup.topics();
        let stats = topics
            .iter()
            .map(|&topic| TopicStats {
                topic,
                messages: 0,
                bytes: 0,
            })
            .collect();
        Self {
            setup,
            topics,
            sinks: Vec::new(),
            stats,
            clock_ns: None,
            count: EpisodeCount {
                episode: 0,
                step: 0,
                basic_actions: 0,
                return_so_far: 0.0,
            },
            episodes: 0,
            basic_actions: 0,
            last_pose: Pose2::new(0.0, 0.0, 0.0),
            last_bits: None,
            path: Path::default(),
            buf: Vec::with_capacity(4096),
        }
    }

    /// Adds a sink and declares the recording's channels on it.
    pub fn add_sink(&mut self, mut sink: Box<dyn Sink>) -> Result<()> {
        let lines = self.setup.sensors.scan == ScanLayout::Lines;
        for t in &self.topics {
            sink.add_channel(t.name(), &t.schema(lines))?;
        }
        self.sinks.push(Slot { sink, failed: None });
        Ok(())
    }

    /// A recorder writing an MCAP file at `path` (created now, so a bad path fails before the run).
    pub fn to_file(setup: RecordingSetup, path: &std::path::Path) -> Result<Self> {
        let mut r = Self::new(setup);
        r.add_sink(Box::new(super::McapSink::create(path)?))?;
        Ok(r)
    }

    /// Completes every sink. The first error of any sink is returned, and its output removed.
    pub fn finish(mut self) -> Result<RecordingStats> {
        let mut first = None;
        for slot in std::mem::take(&mut self.sinks) {
            match slot.failed {
                Some(e) => {
                    slot.sink.abandon();
                    first.get_or_insert(e);
                }
                None => {
                    if let Err(e) = slot.sink.finish() {
                        first.get_or_insert(e);
                    }
                }
            }
        }
        match first {
            Some(e) => Err(e),
            None => Ok(RecordingStats {
                topics: std::mem::take(&mut self.stats),
                episodes: self.episodes,
                basic_actions: self.basic_actions,
                end_ns: self.clock_ns.unwrap_or(EPOCH_NS),
            }),
        }
    }

    /// Gives up: every sink removes what it wrote.
    pub fn abandon(mut self) {
        for slot in std::mem::take(&mut self.sinks) {
            slot.sink.abandon();
        }
    }

    fn now(&self) -> u64 {
        self.clock_ns.unwrap_or(EPOCH_NS)
    }

    /// Writes the message in `self.buf` on `topic` to every sink (or only to `only`).
    fn emit(&mut self, topic: Topic, only: Option<usize>) {
        let Some(channel) = self.topics.iter().position(|t| *t == topic) else {
            return;
        };
        let now = self.now();
        // Counted once for the recording: a scene sent again to a late viewer is not in it.
        if only.is_none() {
            let s = &mut self.stats[channel];
            s.messages += 1;
            s.bytes += self.buf.len() as u64;
        }
        for (i, slot) in self.sinks.iter_mut().enumerate() {
            if slot.failed.is_some() || only.is_some_and(|o| o != i) {
                continue;
            }
            if let Err(e) = slot.sink.write(channel, now, &self.buf) {
                slot.failed = Some(e);
            }
        }
    }

    fn put<T: Encode>(&mut self, topic: Topic, msg: &T) {
        self.put_to(topic, msg, None);
    }

    fn put_to<T: Encode>(&mut self, topic: Topic, msg: &T, only: Option<usize>) {
        self.buf.clear();
        // Encoding into a growing Vec cannot run out of room, the one way prost fails.
        if msg.encode(&mut self.buf).is_ok() {
            self.emit(topic, only);
        }
    }

    fn log(&mut self, level: log::Level, message: String) {
        let msg = Log {
            timestamp: Some(super::convert::timestamp(self.now())),
            level: level as i32,
            message,
            name: "qnav".into(),
            file: String::new(),
            line: 0,
        };
        self.put(Topic::Log, &msg);
    }

    fn tick(&mut self) {
        let now = self.now();
        for slot in &mut self.sinks {
            if slot.failed.is_none()
                && let Err(e) = slot.sink.tick(now)
            {
                slot.failed = Some(e);
            }
        }
    }

    /// The scene to every sink (`None`), or to one that asked for it again.
    fn scene(&mut self, only: Option<usize>) {
        let now = self.now();
        let walls = scene::walls(&self.setup.world, now);
        let goal = scene::goal(&self.setup.world, now);
        let robot = scene::robot(&self.setup.robot, now);
        self.put_to(Topic::Walls, &walls, only);
        self.put_to(Topic::Goal, &goal, only);
        self.put_to(Topic::Robot, &robot, only);
    }

    /// Sinks that want the scene again (a viewer joined), each served alone.
    fn scene_on_demand(&mut self) {
        let wanting: Vec<usize> = (0..self.sinks.len())
            .filter(|&i| self.sinks[i].failed.is_none() && self.sinks[i].sink.wants_scene())
            .collect();
        for i in wanting {
            self.scene(Some(i));
        }
    }

    /// Everything that changes with the robot's motion, at the current time.
    fn instant(&mut self, now_snap: Snapshot<'_>, path_due: bool) {
        let now = self.now();
        let pose = now_snap.observation.pose;
        self.last_pose = pose;
        let links = now_snap.sim.backend().link_poses();
        let tf = frame::tf(now, &pose, &self.setup.sensors, &links);
        self.put(Topic::Tf, &tf);
        let p = frame::pose_in_map(now, &pose);
        self.put(Topic::Pose, &p);
        match frame::scan(now, now_snap.observation, &self.setup.sensors) {
            ScanMessage::Laser(m) => self.put(Topic::Scan, &m),
            ScanMessage::Lines(m) => self.put(Topic::Scan, &m),
        }
        let rays = frame::landmark_rays(now, now_snap.observation, &self.setup.sensors);
        self.put(Topic::Landmarks, &rays);
        let bits = match now_snap.encoding {
            Some(e) => e.rlpr,
            None => self.setup.encoder.rlpr(now_snap.observation).bits(),
        };
        // The regions are locked to the robot: they need writing only when their shading changes.
        if self.last_bits != Some(bits) {
            let reach = RLPR_REACH_D * self.setup.robot.size_m();
            let m = frame::rlpr(now, self.setup.encoder.regions(), bits, reach);
            self.put(Topic::Rlpr, &m);
            self.last_bits = Some(bits);
        }
        if path_due {
            let m = frame::path(now, self.path.poses());
            self.put(Topic::Trajectory, &m);
        }
    }

    /// Closes the chunk of the episode before: done when the next begins, so that an episode's
    /// last `/rl/step` (written after its last basic action) is in it.
    fn close_episode(&mut self) {
        for slot in &mut self.sinks {
            if slot.failed.is_none()
                && let Err(e) = slot.sink.end_episode()
            {
                slot.failed = Some(e);
            }
        }
    }

    fn ended_message(&self, ended: Outcome, contact: bool, pose: &Pose2) -> (log::Level, String) {
        let what = format!("{} {}", self.setup.kind.episode_word(), self.count.episode);
        let n = self.count.basic_actions;
        let at = format!("({:.2}, {:.2})", pose.x_m, pose.y_m);
        match ended {
            Outcome::Goal => (
                log::Level::Info,
                format!("{what} reached the goal at {at} after {n} basic actions"),
            ),
            Outcome::Collision => (
                log::Level::Warning,
                format!("{what} ended in a collision at {at} after {n} basic actions"),
            ),
            Outcome::Truncated | Outcome::Running => (
                log::Level::Info,
                format!(
                    "{what} truncated at {at} after {n} basic actions{}",
                    if contact { ", touching a wall" } else { "" }
                ),
            ),
        }
    }
}

impl EpisodeObserver for Recorder {
    fn begin_episode(&mut self, episode: u64, now: Snapshot<'_>) {
        let first = self.clock_ns.is_none();
        if !first {
            self.close_episode();
        }
        self.clock_ns = Some(match self.clock_ns {
            None => EPOCH_NS,
            Some(t) => t + EPISODE_GAP_NS,
        });
        self.tick();
        if first {
            self.scene(None);
        } else {
            self.scene_on_demand();
        }
        self.episodes += 1;
        self.count = EpisodeCount {
            episode,
            step: 0,
            basic_actions: 0,
            return_so_far: 0.0,
        };
        self.last_bits = None;
        let start = now.observation.pose;
        self.path.restart(start);
        self.instant(now, true);
        let goal = self.setup.world.goal.center();
        let message = format!(
            "{} {episode} begins at ({:.2}, {:.2}, {:.0} deg); goal at ({:.2}, {:.2})",
            self.setup.kind.episode_word(),
            start.x_m,
            start.y_m,
            start.heading_rad.to_degrees(),
            goal.x,
            goal.y
        );
        self.log(log::Level::Info, message);
    }

    fn basic_action(
        &mut self,
        _action: BasicAction,
        outcome: &ActionOutcome,
        ended: Option<Outcome>,
        now: Snapshot<'_>,
    ) {
        // At least a nanosecond, so that instants never share a time even for a zero-length action.
        let dt_ns = ((outcome.duration_s * 1e9).round() as u64).max(1);
        self.clock_ns = Some(self.now() + dt_ns);
        self.tick();
        self.scene_on_demand();
        self.basic_actions += 1;
        self.count.basic_actions += 1;
        let pose = now.observation.pose;
        self.path.push(pose);
        let due = ended.is_some() || self.count.basic_actions.is_multiple_of(TRAJECTORY_EVERY);
        self.instant(now, due);
        match ended {
            Some(o) => {
                let (level, message) = self.ended_message(o, outcome.contact, &pose);
                self.log(level, message);
            }
            None if outcome.contact => {
                let message = format!(
                    "wall contact at ({:.2}, {:.2}); driving on",
                    pose.x_m, pose.y_m
                );
                self.log(log::Level::Warning, message);
            }
            None => {}
        }
    }

    fn qualitative_action(&mut self, action: usize, q: Option<&[f64]>, step: &Step) {
        self.count.step += 1;
        self.count.return_so_far += step.reward;
        let now = self.now();
        let pose = self.last_pose;
        if rl_step::write(&mut self.buf, now, self.count, action, q, step, &pose).is_ok() {
            self.emit(Topic::RlStep, None);
        }
    }
}

impl std::fmt::Debug for Recorder {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Recorder")
            .field("kind", &self.setup.kind)
            .field("sinks", &self.sinks.len())
            .field("episodes", &self.episodes)
            .field("basic_actions", &self.basic_actions)
            .finish_non_exhaustive()
    }
}

impl crate::env::ClosingObserver for Recorder {
    fn close(self: Box<Self>) -> Result<()> {
        self.finish().map(|_| ())
    }
}
