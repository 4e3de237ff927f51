//! The robot's body: the footprint seen from above, its height, and its mass.

use super::Footprint;
use super::fmt_num;
use super::fmt_vec;
use super::tree::{Model, isometry};
use super::wheels::Wheel;
use crate::error::Result;
use nalgebra::{Isometry3, Point3, Vector3};
use urdf_rs::Geometry;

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
pub(super) fn check_geometry(geometry: &Geometry) -> std::result::Result<(), String> {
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

impl Model<'_> {
    /// Sum of the links' masses.
    pub(super) fn mass(&self) -> Result<f64> {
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

    /// Every collision primitive placed in the base frame, wheels included. Meshes are skipped
    /// when the link has primitive collisions too (they are then usually a detailed duplicate); a
    /// wheel with only mesh collision uses the primitive its radius came from; any other mesh-only
    /// link is an error, since leaving it out would give a footprint smaller than the robot.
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

    /// The robot seen from above, and the height of its top, both relative to `origin` (the robot
    /// frame's origin in the base frame).
    pub(super) fn footprint(
        &self,
        wheels: [&Wheel; 2],
        origin: &Point3<f64>,
    ) -> Result<(Footprint, f64)> {
        let prims = self.collision_primitives(wheels)?;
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
        Ok((footprint, height_m))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::robot::urdf::tree::tests::pose;
    use std::f64::consts::{FRAC_PI_2, PI};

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
}
