//! `qnav robot check`.

use crate::error::Result;
use clap::Subcommand;

/// Robot subcommands.
#[derive(Debug, Subcommand)]
pub enum RobotCommand {
    /// Read a URDF and print the differential-drive spec qnav derives from it.
    ///
    /// Example: qnav robot check robots/diffbot.urdf --json
    Check {
        /// URDF file, or the name of a bundled robot (diffbot, widebot).
        robot: String,
        /// Print the spec as JSON.
        #[arg(long)]
        json: bool,
        /// Values for the robot description's xacro arguments.
        #[command(flatten)]
        xacro: super::XacroArgFlags,
    },
}

/// Runs a robot subcommand.
pub fn run(cmd: RobotCommand) -> Result<()> {
    match cmd {
        RobotCommand::Check { robot, json, xacro } => {
            let r = crate::bundled::robot_with_args(&robot, &xacro.args()?)?;
            if json {
                let mut v = serde_json::to_value(&r).unwrap_or_default();
                if let Some(m) = v.as_object_mut() {
                    m.insert("size_m".into(), r.size_m().into());
                    m.insert("radius_m".into(), r.radius_m().into());
                }
                outln!("{}", serde_json::to_string_pretty(&v).unwrap_or_default())?;
            } else {
                let f = r.footprint;
                outln!("{}: ok", r.name)?;
                outln!("  base link {}", r.base_link)?;
                outln!(
                    "  wheels: {} (left), {} (right); radius {:.4} m, separation {:.4} m",
                    r.left_wheel_joint,
                    r.right_wheel_joint,
                    r.wheel_radius_m,
                    r.wheel_separation_m
                )?;
                outln!(
                    "  footprint: x {:.4} .. {:.4} m, y {:.4} .. {:.4} m ({:.3} x {:.3} m); size d = {:.3} m, radius {:.3} m",
                    f.min_x_m,
                    f.max_x_m,
                    f.min_y_m,
                    f.max_y_m,
                    f.length_m(),
                    f.width_m(),
                    r.size_m(),
                    r.radius_m()
                )?;
                match f.disc_radius_m() {
                    Some(d) => outln!("  outline: round, a disc of radius {d:.4} m")?,
                    None => outln!("  outline: the footprint's rectangle")?,
                }
                outln!("  height {:.3} m, mass {:.3} kg", r.height_m, r.mass_kg)?;
                match r.max_wheel_speed_radps {
                    Some(v) => outln!("  wheel speed limit {v:.2} rad/s")?,
                    None => outln!("  wheel speed limit: none given")?,
                }
                let s = &r.sensor;
                outln!(
                    "  sensor frame {}: ({:.3}, {:.3}, {:.3}) m, yaw {:.1} deg",
                    s.link,
                    s.x_m,
                    s.y_m,
                    s.z_m,
                    s.yaw_rad.to_degrees()
                )?;
            }
            Ok(())
        }
    }
}
