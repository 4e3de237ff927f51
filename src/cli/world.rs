//! `qnav world check | transform | render`.

use super::{parse_pose, write_output};
use crate::error::{Error, Result};
use crate::experiment::observe::{ObserveConfig, Observed, observe_at};
use crate::sim::BackendKind;
use crate::world::transform::WorldTransform;
use crate::world::{Goal, World};
use clap::{Args, Subcommand};
use std::path::PathBuf;

/// World subcommands.
#[derive(Debug, Subcommand)]
pub enum WorldCommand {
    /// Validate a world file and print a summary.
    ///
    /// Example: qnav world check worlds/office.toml --json
    Check {
        /// World file, or the name of a bundled world (office, corridors, ...).
        world: String,
        /// Print the summary as JSON.
        #[arg(long)]
        json: bool,
    },
    /// Write a transformed copy of a world (starts and goal transformed too).
    ///
    /// The linear parts apply in the order scale, shear, mirror, rotate.
    ///
    /// Example: qnav world transform office --rotate-deg 90 --strip-landmarks -o office-rot.toml
    Transform(TransformArgs),
    /// Draw a world as SVG: walls in their landmark colours with ids, starts, goal; with --pose,
    /// the robot, its landmark rays, lidar hits, the RLPR regions R1..R13 shaded by their bits
    /// and the segments RLPR sees (with --segments extracted, the extracted lines and their ends
    /// in teal over the true walls).
    ///
    /// Example: qnav world render office -o office.svg --pose 1.5,0.6,0
    Render {
        /// World file or bundled name.
        world: String,
        /// Output SVG.
        #[arg(short, long)]
        output: PathBuf,
        /// Draw the robot at x_m,y_m,heading_deg.
        #[arg(long, allow_hyphen_values = true)]
        pose: Option<String>,
        /// Robot URDF or bundled name, for --pose.
        #[arg(long, default_value = "diffbot")]
        robot: String,
        /// Values for the robot description's xacro arguments, for --pose.
        #[command(flatten)]
        xacro: super::XacroArgFlags,
        /// Where RLPR's segments come from, for --pose.
        #[arg(long, value_enum, default_value_t = crate::repr::SegmentSource::default())]
        segments: crate::repr::SegmentSource,
    },
}

/// Arguments of `world transform`.
#[derive(Debug, Args)]
pub struct TransformArgs {
    /// World file or bundled name.
    world: String,
    /// Output world file (TOML).
    #[arg(short, long)]
    output: PathBuf,
    /// Rotate about the origin, degrees counter-clockwise.
    #[arg(long, allow_hyphen_values = true)]
    rotate_deg: Option<f64>,
    /// Scale x and y: SX,SY.
    #[arg(long, allow_hyphen_values = true)]
    scale: Option<String>,
    /// Mirror about the y axis (x -> -x).
    #[arg(long)]
    mirror: bool,
    /// Shear x' = x + K y.
    #[arg(long, allow_hyphen_values = true)]
    shear: Option<f64>,
    /// Remove all landmarks.
    #[arg(long)]
    strip_landmarks: bool,
    /// Add OFFSET to every landmark id.
    #[arg(long)]
    relabel_landmarks: Option<u32>,
    /// New name for the world (default: the old name with a suffix).
    #[arg(long)]
    name: Option<String>,
}

/// Runs a world subcommand.
pub fn run(cmd: WorldCommand) -> Result<()> {
    match cmd {
        WorldCommand::Check { world, json } => check(&world, json),
        WorldCommand::Transform(args) => transform(args),
        WorldCommand::Render {
            world,
            output,
            pose,
            robot,
            xacro,
            segments,
        } => render(&world, &output, pose.as_deref(), &robot, &xacro, segments),
    }
}

fn check(name: &str, json: bool) -> Result<()> {
    let w = crate::bundled::world(name)?;
    let (lo, hi) = w.bounds();
    let goal = match &w.goal {
        Goal::Circle { center, radius_m } => serde_json::json!({
            "kind": "circle", "center": [center.x, center.y], "radius_m": radius_m
        }),
        Goal::Polygon { points } => serde_json::json!({
            "kind": "polygon",
            "points": points.iter().map(|p| [p.x, p.y]).collect::<Vec<_>>()
        }),
    };
    if json {
        let v = serde_json::json!({
            "name": w.name,
            "description": w.description,
            "walls": w.walls.len(),
            "landmarks": w.landmarks(),
            "starts": w.starts.len(),
            "goal": goal,
            "bounds": {"min": [lo.x, lo.y], "max": [hi.x, hi.y]},
            "wall_height_m": w.wall_height_m,
            "wall_thickness_m": w.wall_thickness_m,
            "robot_radius_m": w.robot_radius_m,
        });
        outln!("{}", serde_json::to_string_pretty(&v).unwrap_or_default())?;
    } else {
        outln!("{}: ok", w.name)?;
        if !w.description.is_empty() {
            outln!("  {}", w.description)?;
        }
        outln!(
            "  walls {}, landmarks {}, starts {}",
            w.walls.len(),
            w.landmarks().len(),
            w.starts.len()
        )?;
        match &w.goal {
            Goal::Circle { center, radius_m } => outln!(
                "  goal: disc at ({:.3}, {:.3}), radius {radius_m:.3} m",
                center.x,
                center.y
            )?,
            Goal::Polygon { points } => {
                let c = w.goal.center();
                outln!(
                    "  goal: polygon of {} points around ({:.3}, {:.3})",
                    points.len(),
                    c.x,
                    c.y
                )?;
            }
        }
        outln!(
            "  bounds: x {:.3} .. {:.3} m, y {:.3} .. {:.3} m",
            lo.x,
            hi.x,
            lo.y,
            hi.y
        )?;
    }
    Ok(())
}

fn transform(a: TransformArgs) -> Result<()> {
    let w = crate::bundled::world(&a.world)?;
    let scale = match a.scale.as_deref() {
        None => None,
        Some(s) => {
            let v: Vec<Option<f64>> = s.split(',').map(|p| p.trim().parse().ok()).collect();
            match v.as_slice() {
                [Some(sx), Some(sy)]
                    if sx.is_finite() && sy.is_finite() && *sx != 0.0 && *sy != 0.0 =>
                {
                    Some((*sx, *sy))
                }
                _ => {
                    return Err(Error::usage(
                        "--scale",
                        format!("{s:?}; expected SX,SY with non-zero numbers, like 1,0.7"),
                    ));
                }
            }
        }
    };
    for (opt, v) in [("--rotate-deg", a.rotate_deg), ("--shear", a.shear)] {
        if v.is_some_and(|x| !x.is_finite()) {
            return Err(Error::usage(opt, "expected a finite number"));
        }
    }
    let t = WorldTransform {
        scale,
        shear: a.shear,
        mirror: a.mirror,
        rotate_rad: a.rotate_deg.map(f64::to_radians),
        strip_landmarks: a.strip_landmarks,
        relabel_offset: a.relabel_landmarks,
    };
    let mut out: World = t.apply(&w)?;
    out.name = a.name.unwrap_or_else(|| format!("{}-transformed", w.name));
    crate::world::file::save(&out, &a.output)?;
    crate::error::note!("wrote {}", a.output.display());
    Ok(())
}

fn render(
    name: &str,
    output: &std::path::Path,
    pose: Option<&str>,
    robot: &str,
    xacro: &super::XacroArgFlags,
    segments: crate::repr::SegmentSource,
) -> Result<()> {
    let w = crate::bundled::world(name)?;
    let mut shapes = Vec::new();
    let mut caption = format!(
        "{}: {} walls, {} starts",
        w.name,
        w.walls.len(),
        w.starts.len()
    );
    if let Some(p) = pose {
        let pose = parse_pose("--pose", p)?;
        let robot = crate::bundled::robot_with_args(robot, &xacro.args()?)?;
        let mut config = ObserveConfig {
            backend: BackendKind::Reference,
            ..ObserveConfig::default()
        };
        config.repr.segments = segments;
        let Observed {
            observation: obs,
            encoding: enc,
            segments: seen,
            sensors,
            encoder,
            ..
        } = observe_at(&w, &robot, pose, &config)?;
        shapes = crate::plot::rlpr_overlay::region_shapes(
            encoder.regions(),
            &pose,
            &enc,
            sensors.lidar_range_m(),
        );
        shapes.extend(crate::plot::sensor_overlay::robot_overlay(
            &robot, &sensors, &obs, &w, segments,
        ));
        shapes.extend(crate::plot::rlpr_overlay::segment_shapes(&seen, &pose));
        let _ = std::fmt::Write::write_fmt(
            &mut caption,
            format_args!(
                "; robot at ({:.2}, {:.2}, {:.0} deg), landmarks {}, rlpr {} ({})",
                pose.x_m,
                pose.y_m,
                pose.heading_rad.to_degrees(),
                fmt_landmarks(&obs.landmarks),
                enc.rlpr,
                segments.name()
            ),
        );
    }
    let svg = crate::plot::render_svg(&w, &shapes, &caption);
    write_output(output, svg.as_bytes())
}

/// Landmark readings as `[3 4 - 7 ...]`.
pub(crate) fn fmt_landmarks(l: &[Option<u32>]) -> String {
    let parts: Vec<String> = l
        .iter()
        .map(|x| x.map_or_else(|| "-".to_owned(), |i| i.to_string()))
        .collect();
    format!("[{}]", parts.join(" "))
}
