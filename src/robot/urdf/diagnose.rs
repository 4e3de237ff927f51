//! Wheel diagnosis: whether the chosen pair makes a differential drive, and when no pair is
//! found, which joints are to blame and why.

use super::tree::Model;
use super::wheels::{AXIS_TOLERANCE_DEG, Candidate, Wheel};
use super::{MAX_WHEEL_RADIUS_M, fmt_num, fmt_vec};
use crate::error::{Error, Result};
use nalgebra::Vector3;

impl Model<'_> {
    /// Checks that the chosen wheels make a differential drive: parallel axes, equal radii,
    /// opposite each other, touching the ground at the same height.
    pub(super) fn check_pair(&self, l: &Wheel, r: &Wheel) -> Result<()> {
        for w in [l, r] {
            if !(w.radius > 0.0 && w.radius <= MAX_WHEEL_RADIUS_M) {
                return Err(self.err(
                    format!("link[{}]", self.link(w.link).name),
                    format!(
                        "wheel radius {} m; expected a finite radius in (0, {}] m",
                        fmt_num(w.radius),
                        fmt_num(MAX_WHEEL_RADIUS_M)
                    ),
                ));
            }
        }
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
    pub(super) fn no_pair(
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
}
