//! What the robot senses at one pose: the sensors, a backend's ray casts and an encoder, put
//! together once for `qnav observe`, `qnav world render --pose` and the figures of `qnav sim`.

use crate::error::Result;
use crate::geom::Pose2;
use crate::repr::{Encoder, Encoding, ReprConfig, ReprKind};
use crate::robot::DiffDrive;
use crate::sensors::{Observation, SensorConfig, Sensors};
use crate::sim::{BackendKind, DynamicsProfile};
use crate::world::World;

/// How to observe.
#[derive(Debug, Clone, PartialEq)]
pub struct ObserveConfig {
    /// The sensors.
    pub sensors: SensorConfig,
    /// The encoding (its segment source and near depth matter for RLPR).
    pub repr: ReprConfig,
    /// The backend whose ray casts make the scan.
    pub backend: BackendKind,
    /// Sensor noise; ideal by default, so that a pose always reads the same.
    pub noise: crate::sim::SensorNoise,
    /// Seed of the sensor-noise stream.
    pub seed: u64,
}

impl Default for ObserveConfig {
    fn default() -> Self {
        Self {
            sensors: SensorConfig::default(),
            repr: ReprConfig::new(ReprKind::ColorRlpr),
            backend: BackendKind::Planar,
            noise: DynamicsProfile::ideal().sensor,
            seed: 0,
        }
    }
}

/// What the robot senses at a pose, with the pieces that made it (to draw or query further).
pub struct Observed {
    /// The pose.
    pub pose: Pose2,
    /// The raw readings.
    pub observation: Observation,
    /// The encoding of `observation`.
    pub encoding: Encoding,
    /// RLPR's line segments, in the robot frame (x ahead, y to the left).
    pub segments: Vec<crate::geom::Segment2>,
    /// The sensors that read it.
    pub sensors: Sensors,
    /// The encoder that encoded it.
    pub encoder: Encoder,
    /// The backend's name.
    pub backend: &'static str,
}

/// Observes `world` with `robot` standing at `pose`. A pose off the map or closer to a wall than
/// the robot's radius is an error on `observe.pose`, as `qnav sim` refuses it as a start.
pub fn observe_at(
    world: &World,
    robot: &DiffDrive,
    pose: Pose2,
    config: &ObserveConfig,
) -> Result<Observed> {
    crate::run::drive::check_pose(world, robot, &pose, "observe.pose")?;
    config.sensors.validate("sensors")?;
    let sensors = Sensors::new(&config.sensors, robot, world, config.noise.clone());
    let encoder = Encoder::new(config.repr.clone(), robot, world, &sensors)?;
    let mut backend = config.backend.build(world, robot)?;
    backend.reset(pose);
    let mut rng = crate::rng::stream(config.seed, crate::rng::Stream::Sensors);
    let observation = sensors.observe(backend.as_ref(), &mut rng);
    let encoding = encoder.encode(&observation);
    let segments = encoder.segments(&observation);
    Ok(Observed {
        pose,
        observation,
        encoding,
        segments,
        sensors,
        encoder,
        backend: backend.name(),
    })
}
