//! The link tree: every link's pose (all joints at zero) in the base link frame, and the choice of
//! that base link.

use crate::error::{Error, Result};
use nalgebra::{Isometry3, Translation3, UnitQuaternion};
use std::collections::HashMap;
use std::path::Path;
use urdf_rs::JointType;

/// A URDF `<origin>` as a rigid transform. URDF's `rpy` is roll about the fixed x axis, then pitch
/// about fixed y, then yaw about fixed z (R = Rz(yaw) Ry(pitch) Rx(roll)), which is exactly what
/// nalgebra's `from_euler_angles(roll, pitch, yaw)` builds (checked by a unit test below).
pub(super) fn isometry(pose: &urdf_rs::Pose) -> Isometry3<f64> {
    let [x, y, z] = pose.xyz.0;
    let [roll, pitch, yaw] = pose.rpy.0;
    Isometry3::from_parts(
        Translation3::new(x, y, z),
        UnitQuaternion::from_euler_angles(roll, pitch, yaw),
    )
}

/// The link tree with every link's pose (all joints at zero) in the base link frame.
pub(super) struct Model<'a> {
    pub(super) robot: &'a urdf_rs::Robot,
    pub(super) path: &'a Path,
    pub(super) index: HashMap<&'a str, usize>,
    pub(super) base: usize,
    pub(super) in_base: Vec<Isometry3<f64>>,
}

impl<'a> Model<'a> {
    pub(super) fn err(&self, location: impl Into<String>, message: impl Into<String>) -> Error {
        Error::invalid(self.path, location, message)
    }

    pub(super) fn build(robot: &'a urdf_rs::Robot, path: &'a Path) -> Result<Self> {
        let invalid = |loc: String, msg: String| Error::invalid(path, loc, msg);
        let n = robot.links.len();
        if n == 0 {
            return Err(invalid(
                "-".into(),
                "no <link> elements; expected a robot with a chassis and two wheels".into(),
            ));
        }
        let mut index = HashMap::new();
        for (i, link) in robot.links.iter().enumerate() {
            if index.insert(link.name.as_str(), i).is_some() {
                return Err(invalid(
                    format!("link[{}]", link.name),
                    "link name used twice; expected unique link names".into(),
                ));
            }
        }
        let mut joint_names = HashMap::new();
        let mut parent_joint: Vec<Option<usize>> = vec![None; n];
        let mut children: Vec<Vec<(usize, usize)>> = vec![Vec::new(); n];
        for (j, joint) in robot.joints.iter().enumerate() {
            let loc = format!("joint[{}]", joint.name);
            if joint_names.insert(joint.name.as_str(), j).is_some() {
                return Err(invalid(
                    loc,
                    "joint name used twice; expected unique joint names".into(),
                ));
            }
            let find = |field: &str, name: &str| {
                index.get(name).copied().ok_or_else(|| {
                    invalid(
                        format!("{loc}.{field}"),
                        format!("link `{name}` is not defined; expected the name of a <link>"),
                    )
                })
            };
            let p = find("parent", &joint.parent.link)?;
            let c = find("child", &joint.child.link)?;
            if p == c {
                return Err(invalid(
                    loc,
                    format!("joint connects link `{}` to itself", joint.parent.link),
                ));
            }
            if let Some(other) = parent_joint[c] {
                return Err(invalid(
                    format!("{loc}.child"),
                    format!(
                        "link `{}` is already the child of joint `{}`; expected a tree, where \
                         every link has one parent",
                        joint.child.link, robot.joints[other].name
                    ),
                ));
            }
            parent_joint[c] = Some(j);
            children[p].push((j, c));
        }
        check_offsets(robot, path)?;
        let roots: Vec<usize> = (0..n).filter(|&i| parent_joint[i].is_none()).collect();
        let root = match roots.as_slice() {
            [r] => *r,
            [] => {
                return Err(invalid(
                    "-".into(),
                    "every link is the child of a joint, so the joints form a loop; expected a \
                     tree with one root link"
                        .into(),
                ));
            }
            many => {
                let names: Vec<&str> = many.iter().map(|&i| robot.links[i].name.as_str()).collect();
                return Err(invalid(
                    format!("link[{}]", names[1]),
                    format!(
                        "the links form {} separate trees (roots: {}); expected one tree: \
                         connect them with joints",
                        many.len(),
                        names.join(", ")
                    ),
                ));
            }
        };

        // Poses in the root frame, walking the tree from the root.
        let mut in_root = vec![Isometry3::identity(); n];
        let mut visited = vec![false; n];
        visited[root] = true;
        let mut stack = vec![root];
        while let Some(p) = stack.pop() {
            for &(j, c) in &children[p] {
                in_root[c] = in_root[p] * isometry(&robot.joints[j].origin);
                visited[c] = true;
                stack.push(c);
            }
        }
        if let Some(i) = (0..n).find(|&i| !visited[i]) {
            return Err(invalid(
                format!("link[{}]", robot.links[i].name),
                "the link is on a loop of joints not connected to the root; expected a tree".into(),
            ));
        }

        let base = Self::choose_base(robot, &index, &children, root);
        let root_from_base = in_root[base].inverse();
        let in_base = in_root.iter().map(|p| root_from_base * p).collect();
        Ok(Model {
            robot,
            path,
            index,
            base,
            in_base,
        })
    }

    /// The chassis link: `base_link` when there is one (REP 105 names it so); otherwise the first
    /// link from the root, following fixed joints, that has a body. Frame-only roots such as
    /// `base_footprint` are skipped because they only mark the ground projection; the chassis
    /// carries the orientation that defines forward and up.
    fn choose_base(
        robot: &urdf_rs::Robot,
        index: &HashMap<&str, usize>,
        children: &[Vec<(usize, usize)>],
        root: usize,
    ) -> usize {
        if let Some(&b) = index.get("base_link") {
            return b;
        }
        let has_body = |i: usize| {
            !robot.links[i].collision.is_empty() || robot.links[i].inertial.mass.value > 0.0
        };
        let mut cur = root;
        // At most one step per link, so a malformed tree cannot loop here.
        for _ in 0..robot.links.len() {
            if has_body(cur) {
                return cur;
            }
            let fixed: Vec<usize> = children[cur]
                .iter()
                .filter(|&&(j, _)| robot.joints[j].joint_type == JointType::Fixed)
                .map(|&(_, c)| c)
                .collect();
            if let Some(&c) = fixed.iter().find(|&&c| has_body(c)) {
                return c;
            }
            match fixed.as_slice() {
                [only] => cur = *only,
                _ => return cur,
            }
        }
        cur
    }

    pub(super) fn link(&self, i: usize) -> &'a urdf_rs::Link {
        &self.robot.links[i]
    }

    pub(super) fn joint(&self, j: usize) -> &'a urdf_rs::Joint {
        &self.robot.joints[j]
    }

    pub(super) fn base_name(&self) -> &'a str {
        &self.link(self.base).name
    }
}

/// The largest offset an `<origin xyz>` may have, metres. A robot this simulator is for is at
/// most metres across; an offset beyond 100 m is a typo, and one of 1e20 m silently loses the
/// centimetres of every frame below it (the sensor at -0.02 m came out at 0.000).
pub(super) const MAX_OFFSET_M: f64 = 100.0;

/// Fails if a joint's or a link element's origin is farther than [`MAX_OFFSET_M`].
fn check_offsets(robot: &urdf_rs::Robot, path: &Path) -> Result<()> {
    let far = |pose: &urdf_rs::Pose| pose.xyz.0.iter().any(|v| v.abs() > MAX_OFFSET_M);
    let err = |loc: String, pose: &urdf_rs::Pose| {
        let [x, y, z] = pose.xyz.0;
        Error::invalid(
            path,
            loc,
            format!(
                "{} {} {} m; expected offsets of at most {MAX_OFFSET_M} m (a robot is metres \
                 across, and larger offsets lose the precision of the frames below them)",
                crate::error::num(x),
                crate::error::num(y),
                crate::error::num(z)
            ),
        )
    };
    for joint in &robot.joints {
        if far(&joint.origin) {
            return Err(err(
                format!("joint[{}].origin.xyz", joint.name),
                &joint.origin,
            ));
        }
    }
    for link in &robot.links {
        let origins = std::iter::once(("inertial", &link.inertial.origin))
            .chain(link.visual.iter().map(|v| ("visual", &v.origin)))
            .chain(link.collision.iter().map(|c| ("collision", &c.origin)));
        for (kind, origin) in origins {
            if far(origin) {
                return Err(err(
                    format!("link[{}].{kind}.origin.xyz", link.name),
                    origin,
                ));
            }
        }
    }
    Ok(())
}

#[cfg(test)]
pub(super) mod tests {
    use super::*;
    use nalgebra::{Rotation3, Vector3};
    use std::f64::consts::FRAC_PI_2;

    fn rx(a: f64) -> Rotation3<f64> {
        Rotation3::from_axis_angle(&Vector3::x_axis(), a)
    }
    fn ry(a: f64) -> Rotation3<f64> {
        Rotation3::from_axis_angle(&Vector3::y_axis(), a)
    }
    fn rz(a: f64) -> Rotation3<f64> {
        Rotation3::from_axis_angle(&Vector3::z_axis(), a)
    }

    pub(in crate::robot::urdf) fn pose(xyz: [f64; 3], rpy: [f64; 3]) -> urdf_rs::Pose {
        urdf_rs::Pose {
            xyz: urdf_rs::Vec3(xyz),
            rpy: urdf_rs::Vec3(rpy),
        }
    }

    #[test]
    fn rpy_is_fixed_axis_roll_then_pitch_then_yaw() {
        let (r, p, y) = (0.3, -0.7, 1.9);
        let iso = isometry(&pose([1.0, 2.0, 3.0], [r, p, y]));
        let expected = rz(y) * ry(p) * rx(r);
        let got = iso.rotation.to_rotation_matrix();
        assert!((got.matrix() - expected.matrix()).norm() < 1e-12);
        assert_eq!(iso.translation.vector, Vector3::new(1.0, 2.0, 3.0));
    }

    #[test]
    fn turtlebot_wheel_rotation_maps_joint_z_to_base_y() {
        // rpy="-pi/2 0 0" and axis 0 0 1: the joint turns about the base's +y.
        let iso = isometry(&pose([0.0, 0.08, 0.023], [-FRAC_PI_2, 0.0, 0.0]));
        let axis = iso.rotation * Vector3::z();
        assert!((axis - Vector3::y()).norm() < 1e-12);
    }

    #[test]
    fn composed_joints_apply_parent_first() {
        // Parent turned 90 degrees about z, child 1 m along the parent's x: child at base +y.
        let a = isometry(&pose([0.0, 0.0, 0.0], [0.0, 0.0, FRAC_PI_2]));
        let b = isometry(&pose([1.0, 0.0, 0.0], [0.0, 0.0, 0.0]));
        let p = (a * b).translation.vector;
        assert!((p - Vector3::new(0.0, 1.0, 0.0)).norm() < 1e-12);
    }
}
