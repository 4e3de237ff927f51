//! `qnav observe`: what the robot senses at a pose, through RLPR.

use super::parse_pose;
use crate::error::{Error, Result};
use crate::repr::rlpr::BIT_NAMES;
use crate::repr::{REGION_NAMES, SegmentSource};
use crate::run::observe::{ObserveConfig, Observed, observe_at};
use crate::sensors::SensorConfig;
use crate::sim::BackendKind;
use clap::Args;

/// Arguments of `qnav observe`.
#[derive(Debug, Args)]
#[command(after_help = "Example: qnav observe --world office --pose 1.5,0.6,0 --json")]
pub struct ObserveArgs {
    /// World file or bundled name.
    #[arg(long, default_value = "office")]
    world: String,
    /// Robot URDF or bundled name.
    #[arg(long, default_value = "diffbot")]
    robot: String,
    /// Values for the robot description's xacro arguments.
    #[command(flatten)]
    xacro: super::XacroArgFlags,
    /// Robot pose x_m,y_m,heading_deg.
    #[arg(long, allow_hyphen_values = true)]
    pose: String,
    /// Where RLPR's segments come from.
    #[arg(long, value_enum, default_value_t = SegmentSource::default())]
    segments: SegmentSource,
    /// Number of lidar rays.
    #[arg(long, default_value_t = 72)]
    lidar_rays: usize,
    /// Depth of the near regions R9..R13 beyond the robot's box, robot sizes.
    #[arg(long, default_value_t = 1.0)]
    near_depth: f64,
    /// Simulation backend whose ray casts make the observation.
    #[arg(long, value_enum, default_value_t = BackendKind::Planar)]
    backend: BackendKind,
    /// Print JSON.
    #[arg(long)]
    json: bool,
}

/// Runs `qnav observe`.
pub fn run(a: ObserveArgs) -> Result<()> {
    let world = crate::bundled::world(&a.world)?;
    let robot = crate::bundled::robot_with_args(&a.robot, &a.xacro.args()?)?;
    let pose = parse_pose("--pose", &a.pose)?;
    let mut config = ObserveConfig {
        sensors: SensorConfig {
            lidar_rays: a.lidar_rays,
            ..SensorConfig::default()
        },
        backend: a.backend,
        ..ObserveConfig::default()
    };
    config.repr.segments = a.segments;
    config.repr.near_depth_d = a.near_depth;
    config
        .sensors
        .validate("--lidar-rays")
        .map_err(|e| Error::usage("--lidar-rays", e.to_string()))?;
    let Observed {
        observation: obs,
        encoding: enc,
        segments,
        sensors,
        encoder,
        backend,
        ..
    } = observe_at(&world, &robot, pose, &config)?;
    let psi_b = enc.counts.psi_b();
    if a.json {
        let mut v = serde_json::json!({
            "world": world.name,
            "pose": {"x_m": pose.x_m, "y_m": pose.y_m, "heading_deg": pose.heading_rad.to_degrees()},
            "segments_source": encoder.config().segments.name(),
            "backend": backend,
            "landmark_angles_deg": sensors.landmark_angles_rad().iter().map(|a| a.to_degrees()).collect::<Vec<_>>(),
            "landmarks": obs.landmarks,
            "landmark_distances_m": obs.landmark_distances_m,
            "rlpr": enc.rlpr.to_array(),
            "rlpr_names": BIT_NAMES,
            "psi_b": psi_b,
            "tau": REGION_NAMES.iter().zip(enc.counts.tau).map(|(n, c)| serde_json::json!({"region": n, "count": c})).collect::<Vec<_>>(),
            "tau_prime": enc.counts.tau_prime,
            "segments": segments.iter().map(|s| [[s.a.x, s.a.y], [s.b.x, s.b.y]]).collect::<Vec<_>>(),
            "contact": obs.contact,
        });
        // What the extractor made of the points: each line's rays, for a user tuning its settings.
        if encoder.config().segments == SegmentSource::Extracted {
            v["extracted_lines"] = serde_json::json!(sensors.extract_lines(&obs.scan));
        }
        outln!("{}", serde_json::to_string_pretty(&v).unwrap_or_default())?;
        return Ok(());
    }
    outln!(
        "{} at ({:.3}, {:.3}, {:.1} deg), segments from {} ({} found)",
        world.name,
        pose.x_m,
        pose.y_m,
        pose.heading_rad.to_degrees(),
        encoder.config().segments.name(),
        segments.len()
    )?;
    let readings: Vec<String> = sensors
        .landmark_angles_rad()
        .iter()
        .zip(&obs.landmarks)
        .map(|(a, l)| {
            format!(
                "{:+.0}: {}",
                a.to_degrees(),
                l.map_or_else(|| "-".into(), |i| i.to_string())
            )
        })
        .collect();
    outln!("landmarks  {}", readings.join("  "))?;
    outln!("rlpr       {}", enc.rlpr)?;
    for (i, name) in BIT_NAMES.iter().enumerate() {
        let region = if i < 6 {
            REGION_NAMES[i]
        } else {
            REGION_NAMES[i + 2]
        };
        outln!(
            "  {:<9} {:<21} {}  (count {})",
            name,
            region.split_once(' ').map_or(region, |x| x.1),
            u8::from(enc.rlpr.bit(i)),
            psi_b[i]
        )?;
    }
    if obs.contact {
        outln!("the robot touches a wall at this pose")?;
    }
    Ok(())
}
