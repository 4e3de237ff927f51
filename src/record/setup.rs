//! What a recording is of: the world, the robot, how its sensors are drawn, and the kind of run.

use super::frame::{self, ScanLayout, SensorLayout};
use super::topics::{BASE_FRAME, MAP_FRAME, ODOM_FRAME, Topic};
use crate::env::NavEnv;
use crate::error::Result;
use crate::repr::{Encoder, ReprConfig, ReprKind, SegmentSource};
use crate::robot::DiffDrive;
use crate::sensors::Sensors;
use crate::sim::Simulator;
use crate::world::World;

/// What kind of run is recorded, for the log's wording.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RunKind {
    /// An open-loop drive (`qnav sim`).
    Drive,
    /// Training episodes (`qnav train`).
    Training,
    /// Greedy test runs of a policy (`qnav eval`).
    Evaluation,
}

impl RunKind {
    pub(super) fn episode_word(self) -> &'static str {
        match self {
            RunKind::Drive => "drive",
            RunKind::Training => "training episode",
            RunKind::Evaluation => "test run",
        }
    }
}

/// What a recording shows besides the motion: the world, the robot, its sensors and the encoder
/// whose RLPR regions are drawn.
#[derive(Debug, Clone)]
pub struct RecordingSetup {
    /// The world.
    pub world: World,
    /// The robot.
    pub robot: DiffDrive,
    /// The sensors as drawn.
    pub sensors: SensorLayout,
    /// The representation: its regions, and the RLPR bits of drives that have no encoding.
    pub encoder: Encoder,
    /// What kind of run it is.
    pub kind: RunKind,
}

impl RecordingSetup {
    /// The setup of a run in an environment (training, evaluation).
    pub fn for_env(env: &NavEnv, kind: RunKind) -> Self {
        Self::new(
            env.world(),
            env.sim().robot(),
            env.sensors(),
            env.encoder().clone(),
            env.sensors().lidar_angles_rad(),
            kind,
        )
    }

    /// The setup of an open-loop drive: the RLPR bits are color-RLPR's, from the lidar.
    pub fn for_drive(world: &World, sim: &Simulator, sensors: &Sensors) -> Result<Self> {
        Self::for_drive_with(world, sim, sensors, SegmentSource::default())
    }

    /// The setup of an open-loop drive whose RLPR bits are color-RLPR's from `segments`.
    pub fn for_drive_with(
        world: &World,
        sim: &Simulator,
        sensors: &Sensors,
        segments: SegmentSource,
    ) -> Result<Self> {
        let robot = sim.robot();
        let mut config = ReprConfig::new(ReprKind::ColorRlpr);
        config.segments = segments;
        let encoder = Encoder::new(config, robot, world, sensors)?;
        // The rays' directions do not depend on noise; a throwaway stream reads them.
        let mut rng = crate::rng::stream(0, crate::rng::Stream::Sensors);
        let scan = sensors.lidar_scan(sim.backend(), &sim.pose(), &mut rng);
        Ok(Self::new(
            world,
            robot,
            sensors,
            encoder,
            &scan.angles_rad,
            RunKind::Drive,
        ))
    }

    /// A setup; `lidar_angles_rad` are a scan's ray directions relative to the heading.
    pub fn new(
        world: &World,
        robot: &DiffDrive,
        sensors: &Sensors,
        encoder: Encoder,
        lidar_angles_rad: &[f64],
        kind: RunKind,
    ) -> Self {
        let mount = robot.sensor.clone();
        let in_sensor: Vec<f64> = lidar_angles_rad
            .iter()
            .map(|a| crate::geom::wrap_angle(a - mount.yaw_rad))
            .collect();
        let reserved = ["", "default", MAP_FRAME, ODOM_FRAME, BASE_FRAME];
        let frame = if reserved.contains(&mount.link.as_str()) {
            "sensor".to_owned()
        } else {
            mount.link.clone()
        };
        Self {
            world: world.clone(),
            robot: robot.clone(),
            sensors: SensorLayout {
                frame,
                mount,
                landmark_angles_rad: sensors.landmark_angles_rad().to_vec(),
                landmark_range_m: sensors.landmark_range_m(),
                scan: ScanLayout::of(&in_sensor),
                landmark_colors: frame::landmark_colors(world),
            },
            encoder,
            kind,
        }
    }

    /// The topics this run has: an open-loop drive has no learner, so no `/rl/step`.
    pub fn topics(&self) -> Vec<Topic> {
        Topic::ALL
            .into_iter()
            .filter(|t| *t != Topic::RlStep || self.kind != RunKind::Drive)
            .collect()
    }
}
