//! Wheel detection: which joints drive the robot, and each wheel's axis, centre and radius.

use super::body::check_geometry;
use super::tree::{Model, isometry};
use super::{contains_ci, fmt_num, fmt_vec};
use crate::error::Result;
use nalgebra::{Isometry3, Point3, Vector3};
use std::f64::consts::PI;
use urdf_rs::{Geometry, JointType};

/// How far (degrees) a wheel axis may be from the base's y axis, or from the other wheel's axis, and
/// still count as lateral / parallel. Published URDFs write pi/2 as `1.57` (0.05 degrees off), and
/// a real axle is never tilted by whole degrees, so 3 degrees accepts the first and rejects a
/// modelling error.
pub(super) const AXIS_TOLERANCE_DEG: f64 = 3.0;

/// A continuous or revolute joint that might drive a wheel.
pub(super) struct Candidate {
    pub(super) joint: usize,
    pub(super) link: usize,
    /// The joint or its child link is named like a wheel: then a shape problem is the user's
    /// mistake to report, not a sign that the joint is something else (a camera tilt, say).
    pub(super) named: bool,
    /// Rotation axis in the base frame, unit length.
    pub(super) axis: Vector3<f64>,
    /// Child link origin in the base frame.
    pub(super) origin: Point3<f64>,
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
pub(super) struct Wheel {
    pub(super) joint: usize,
    pub(super) link: usize,
    pub(super) axis: Vector3<f64>,
    pub(super) centre: Point3<f64>,
    pub(super) radius: f64,
    /// The primitive the radius came from, placed in the base frame (for the footprint when the
    /// wheel's collision is a mesh).
    pub(super) shape: (Isometry3<f64>, Geometry),
}

impl Model<'_> {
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
    pub(super) fn drive_wheels(&self) -> Result<(Wheel, Wheel)> {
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
                        .is_some_and(std::cmp::Ordering::is_lt),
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
}
