//! Reads a plain URDF of any differential-drive robot into a [`DiffDrive`].
//!
//! This is the only module that touches `urdf-rs`: the rest of qnav sees a [`DiffDrive`] and never
//! a URDF type, so a change of urdf-rs (whose 0.9 line is pinned by rapier3d-urdf) stays here.
//!
//! Reading happens in three steps:
//!
//! 1. A small scan of the raw XML (module `xml`) that urdf-rs 0.9 does not do itself:
//!    well-formedness with line numbers, xacro and `$(...)` leftovers, numbers that urdf-rs would silently
//!    misread, and the required attributes and children whose absence urdf-rs reports without
//!    saying where.
//! 2. `urdf_rs::read_from_string`.
//! 3. The robot model: the link tree, the two drive wheels, the robot frame, the footprint, the
//!    mass and the sensor frame.
//!
//! Conventions (REP 103): the base link's z axis is up and its x axis forward, so the ground plane
//! is the base link's xy plane moved down to the wheels' lowest points, and the robot frame is the
//! base link frame moved to the ground projection of the midpoint between the two wheel centres.

use super::{DiffDrive, Footprint, SensorFrame};
use crate::error::{Error, Result};
use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};
use std::collections::HashMap;
use std::f64::consts::PI;
use std::path::Path;
use urdf_rs::{Geometry, JointType};

/// How far (degrees) a wheel axis may be from the base's y axis, or from the other wheel's axis, and
/// still count as lateral / parallel. Published URDFs write pi/2 as `1.57` (0.05 degrees off), and
/// a real axle is never tilted by whole degrees, so 3 degrees accepts the first and rejects a
/// modelling error.
const AXIS_TOLERANCE_DEG: f64 = 3.0;

/// Reads a URDF file and extracts the differential drive from it.
///
/// The file must be plain URDF (xacro already expanded). Errors name the file, the item (like
/// `joint[wheel_left_joint].axis`) and what was expected.
pub fn load(path: &Path) -> Result<DiffDrive> {
    let text = crate::error::read_to_string(path)?;
    parse(&text, path)
}

/// Extracts the differential drive from URDF text; `path` is used only in error messages.
///
/// The drive wheels are the two `continuous` (or full-turn `revolute`) joints whose child links
/// carry a wheel (a cylinder or sphere; the collision shape, or the visual one when the collision
/// is a mesh) and whose axes lie along the base link's y axis, one at +y (left) and one at -y
/// (right). Everything else with collision geometry (casters, bumpers, sensors) only widens the
/// footprint.
pub fn parse(text: &str, path: &Path) -> Result<DiffDrive> {
    super::xml_check::check(text, path)?;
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

/// A URDF `<origin>` as a rigid transform. URDF's `rpy` is roll about the fixed x axis, then pitch
/// about fixed y, then yaw about fixed z (R = Rz(yaw) Ry(pitch) Rx(roll)), which is exactly what
/// nalgebra's `from_euler_angles(roll, pitch, yaw)` builds (checked by a unit test below).
fn isometry(pose: &urdf_rs::Pose) -> Isometry3<f64> {
    let [x, y, z] = pose.xyz.0;
    let [roll, pitch, yaw] = pose.rpy.0;
    Isometry3::from_parts(
        Translation3::new(x, y, z),
        UnitQuaternion::from_euler_angles(roll, pitch, yaw),
    )
}

/// Centre and half extents along the parent frame's axes of the axis-aligned box around a shape
/// placed at `pose`. The extents are exact for every primitive (a rotated cylinder's box is tighter
/// than the box around its rotated bounding box), so a wheel tilted by the usual `rpy="-1.57 0 0"`
/// gets the footprint its true shape has. `None` for meshes, which qnav cannot read.
fn extents(pose: &Isometry3<f64>, geometry: &Geometry) -> Option<(Point3<f64>, Vector3<f64>)> {
    let r = pose.rotation.to_rotation_matrix();
    let m = r.matrix();
    let centre = Point3::from(pose.translation.vector);
    let half = match geometry {
        Geometry::Box { size } => {
            let h = Vector3::new(0.5 * size[0], 0.5 * size[1], 0.5 * size[2]);
            Vector3::from_fn(|i, _| (0..3).map(|j| m[(i, j)].abs() * h[j]).sum())
        }
        Geometry::Cylinder { radius, length } => Vector3::from_fn(|i, _| {
            let a = m[(i, 2)];
            0.5 * length * a.abs() + radius * (1.0 - a * a).max(0.0).sqrt()
        }),
        Geometry::Capsule { radius, length } => {
            // URDF's capsule length is that of the cylinder between the two half-sphere caps.
            Vector3::from_fn(|i, _| 0.5 * length * m[(i, 2)].abs() + radius)
        }
        Geometry::Sphere { radius } => Vector3::repeat(*radius),
        Geometry::Mesh { .. } => return None,
    };
    Some((centre, half))
}

/// The top view of a round robot: the disc (centre, radius) of its widest upright cylinder, when
/// every other collision primitive's box lies inside it (wheels and casters tucked in, as on a
/// TurtleBot). `None` when something sticks out: the robot's outline is then its box.
fn round_outline(prims: &[(Isometry3<f64>, Geometry)]) -> Option<(Point3<f64>, f64)> {
    let upright = |pose: &Isometry3<f64>| {
        pose.rotation.to_rotation_matrix().matrix()[(2, 2)].abs() > 1.0 - 1e-9
    };
    let (k, (pose, radius)) = prims
        .iter()
        .enumerate()
        .filter_map(|(k, (pose, g))| match g {
            Geometry::Cylinder { radius, .. } if upright(pose) => Some((k, (pose, *radius))),
            _ => None,
        })
        .max_by(|a, b| a.1.1.total_cmp(&b.1.1))?;
    let c = Point3::from(pose.translation.vector);
    let inside = prims.iter().enumerate().all(|(j, (p, g))| {
        j == k
            || extents(p, g).is_some_and(|(e, h)| {
                [(-1.0, -1.0), (-1.0, 1.0), (1.0, -1.0), (1.0, 1.0)]
                    .iter()
                    .all(|(sx, sy)| {
                        (e.x + sx * h.x - c.x).hypot(e.y + sy * h.y - c.y) <= radius + 1e-9
                    })
            })
    });
    inside.then_some((c, radius))
}

/// Checks a primitive's sizes; urdf-rs accepts negative and zero radii.
fn check_geometry(geometry: &Geometry) -> std::result::Result<(), String> {
    let ok = |v: f64| v.is_finite() && v >= 0.0;
    match geometry {
        Geometry::Box { size } if !size.iter().all(|&v| ok(v)) => Err(format!(
            "box size {}; expected three sizes >= 0",
            fmt_vec(&Vector3::from(size.0))
        )),
        Geometry::Cylinder { radius, length } | Geometry::Capsule { radius, length }
            if !(ok(*radius) && *radius > 0.0 && ok(*length)) =>
        {
            Err(format!(
                "radius {} and length {}; expected a radius > 0 and a length >= 0",
                fmt_num(*radius),
                fmt_num(*length)
            ))
        }
        Geometry::Sphere { radius } if !(ok(*radius) && *radius > 0.0) => Err(format!(
            "sphere radius {}; expected a radius > 0",
            fmt_num(*radius)
        )),
        _ => Ok(()),
    }
}

/// A number for a message: three decimals at most, no trailing zeros, no `-0`.
fn fmt_num(v: f64) -> String {
    if !v.is_finite() {
        return format!("{v}");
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

/// The link tree with every link's pose (all joints at zero) in the base link frame.
struct Model<'a> {
    robot: &'a urdf_rs::Robot,
    path: &'a Path,
    index: HashMap<&'a str, usize>,
    base: usize,
    in_base: Vec<Isometry3<f64>>,
}

/// A continuous or revolute joint that might drive a wheel.
struct Candidate {
    joint: usize,
    link: usize,
    /// The joint or its child link is named like a wheel: then a shape problem is the user's
    /// mistake to report, not a sign that the joint is something else (a camera tilt, say).
    named: bool,
    /// Rotation axis in the base frame, unit length.
    axis: Vector3<f64>,
    /// Child link origin in the base frame.
    origin: Point3<f64>,
}

/// The primitive a wheel's radius comes from, placed in the base frame.
struct WheelShape {
    radius: f64,
    pose: Isometry3<f64>,
    geometry: Geometry,
}

/// An error's location and message, before the file is attached.
type Located = (String, String);

/// Sort key of a left/right wheel pair; smaller is better (see `drive_wheels`).
type PairKey = (u8, f64, f64, usize);

/// A drive wheel.
struct Wheel {
    joint: usize,
    link: usize,
    axis: Vector3<f64>,
    centre: Point3<f64>,
    radius: f64,
    /// The primitive the radius came from, placed in the base frame (for the footprint when the
    /// wheel's collision is a mesh).
    shape: (Isometry3<f64>, Geometry),
}

impl<'a> Model<'a> {
    fn err(&self, location: impl Into<String>, message: impl Into<String>) -> Error {
        Error::invalid(self.path, location, message)
    }

    fn build(robot: &'a urdf_rs::Robot, path: &'a Path) -> Result<Self> {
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

    fn link(&self, i: usize) -> &'a urdf_rs::Link {
        &self.robot.links[i]
    }

    fn joint(&self, j: usize) -> &'a urdf_rs::Joint {
        &self.robot.joints[j]
    }

    fn base_name(&self) -> &'a str {
        &self.link(self.base).name
    }

    /// Continuous and revolute joints whose child could be a wheel. A child without collision
    /// geometry is only considered when named like a wheel, so that spinning sensor frames and
    /// other massless helpers are not mistaken for wheels.
    fn candidates(&self) -> Result<Vec<Candidate>> {
        let mut out = Vec::new();
        for (j, joint) in self.robot.joints.iter().enumerate() {
            if !matches!(
                joint.joint_type,
                JointType::Continuous | JointType::Revolute
            ) {
                continue;
            }
            let Some(&link) = self.index.get(joint.child.link.as_str()) else {
                continue;
            };
            let named =
                contains_ci(&joint.name, "wheel") || contains_ci(&self.link(link).name, "wheel");
            if !named && self.link(link).collision.is_empty() {
                continue;
            }
            // urdf-rs 0.9 gives [1,0,0] for a missing <axis>, which is the URDF default, but
            // [0,0,0] is taken as written: a joint that cannot turn.
            let raw = Vector3::from(joint.axis.xyz.0);
            let norm = raw.norm();
            if norm.is_nan() || norm <= 1e-12 {
                if named {
                    return Err(self.err(
                        format!("joint[{}].axis", joint.name),
                        format!(
                            "axis {} has no direction; expected the wheel's rotation axis, e.g. \
                             xyz=\"0 1 0\"",
                            fmt_vec(&raw)
                        ),
                    ));
                }
                continue;
            }
            let pose = &self.in_base[link];
            out.push(Candidate {
                joint: j,
                link,
                named,
                axis: pose.rotation * (raw / norm),
                origin: Point3::from(pose.translation.vector),
            });
        }
        Ok(out)
    }

    /// The wheel's shape: the largest cylinder or sphere among its collisions, else among its
    /// visuals. The visual fallback exists because some robots give wheels a mesh collision
    /// (qnav cannot read meshes) but a primitive visual. A cylinder must lie along the joint axis:
    /// an upright cylinder means a forgotten `rpy`, and its "radius" would not be the rolling one.
    fn wheel_shape(&self, c: &Candidate) -> std::result::Result<Option<WheelShape>, Located> {
        let link = self.link(c.link);
        let pose = &self.in_base[c.link];
        let collisions = link.collision.iter().map(|s| (&s.origin, &s.geometry));
        let visuals = link.visual.iter().map(|s| (&s.origin, &s.geometry));
        let lists: [(&str, Vec<_>); 2] = [
            ("collision", collisions.collect()),
            ("visual", visuals.collect()),
        ];
        let cos_tol = AXIS_TOLERANCE_DEG.to_radians().cos();
        for (kind, list) in lists {
            let mut best: Option<WheelShape> = None;
            for (k, (origin, geometry)) in list.into_iter().enumerate() {
                let placed = pose * isometry(origin);
                let loc = || format!("link[{}].{kind}[{k}].geometry", link.name);
                let radius = match geometry {
                    Geometry::Cylinder { radius, .. } | Geometry::Sphere { radius } => *radius,
                    _ => continue,
                };
                check_geometry(geometry).map_err(|m| (loc(), m))?;
                if matches!(geometry, Geometry::Cylinder { .. }) {
                    let cyl_axis = placed.rotation * Vector3::z();
                    if cyl_axis.dot(&c.axis).abs() < cos_tol {
                        return Err((
                            loc(),
                            format!(
                                "the wheel cylinder's axis {} (in {}) is not along the joint axis \
                                 {}; expected the cylinder laid on its side along the axle (URDF \
                                 cylinders stand on z, so a wheel needs e.g. rpy=\"1.5708 0 0\")",
                                fmt_vec(&cyl_axis),
                                self.base_name(),
                                fmt_vec(&c.axis)
                            ),
                        ));
                    }
                }
                if best.as_ref().is_none_or(|b| radius > b.radius) {
                    best = Some(WheelShape {
                        radius,
                        pose: placed,
                        geometry: geometry.clone(),
                    });
                }
            }
            if best.is_some() {
                return Ok(best);
            }
        }
        Ok(None)
    }

    /// Turns a lateral candidate into a wheel, or says why it is none. `Ok(None)` means "not a
    /// wheel" (a tilt joint, say); an error is raised only for joints named like wheels.
    fn wheel(&self, c: &Candidate) -> Result<Option<Wheel>> {
        let joint = self.joint(c.joint);
        if joint.joint_type == JointType::Revolute {
            // rapier3d-urdf applies revolute limits, so a drive wheel with a short range would
            // stop turning after a fraction of a metre.
            let span = joint.limit.upper - joint.limit.lower;
            if span.is_nan() || span < 2.0 * PI - 1e-9 {
                if !c.named {
                    return Ok(None);
                }
                return Err(self.err(
                    format!("joint[{}].limit", joint.name),
                    format!(
                        "revolute wheel joint turns only from {} to {} rad; expected \
                         type=\"continuous\" or limits at least 2*pi apart so the wheel can roll",
                        fmt_num(joint.limit.lower),
                        fmt_num(joint.limit.upper)
                    ),
                ));
            }
        }
        match self.wheel_shape(c) {
            Ok(Some(shape)) => Ok(Some(Wheel {
                joint: c.joint,
                link: c.link,
                axis: c.axis,
                centre: Point3::from(shape.pose.translation.vector),
                radius: shape.radius,
                shape: (shape.pose, shape.geometry),
            })),
            Ok(None) if c.named => Err(self.err(
                format!("link[{}]", self.link(c.link).name),
                "the wheel has no <cylinder> or <sphere> collision or visual to take its radius \
                 from (mesh files are not read); expected a cylinder collision"
                    .to_string(),
            )),
            Err((loc, msg)) if c.named => Err(self.err(loc, msg)),
            _ => Ok(None),
        }
    }

    /// Finds the left and right drive wheels.
    fn drive_wheels(&self) -> Result<(Wheel, Wheel)> {
        let cos_tol = AXIS_TOLERANCE_DEG.to_radians().cos();
        let lateral = |a: &Vector3<f64>| a.y.abs() >= cos_tol;
        let candidates = self.candidates()?;
        let mut wheels = Vec::new();
        for c in candidates.iter().filter(|c| lateral(&c.axis)) {
            if let Some(w) = self.wheel(c)? {
                wheels.push(w);
            }
        }
        // Side by the wheel centre's y; a wheel on the centre line (a central drive wheel of
        // another kind of robot) is on neither side.
        let side_eps = 1e-6;
        let lefts: Vec<&Wheel> = wheels.iter().filter(|w| w.centre.y > side_eps).collect();
        let rights: Vec<&Wheel> = wheels.iter().filter(|w| w.centre.y < -side_eps).collect();

        // With more than two lateral wheels (a skid-steer robot, extra idlers) take the pair that
        // is most clearly a left/right pair: names saying left and right first, then the most
        // symmetric about x, then the one nearest the base origin, then the first written.
        let mut best: Option<(PairKey, usize, usize)> = None;
        for (li, l) in wheels.iter().enumerate() {
            if l.centre.y <= side_eps {
                continue;
            }
            for (ri, r) in wheels.iter().enumerate() {
                if r.centre.y >= -side_eps {
                    continue;
                }
                let names = |w: &Wheel, word: &str| {
                    contains_ci(&self.joint(w.joint).name, word)
                        || contains_ci(&self.link(w.link).name, word)
                };
                let name_score = 2 - u8::from(names(l, "left")) - u8::from(names(r, "right"));
                let asym = (l.centre.x - r.centre.x).abs()
                    + (l.centre.y + r.centre.y).abs()
                    + (l.centre.z - r.centre.z).abs()
                    + (l.radius - r.radius).abs();
                let mid_x = (0.5 * (l.centre.x + r.centre.x)).abs();
                let key = (name_score, asym, mid_x, li.min(ri));
                let better = match &best {
                    None => true,
                    Some((k, _, _)) => (key.0, key.1, key.2, key.3)
                        .partial_cmp(&(k.0, k.1, k.2, k.3))
                        .is_some_and(|o| o.is_lt()),
                };
                if better {
                    best = Some((key, li, ri));
                }
            }
        }
        let Some((_, li, ri)) = best else {
            return Err(self.no_pair(&candidates, &wheels, &lefts, &rights));
        };
        // Remove the higher index first so the lower one stays valid.
        let (right, left) = if li > ri {
            let l = wheels.swap_remove(li);
            (wheels.swap_remove(ri), l)
        } else {
            let r = wheels.swap_remove(ri);
            (r, wheels.swap_remove(li))
        };
        self.check_pair(&left, &right)?;
        Ok((left, right))
    }

    /// Checks that the chosen wheels make a differential drive: parallel axes, equal radii,
    /// opposite each other, touching the ground at the same height.
    fn check_pair(&self, l: &Wheel, r: &Wheel) -> Result<()> {
        let cos_tol = AXIS_TOLERANCE_DEG.to_radians().cos();
        let lj = &self.joint(l.joint).name;
        let rj = &self.joint(r.joint).name;
        if l.axis.dot(&r.axis).abs() < cos_tol {
            return Err(self.not_parallel(lj, &l.axis, &r.axis));
        }
        let mean_r = 0.5 * (l.radius + r.radius);
        if (l.radius - r.radius).abs() > 0.01 * mean_r {
            return Err(self.err(
                format!("link[{}]", self.link(r.link).name),
                format!(
                    "wheel radii differ (left {} m, right {} m); expected equal wheels",
                    fmt_num(l.radius),
                    fmt_num(r.radius)
                ),
            ));
        }
        let tol = 0.1 * mean_r;
        if (l.centre.x - r.centre.x).abs() > tol {
            return Err(self.err(
                format!("joint[{rj}].origin"),
                format!(
                    "the wheels are not opposite each other (left at x = {} m, right at x = {} m \
                     in {}); expected both on one axle",
                    fmt_num(l.centre.x),
                    fmt_num(r.centre.x),
                    self.base_name()
                ),
            ));
        }
        let (lz, rz) = (l.centre.z - l.radius, r.centre.z - r.radius);
        if (lz - rz).abs() > tol {
            return Err(self.err(
                format!("joint[{rj}].origin"),
                format!(
                    "the wheels touch the ground at different heights (left {} m, right {} m in \
                     {}, joint {lj} and {rj}); expected a level chassis",
                    fmt_num(lz),
                    fmt_num(rz),
                    self.base_name()
                ),
            ));
        }
        Ok(())
    }

    fn not_parallel(&self, left_joint: &str, left: &Vector3<f64>, right: &Vector3<f64>) -> Error {
        self.err(
            format!("joint[{left_joint}].axis"),
            format!(
                "wheel axes are not parallel (left {}, right {}, in {}); expected parallel axes \
                 along the base's y axis",
                fmt_vec(left),
                fmt_vec(right),
                self.base_name()
            ),
        )
    }

    /// Says why no left/right pair was found, naming the joints involved.
    fn no_pair(
        &self,
        candidates: &[Candidate],
        wheels: &[Wheel],
        lefts: &[&Wheel],
        rights: &[&Wheel],
    ) -> Error {
        let cos_tol = AXIS_TOLERANCE_DEG.to_radians().cos();
        let base = self.base_name();
        // Joints named like wheels whose axes are not lateral: the usual cause is a wrong axis
        // or rpy on one of them, which deserves a message about axes, not "no wheels".
        let named: Vec<&Candidate> = candidates.iter().filter(|c| c.named).collect();
        if named.len() >= 2 && named.iter().any(|c| c.axis.y.abs() < cos_tol) {
            let by_y = |a: &&&Candidate, b: &&&Candidate| a.origin.y.total_cmp(&b.origin.y);
            if let (Some(l), Some(r)) = (named.iter().max_by(by_y), named.iter().min_by(by_y))
                && l.origin.y > 0.0
                && r.origin.y < 0.0
            {
                let lj = &self.joint(l.joint).name;
                if l.axis.dot(&r.axis).abs() < cos_tol {
                    return self.not_parallel(lj, &l.axis, &r.axis);
                }
                return self.err(
                    format!("joint[{lj}].axis"),
                    format!(
                        "the wheel axes {} (in {base}) are not along its y axis; expected wheels \
                         turning about y so that the robot drives along x (REP 103: x forward, y \
                         left)",
                        fmt_vec(&l.axis)
                    ),
                );
            }
        }
        let joint_name = |w: &Wheel| self.joint(w.joint).name.clone();
        match wheels {
            [] => {
                let turning: Vec<String> = candidates
                    .iter()
                    .map(|c| format!("{} (axis {})", self.joint(c.joint).name, fmt_vec(&c.axis)))
                    .collect();
                self.err(
                    "joints",
                    format!(
                        "no drive wheels found (continuous/revolute joints with wheel links: {}); \
                         expected two continuous joints from {base} to links with a cylinder \
                         collision, turning about {base}'s y axis, one at +y (left) and one at -y \
                         (right)",
                        if turning.is_empty() {
                            "none".to_string()
                        } else {
                            turning.join(", ")
                        }
                    ),
                )
            }
            [w] => self.err(
                format!("joint[{}]", joint_name(w)),
                format!(
                    "only one drive wheel found (at y = {} m in {base}); expected two, one at +y \
                     (left) and one at -y (right)",
                    fmt_num(w.centre.y)
                ),
            ),
            _ => {
                let (side, list) = if rights.is_empty() {
                    ("left (+y)", lefts)
                } else {
                    ("right (-y)", rights)
                };
                let names: Vec<String> = list.iter().map(|w| joint_name(w)).collect();
                let first = names.first().cloned().unwrap_or_default();
                self.err(
                    format!("joint[{first}]"),
                    format!(
                        "the drive wheels ({}) are all on the {side} side of {base} or on its \
                         centre line; expected one at +y (left) and one at -y (right)",
                        if names.is_empty() {
                            wheels.iter().map(joint_name).collect::<Vec<_>>().join(", ")
                        } else {
                            names.join(", ")
                        }
                    ),
                )
            }
        }
    }

    /// Sum of the links' masses.
    fn mass(&self) -> Result<f64> {
        let mut total = 0.0;
        for link in &self.robot.links {
            let m = link.inertial.mass.value;
            if !(m.is_finite() && m >= 0.0) {
                return Err(self.err(
                    format!("link[{}].inertial.mass", link.name),
                    format!("mass {}; expected a mass >= 0 kg", fmt_num(m)),
                ));
            }
            total += m;
        }
        if total.is_nan() || total <= 0.0 {
            return Err(self.err(
                "link[*].inertial.mass",
                "the links' <inertial><mass> values sum to 0 kg; expected the body links to have \
                 masses (a physics backend needs them)",
            ));
        }
        Ok(total)
    }

    /// Axis-aligned box (min, max) in the base frame around all collision geometry. Meshes are
    /// skipped when the link has primitive collisions too (they are then usually a detailed
    /// duplicate); a wheel with only mesh collision uses the primitive its radius came from; any
    /// other mesh-only link is an error, since leaving it out would give a footprint smaller than
    /// the robot.
    /// Every collision primitive placed in the base frame, wheels included.
    fn collision_primitives(&self, wheels: [&Wheel; 2]) -> Result<Vec<(Isometry3<f64>, Geometry)>> {
        let mut out = Vec::new();
        for (i, link) in self.robot.links.iter().enumerate() {
            let pose = &self.in_base[i];
            let primitives = link
                .collision
                .iter()
                .filter(|c| !matches!(c.geometry, Geometry::Mesh { .. }))
                .count();
            for (k, col) in link.collision.iter().enumerate() {
                if let Geometry::Mesh { filename, .. } = &col.geometry {
                    if primitives > 0 {
                        continue;
                    }
                    if let Some(w) = wheels.iter().find(|w| w.link == i) {
                        out.push((w.shape.0, w.shape.1.clone()));
                        continue;
                    }
                    return Err(self.err(
                        format!("link[{}].collision[{k}].geometry", link.name),
                        format!(
                            "mesh collisions are not supported (qnav does not read mesh files \
                             such as `{filename}`); expected a <box>, <cylinder>, <sphere> or \
                             <capsule> collision approximating link `{}`",
                            link.name
                        ),
                    ));
                }
                check_geometry(&col.geometry).map_err(|m| {
                    self.err(format!("link[{}].collision[{k}].geometry", link.name), m)
                })?;
                out.push((pose * isometry(&col.origin), col.geometry.clone()));
            }
        }
        // Wheels whose radius came from a visual still take up room.
        for w in wheels {
            out.push((w.shape.0, w.shape.1.clone()));
        }
        Ok(out)
    }

    /// The axis-aligned box around the collision primitives.
    fn collision_box(prims: &[(Isometry3<f64>, Geometry)]) -> (Point3<f64>, Point3<f64>) {
        let mut lo = Point3::new(f64::INFINITY, f64::INFINITY, f64::INFINITY);
        let mut hi = Point3::new(f64::NEG_INFINITY, f64::NEG_INFINITY, f64::NEG_INFINITY);
        for (pose, geometry) in prims {
            if let Some((c, h)) = extents(pose, geometry) {
                lo = lo.inf(&(c - h));
                hi = hi.sup(&(c + h));
            }
        }
        (lo, hi)
    }

    /// The sensor link: exact names first (`base_scan`, `laser`, `scan`, `lidar`), then names
    /// like `laser_link` or `lidar_frame`, then any name containing scan/laser/lidar (shortest
    /// first), so that a `laser_mount` bracket loses to the `laser` it holds.
    fn sensor_link(&self) -> Option<usize> {
        const EXACT: [&str; 4] = ["base_scan", "laser", "scan", "lidar"];
        self.robot
            .links
            .iter()
            .enumerate()
            .filter_map(|(i, l)| {
                let name = l.name.to_ascii_lowercase();
                if !["scan", "laser", "lidar"].iter().any(|w| name.contains(w)) {
                    return None;
                }
                let rank = match EXACT.iter().position(|e| *e == name) {
                    Some(p) => p,
                    None if name.ends_with("_link") || name.ends_with("_frame") => EXACT.len(),
                    None => EXACT.len() + 1,
                };
                Some(((rank, name.len(), i), i))
            })
            .min_by_key(|(key, _)| *key)
            .map(|(_, i)| i)
    }

    fn diff_drive(&self) -> Result<DiffDrive> {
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

        let prims = self.collision_primitives([&left, &right])?;
        let (lo, hi) = Self::collision_box(&prims);
        let footprint = match round_outline(&prims) {
            Some((c, r)) => Footprint {
                min_x_m: c.x - r - origin.x,
                max_x_m: c.x + r - origin.x,
                min_y_m: c.y - r - origin.y,
                max_y_m: c.y + r - origin.y,
                round: true,
            },
            None => Footprint {
                min_x_m: lo.x - origin.x,
                max_x_m: hi.x - origin.x,
                min_y_m: lo.y - origin.y,
                max_y_m: hi.y - origin.y,
                round: false,
            },
        };
        let height_m = hi.z - origin.z;

        let sensor = match self.sensor_link() {
            Some(i) => {
                let pose = &self.in_base[i];
                let p = pose.translation.vector - origin.coords;
                let x_axis = pose.rotation * Vector3::x();
                // Heading of the link's x axis seen from above; a link whose x points straight up
                // or down has no heading, and 0 is as good as any.
                let yaw = if x_axis.x.hypot(x_axis.y) > 1e-9 {
                    x_axis.y.atan2(x_axis.x)
                } else {
                    0.0
                };
                SensorFrame {
                    link: self.link(i).name.clone(),
                    x_m: p.x,
                    y_m: p.y,
                    z_m: p.z,
                    yaw_rad: yaw,
                }
            }
            None => {
                let c = footprint.center_in_robot();
                SensorFrame {
                    link: "default".to_string(),
                    x_m: c.x,
                    y_m: c.y,
                    z_m: height_m,
                    yaw_rad: 0.0,
                }
            }
        };

        let speeds: Vec<f64> = [&left, &right]
            .iter()
            .map(|w| self.joint(w.joint).limit.velocity)
            .filter(|v| v.is_finite() && *v > 0.0)
            .collect();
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

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Rotation3;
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

    fn pose(xyz: [f64; 3], rpy: [f64; 3]) -> urdf_rs::Pose {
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

    #[test]
    fn cylinder_on_its_side_has_exact_extents() {
        let iso = isometry(&pose([0.0, 0.08, 0.0], [FRAC_PI_2, 0.0, 0.0]));
        let (c, h) = extents(
            &iso,
            &Geometry::Cylinder {
                radius: 0.033,
                length: 0.018,
            },
        )
        .unwrap();
        assert!((c.coords - Vector3::new(0.0, 0.08, 0.0)).norm() < 1e-12);
        assert!((h - Vector3::new(0.033, 0.009, 0.033)).norm() < 1e-12);
    }

    #[test]
    fn tilted_cylinder_extent_is_tighter_than_its_box_corners() {
        // 45 degrees about x: the exact half-extent in y is l/2 cos45 + r sin45... per axis.
        let a = PI / 4.0;
        let iso = isometry(&pose([0.0; 3], [a, 0.0, 0.0]));
        let (_, h) = extents(
            &iso,
            &Geometry::Cylinder {
                radius: 1.0,
                length: 2.0,
            },
        )
        .unwrap();
        let s = a.sin();
        assert!((h.x - 1.0).abs() < 1e-12);
        assert!((h.y - (s + s)).abs() < 1e-12);
        assert!((h.z - (s + s)).abs() < 1e-12);
        // The box corner method would give (1, 2.12, 2.12) for y and z; exact is 1.414.
        assert!(h.y < 1.5);
    }

    #[test]
    fn rotated_box_extents() {
        let iso = isometry(&pose([1.0, 0.0, 0.0], [0.0, 0.0, PI / 6.0]));
        let (c, h) = extents(
            &iso,
            &Geometry::Box {
                size: urdf_rs::Vec3([2.0, 1.0, 0.5]),
            },
        )
        .unwrap();
        let (s, co) = (PI / 6.0).sin_cos();
        assert!((c.x - 1.0).abs() < 1e-12);
        assert!((h.x - (co * 1.0 + s * 0.5)).abs() < 1e-12);
        assert!((h.y - (s * 1.0 + co * 0.5)).abs() < 1e-12);
        assert!((h.z - 0.25).abs() < 1e-12);
    }

    #[test]
    fn capsule_and_sphere_extents() {
        let iso = Isometry3::identity();
        let (_, h) = extents(
            &iso,
            &Geometry::Capsule {
                radius: 0.1,
                length: 0.4,
            },
        )
        .unwrap();
        assert!((h - Vector3::new(0.1, 0.1, 0.3)).norm() < 1e-12);
        let (_, h) = extents(&iso, &Geometry::Sphere { radius: 0.2 }).unwrap();
        assert!((h - Vector3::repeat(0.2)).norm() < 1e-12);
        assert!(
            extents(
                &iso,
                &Geometry::Mesh {
                    filename: "a.stl".into(),
                    scale: None
                }
            )
            .is_none()
        );
    }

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
            "<!-- <xacro:include/> $(find x) --><robot name='r'><xacro:property name='a' value='1'/></robot>",
        );
        assert!(
            e.contains("<xacro:property>") && e.contains("xacro t.urdf"),
            "{e}"
        );
    }
}
