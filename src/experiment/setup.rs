//! Everything that defines a run's environment, and building the environment from it.

use crate::env::{EnvConfig, NavEnv};
use crate::error::Result;
use crate::repr::{Encoder, ReprConfig};
use crate::robot::DiffDrive;
use crate::sensors::{SensorConfig, Sensors};
use crate::sim::{ActionSpec, BackendKind, DynamicsProfile, Simulator};
use crate::world::World;
use serde::{Deserialize, Serialize};

/// The parts of a run that a policy must be evaluated with (saved in its file).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AgentSpec {
    /// The representation.
    pub repr: ReprConfig,
    /// The sensors.
    pub sensors: SensorConfig,
    /// The basic actions.
    pub actions: ActionSpec,
    /// Episode rules (qualitative action cap, episode cap).
    pub env: EnvConfig,
}

/// Builds an environment.
pub fn build_env(
    spec: &AgentSpec,
    world: &World,
    robot: &DiffDrive,
    backend: BackendKind,
    dynamics: &DynamicsProfile,
) -> Result<NavEnv> {
    spec.actions.validate("actions")?;
    spec.sensors.validate("sensors")?;
    dynamics.validate(&dynamics.name)?;
    let sensors = Sensors::new(&spec.sensors, robot, world, dynamics.sensor.clone());
    let encoder = Encoder::new(spec.repr.clone(), robot, world, &sensors)?;
    let sim = Simulator::new(
        backend.build_with(world, robot, &dynamics.physics)?,
        robot.clone(),
        spec.actions.clone(),
        dynamics.clone(),
    );
    Ok(NavEnv::new(
        sim,
        sensors,
        encoder,
        world.clone(),
        spec.env.clone(),
    ))
}
