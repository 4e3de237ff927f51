//! Everything that defines a run's environment, and building the environment from it.

use crate::env::{EnvConfig, NavEnv};
use crate::error::Result;
use crate::learn::ValueFunction;
use crate::repr::{Encoder, ReprConfig, ReprKind};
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

impl AgentSpec {
    /// The paper's set-up of `kind`: the representation of [`ReprConfig::new`] (GRLPR with the
    /// paper's 25 tilings in every world, Sec. 4.3), the default sensors (7 landmark rays, a
    /// 72-ray lidar), the basic actions and the episode rules.
    pub fn paper(kind: ReprKind) -> Self {
        Self {
            repr: ReprConfig::new(kind),
            sensors: SensorConfig::default(),
            actions: ActionSpec::default(),
            env: EnvConfig::default(),
        }
    }

    /// Checks every part; errors name the field (`repr.near_depth_d`, `env.max_repeats`).
    pub fn validate(&self) -> Result<()> {
        self.repr.validate()?;
        // Their checks name a source and a field; within a spec the part is the field's head.
        as_field("actions", self.actions.validate("actions"))?;
        as_field("sensors", self.sensors.validate("sensors"))?;
        for (field, v) in [
            ("env.max_basic_actions", self.env.max_basic_actions),
            ("env.max_repeats", self.env.max_repeats),
        ] {
            if v == 0 {
                return Err(crate::Error::config(field, "0; expected at least 1"));
            }
        }
        Ok(())
    }

    /// Checks that `value` is a value function of this spec's representation.
    pub fn check_value(&self, value: &ValueFunction) -> Result<()> {
        let actions = crate::sim::BasicAction::ALL.len();
        if value.actions() != actions {
            return Err(crate::Error::config(
                "value.actions",
                format!(
                    "{}; expected {actions} (forward, left, right)",
                    value.actions()
                ),
            ));
        }
        let tiled = self.repr.kind.is_tile_coded();
        if value.is_tabular() == tiled {
            return Err(crate::Error::config(
                "value",
                format!(
                    "a {} value function, but {} needs a {} one",
                    if tiled { "tabular" } else { "tile-coded" },
                    self.repr.kind.name(),
                    if tiled { "tile-coded" } else { "tabular" }
                ),
            ));
        }
        // A key is a landmark code per landmark ray, then (RLPR) the relation bits: a key of
        // another length is never seen, so its values could never be used.
        let bits = matches!(
            self.repr.kind,
            crate::repr::ReprKind::ColorRlpr | crate::repr::ReprKind::NearRlpr
        );
        let rays = self.sensors.landmark_angles_deg.len();
        let want = rays + usize::from(bits);
        if let Some((i, len)) = value.key_of_other_length(want) {
            return Err(crate::Error::config(
                format!("value.keys[{i}]"),
                format!(
                    "{len} numbers; {} keys have {want} ({rays} landmark codes{})",
                    self.repr.kind.name(),
                    if bits { " and the relation bits" } else { "" }
                ),
            ));
        }
        Ok(())
    }
}

/// A part's check as a config-field error (`sensors.lidar_rays`).
fn as_field(part: &str, checked: Result<()>) -> Result<()> {
    checked.map_err(|e| match e {
        crate::Error::Invalid {
            location, message, ..
        } => crate::Error::config(format!("{part}.{location}"), message),
        e => e,
    })
}

/// Builds an environment.
pub fn build_env(
    spec: &AgentSpec,
    world: &World,
    robot: &DiffDrive,
    backend: BackendKind,
    dynamics: &DynamicsProfile,
) -> Result<NavEnv> {
    spec.validate()?;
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

impl NavEnv {
    /// The environment of `kind` in the world `world` (a bundled name or a file) as the paper
    /// trains it: [`AgentSpec::paper`], the bundled `diffbot`, the planar backend under the
    /// `paper` dynamics. (It lives here, beside [`AgentSpec`], a floor above the environment.)
    pub fn paper(world: &str, kind: ReprKind) -> Result<NavEnv> {
        let world = crate::bundled::world(world)?;
        let robot = crate::bundled::robot("diffbot")?;
        build_env(
            &AgentSpec::paper(kind),
            &world,
            &robot,
            BackendKind::Planar,
            &DynamicsProfile::resolve("paper")?,
        )
    }
}

/// The action spec in the TOML file at `path`, or the paper's without one.
pub fn load_actions(path: Option<&std::path::Path>) -> Result<ActionSpec> {
    let Some(path) = path else {
        return Ok(ActionSpec::default());
    };
    let spec: ActionSpec = load_toml(path)?;
    spec.validate(&path.display().to_string())?;
    Ok(spec)
}

/// The sensor config in the TOML file at `path` (every field optional, as in a protocol's
/// `spec.sensors`), or the default sensors without one.
pub fn load_sensors(path: Option<&std::path::Path>) -> Result<SensorConfig> {
    let Some(path) = path else {
        return Ok(SensorConfig::default());
    };
    let sensors: SensorConfig = load_toml(path)?;
    sensors.validate(&path.display().to_string())?;
    Ok(sensors)
}

/// A TOML file's table as `T`; a parse error names the file and says what was expected.
fn load_toml<T: serde::de::DeserializeOwned>(path: &std::path::Path) -> Result<T> {
    let text = crate::error::read_to_string(path)?;
    toml::from_str(&text)
        .map_err(|e| crate::Error::invalid(path, "-", e.message().trim().to_owned()))
}
