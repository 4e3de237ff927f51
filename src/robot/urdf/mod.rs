//! Reads a URDF of any differential-drive robot into a [`DiffDrive`]: plain URDF, or URDF with the
//! small part of xacro that namespaced descriptions use (see [`XacroArgs`]).
//!
//! This is the only module that touches `urdf-rs` (and the `quick-xml` under it): the rest of qnav
//! sees a [`DiffDrive`] and never a URDF type, so a change of urdf-rs (whose 0.9 line is pinned by
//! rapier3d-urdf) stays here.
//!
//! Reading happens in four steps:
//!
//! 0. The xacro subset (`xacro`, with `xacro_expr` for the arithmetic in `${...}`): arguments,
//!    properties and substitutions are expanded in place, line for line, and every other xacro
//!    construct is an error with its line.
//! 1. A scan of the raw XML (modules `xml_scan`, `xml_syntax` and `xml_rules`) that urdf-rs 0.9
//!    does not do itself: well-formedness with line numbers, a nesting-depth limit, xacro and
//!    `$(...)` leftovers, numbers that urdf-rs would silently misread, and the required attributes
//!    and children whose absence urdf-rs reports without saying where.
//! 2. `urdf_rs::read_from_string`.
//! 3. The robot model: the link tree (`tree`), the two drive wheels (`wheels`, and `diagnose` for
//!    why a pair does not fit), the robot frame (here), the footprint and the mass (`body`) and the
//!    sensor frame (`sensor`).
//!
//! Conventions (REP 103): the base link's z axis is up and its x axis forward, so the ground plane
//! is the base link's xy plane moved down to the wheels' lowest points, and the robot frame is the
//! base link frame moved to the ground projection of the midpoint between the two wheel centres.

mod body;
mod diagnose;
mod sensor;
mod tree;
mod wheels;
mod xacro;
mod xacro_expr;
mod xml_rules;
mod xml_scan;
mod xml_syntax;

use super::{DiffDrive, Footprint, SensorFrame};
use crate::error::{Error, Result};
use nalgebra::{Point3, Vector3};
use std::path::Path;
use tree::Model;
pub use xacro::{MAX_EXPANSION_BYTES, XacroArgs};

/// Reads a URDF file and extracts the differential drive from it, every `<xacro:arg>` taking its
/// default.
///
/// Errors name the file, the item (like `joint[wheel_left_joint].axis`) or the line, and what
/// was expected.
pub fn load(path: &Path) -> Result<DiffDrive> {
    load_with_args(path, &XacroArgs::new())
}

/// [`load`] with values for the file's `<xacro:arg>`s, like `xacro FILE namespace:=tb3_`.
///
/// An argument the file does not declare is an error on the config field `xacro_args`.
pub fn load_with_args(path: &Path, args: &XacroArgs) -> Result<DiffDrive> {
    let text = crate::error::read_to_string(path)?;
    parse_with_args(&text, path, args)
}

/// Extracts the differential drive from URDF text; `path` is used only in error messages.
///
/// The drive wheels are the two `continuous` (or full-turn `revolute`) joints whose child links
/// carry a wheel (a cylinder or sphere; the collision shape, or the visual one when the collision
/// is a mesh) and whose axes lie along the base link's y axis, one at +y (left) and one at -y
/// (right). Everything else with collision geometry (casters, bumpers, sensors) only widens the
/// footprint.
pub fn parse(text: &str, path: &Path) -> Result<DiffDrive> {
    parse_with_args(text, path, &XacroArgs::new())
}

/// [`parse`] with values for the text's `<xacro:arg>`s. The spec's `urdf` is the expanded text.
pub fn parse_with_args(text: &str, path: &Path, args: &XacroArgs) -> Result<DiffDrive> {
    let text = xacro::expand(text, path, args)?;
    let text = text.as_ref();
    xml_scan::check(text, path)?;
    let robot = urdf_rs::read_from_string(text).map_err(|e| {
        Error::invalid(
            path,
            "-",
            format!(
                "urdf-rs 0.9 could not read the robot description: {e}; expected a URDF as \
                 described at http://wiki.ros.org/urdf/XML"
            ),
        )
    })?;
    let model = Model::build(&robot, path)?;
    let mut spec = model.diff_drive()?;
    spec.urdf = text.to_owned();
    Ok(spec)
}

/// A number for a message: three decimals at most, no trailing zeros, no `-0`.
fn fmt_num(v: f64) -> String {
    if !v.is_finite() {
        return format!("{v}");
    }
    if v.abs() >= 1e6 {
        // `{:.3}` would print all 309 digits of 1e308.
        return format!("{v:e}");
    }
    let s = format!("{v:.3}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" {
        "0".to_string()
    } else {
        s.to_string()
    }
}

/// A vector for a message, like `[0,1,0]`.
fn fmt_vec(v: &Vector3<f64>) -> String {
    format!("[{},{},{}]", fmt_num(v.x), fmt_num(v.y), fmt_num(v.z))
}

fn contains_ci(name: &str, word: &str) -> bool {
    name.to_ascii_lowercase().contains(word)
}

/// The largest wheel radius accepted, metres. A robot this simulator is for has wheels of
/// centimetres; beyond 10 m a radius is a typo (or 1e308, whose sums overflow to `inf`).
pub(super) const MAX_WHEEL_RADIUS_M: f64 = 10.0;

impl Model<'_> {
    fn diff_drive(&self) -> Result<DiffDrive> {
        self.has_collisions()?;
        let (left, right) = self.drive_wheels()?;
        let mass_kg = self.mass()?;

        let radius = 0.5 * (left.radius + right.radius);
        let lowest = (left.centre.z - left.radius).min(right.centre.z - right.radius);
        let axle_z = 0.5 * (left.centre.z + right.centre.z);
        // The two axes agree up to sign (left and right axes may point opposite ways).
        let sign = left.axis.dot(&right.axis).signum();
        let axis = (left.axis + right.axis * sign).normalize();
        let separation = (left.centre - right.centre).dot(&axis).abs();
        let origin = Point3::new(
            0.5 * (left.centre.x + right.centre.x),
            0.5 * (left.centre.y + right.centre.y),
            lowest,
        );

        let (footprint, height_m) = self.footprint([&left, &right], &origin)?;
        let sensor = self.sensor(&origin, &footprint, height_m);

        let mut speeds = Vec::new();
        for w in [&left, &right] {
            let joint = self.joint(w.joint);
            let v = joint.limit.velocity;
            if v.is_nan() || v < 0.0 {
                return Err(self.err(
                    format!("joint[{}].limit.velocity", joint.name),
                    format!(
                        "velocity limit {} rad/s is {}; expected the wheel's top speed > 0 rad/s \
                         (or no <limit> for none)",
                        fmt_num(v),
                        if v < 0.0 { "negative" } else { "not a number" }
                    ),
                ));
            }
            // urdf-rs gives 0 for a joint without <limit>: no limit, as is infinity.
            if v.is_finite() && v > 0.0 {
                speeds.push(v);
            }
            // The effort is a torque limit, a magnitude. qnav's motors take their torque from
            // the dynamics profile, but a wheel whose own limit says it can give none (a
            // <limit> with a velocity and effort 0; urdf-rs gives 0 and 0 without one) could
            // not drive, and a negative one is no limit at all: both are mistakes to report.
            let effort = joint.limit.effort;
            if effort < 0.0 || (effort == 0.0 && v > 0.0) {
                return Err(self.err(
                    format!("joint[{}].limit.effort", joint.name),
                    format!(
                        "effort limit {} N m {}; expected the wheel motor's torque limit > 0 \
                         N m (or no <limit> for none)",
                        fmt_num(effort),
                        if effort < 0.0 {
                            "is negative"
                        } else {
                            "means the motor can give no torque"
                        }
                    ),
                ));
            }
        }
        let max_wheel_speed_radps = speeds.into_iter().reduce(f64::min);

        Ok(DiffDrive {
            name: self.robot.name.clone(),
            base_link: self.base_name().to_string(),
            left_wheel_joint: self.joint(left.joint).name.clone(),
            right_wheel_joint: self.joint(right.joint).name.clone(),
            wheel_radius_m: radius,
            wheel_separation_m: separation,
            axle_height_m: axle_z - lowest,
            footprint,
            height_m,
            mass_kg,
            max_wheel_speed_radps,
            sensor,
            urdf: String::new(),
        })
    }
}

impl Model<'_> {
    /// A robot needs collision geometry: the footprint the planar and reference backends collide
    /// with and the start clearance are built from `<collision>` shapes (a visual is read only
    /// for a wheel's radius), and the full backend builds its rapier bodies from collisions alone.
    /// Without any, the footprint would be the two wheels and, on `full`, nothing touches the
    /// ground.
    fn has_collisions(&self) -> Result<()> {
        if self.robot.links.iter().any(|l| !l.collision.is_empty()) {
            return Ok(());
        }
        Err(self.err(
            "link[*].collision",
            "the robot has no <collision> element on any link; expected collision geometry \
             (<box>, <cylinder>, <sphere> or <capsule>) for the chassis and the wheels: qnav's \
             footprint and the full backend's physics bodies come from collisions, not visuals",
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn number_formatting() {
        assert_eq!(fmt_num(0.0), "0");
        assert_eq!(fmt_num(-0.0000001), "0");
        assert_eq!(fmt_num(0.08), "0.08");
        assert_eq!(fmt_num(-1.5), "-1.5");
        assert_eq!(fmt_vec(&Vector3::new(0.0, 0.0, 1.0)), "[0,0,1]");
    }

    /// urdf-rs 0.9 behaviours this module relies on or works around; if an update changes one of
    /// them, this test says which.
    #[test]
    fn urdf_rs_behaviour() {
        let read = |joint_extra: &str| {
            urdf_rs::read_from_string(&format!(
                r#"<robot name="r"><link name="a"/><link name="b"/>
                <joint name="j" type="continuous"><parent link="a"/><child link="b"/>{joint_extra}</joint></robot>"#
            ))
        };
        // Missing <axis>: the URDF default.
        assert_eq!(read("").unwrap().joints[0].axis.xyz.0, [1.0, 0.0, 0.0]);
        // <axis/> without xyz: an error (urdfdom would use the default).
        assert!(read("<axis/>").is_err());
        // Lenient numbers: a stray token is dropped, NaN passes.
        let r = read(r#"<origin xyz="1 2 x 3"/>"#).unwrap();
        assert_eq!(r.joints[0].origin.xyz.0, [1.0, 2.0, 3.0]);
        assert!(
            read(r#"<origin xyz="1 nan 3"/>"#).unwrap().joints[0]
                .origin
                .xyz[1]
                .is_nan()
        );
        // <origin> after <geometry> is read (the yaserde-era bug is gone).
        let r = urdf_rs::read_from_string(
            r#"<robot name="r"><link name="a"><collision><geometry><sphere radius="1"/></geometry>
            <origin xyz="0 0 2"/></collision></link></robot>"#,
        )
        .unwrap();
        assert_eq!(r.links[0].collision[0].origin.xyz.0, [0.0, 0.0, 2.0]);
        // Duplicate link names pass.
        let r = urdf_rs::read_from_string(
            r#"<robot name="r"><link name="a"/><link name="a"/></robot>"#,
        );
        assert_eq!(r.unwrap().links.len(), 2);
    }

    fn err(text: &str) -> String {
        match parse(text, Path::new("t.urdf")) {
            Ok(d) => panic!("expected an error, got {d:?}"),
            Err(e) => e.to_string(),
        }
    }

    #[test]
    fn scanner_reports_lines_and_items() {
        let e = err("<robot name='r'>\n<link name='a'>\n</robot>");
        assert!(
            e.contains("t.urdf: line 3:") && e.contains("</robot> closes <link>"),
            "{e}"
        );
        let e = err("<robot name='r'>\n<link name='a'/>\n");
        assert!(e.contains("line 1") && e.contains("never closed"), "{e}");
        let e = err("");
        assert!(e.contains("no XML element"), "{e}");
        let e = err("<sdf version='1.6'/>");
        assert!(e.contains("SDF"), "{e}");
        let e = err(
            "<robot name='r'><joint name='j' type='fixed'><origin xyz='0 0 x1'/>\
             <parent link='a'/><child link='b'/></joint></robot>",
        );
        assert!(
            e.contains("joint[j].origin.xyz") && e.contains("`x1`"),
            "{e}"
        );
        let e = err(
            "<robot name='r'><link name='a'><collision><geometry><box/></geometry></collision></link></robot>",
        );
        assert!(
            e.contains("link[a].collision[0].geometry.box") && e.contains("`size`"),
            "{e}"
        );
        let e =
            err("<robot name='r'><link name='a'><collision><origin/></collision></link></robot>");
        assert!(
            e.contains("link[a].collision[0]:") && e.contains("no <geometry>"),
            "{e}"
        );
        let e = err("<robot name='r'><link name='a'><visual><geometry/></visual></link></robot>");
        assert!(e.contains("link[a].visual[0].geometry:"), "{e}");
        let e = err(
            "<robot name='r'><joint name='j' type='fixed'><axis/><parent link='a'/><child link='b'/></joint></robot>",
        );
        assert!(e.contains("joint[j].axis") && e.contains("1 0 0"), "{e}");
        let e = err(
            "<!-- <xacro:include/> $(find x) --><robot name='r'><xacro:include filename='a'/></robot>",
        );
        assert!(
            e.contains("<xacro:include> is not supported") && e.contains("xacro t.urdf"),
            "{e}"
        );
    }
}
