//! Geometric and landmark transforms of a world: the paper's "different dimensions", "different
//! angles" and landmark-free variants are made from a training world this way.

use super::{Goal, LandmarkId, World};
use crate::error::{Error, Result};
use crate::geom::{P2, Pose2, V2, wrap_angle};
use nalgebra::Matrix2;

/// Vertices used when a disc goal becomes an ellipse under a non-similar map.
const ELLIPSE_VERTICES: usize = 32;

/// A transform of a world. The linear parts are applied in a fixed order: scale, shear, mirror,
/// rotate; then landmarks are stripped or relabelled.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct WorldTransform {
    /// Scale factors along x and y (applied first).
    pub scale: Option<(f64, f64)>,
    /// Shear `x' = x + k y`.
    pub shear: Option<f64>,
    /// Mirror about the y axis (`x' = -x`).
    pub mirror: bool,
    /// Rotation about the origin, counter-clockwise, radians.
    pub rotate_rad: Option<f64>,
    /// Remove every landmark.
    pub strip_landmarks: bool,
    /// Add this to every landmark id (so that a policy meets ids it has never seen).
    pub relabel_offset: Option<LandmarkId>,
}

impl WorldTransform {
    /// The linear map of the geometric part.
    pub fn matrix(&self) -> Matrix2<f64> {
        let mut m = Matrix2::identity();
        if let Some((sx, sy)) = self.scale {
            m = Matrix2::new(sx, 0.0, 0.0, sy) * m;
        }
        if let Some(k) = self.shear {
            m = Matrix2::new(1.0, k, 0.0, 1.0) * m;
        }
        if self.mirror {
            m = Matrix2::new(-1.0, 0.0, 0.0, 1.0) * m;
        }
        if let Some(a) = self.rotate_rad {
            m = rotation(a) * m;
        }
        m
    }

    /// Applies the transform. Fails if the map is singular or a relabelled id would overflow.
    pub fn apply(&self, world: &World) -> Result<World> {
        let m = self.matrix();
        let det = m.determinant();
        if det.abs() < 1e-12 || !det.is_finite() {
            return Err(Error::config(
                "transform.matrix",
                format!("the transform is singular (determinant {det}); expected non-zero scales"),
            ));
        }
        let map = |p: &P2| P2::from(m * p.coords);
        let mut out = world.clone();
        for w in &mut out.walls {
            w.segment.a = map(&w.segment.a);
            w.segment.b = map(&w.segment.b);
            if self.strip_landmarks {
                w.landmark = None;
                w.color = None;
            } else if let (Some(off), Some(id)) = (self.relabel_offset, w.landmark) {
                w.landmark = Some(id.checked_add(off).ok_or_else(|| {
                    Error::config(
                        "transform.relabel_offset",
                        format!("landmark {id} + {off} overflows; expected a smaller offset"),
                    )
                })?);
                // The display colour followed the old id; let it follow the new one.
                w.color = None;
            }
        }
        for s in &mut out.starts {
            let p = map(&s.position());
            let d = m * V2::new(s.heading_rad.cos(), s.heading_rad.sin());
            *s = Pose2::new(p.x, p.y, wrap_angle(d.y.atan2(d.x)));
        }
        out.goal = match &world.goal {
            Goal::Circle { center, radius_m } => {
                // A similarity keeps a disc a disc; anything else makes it an ellipse.
                let mtm = m.transpose() * m;
                let s2 = mtm[(0, 0)];
                if (mtm[(0, 1)]).abs() < 1e-12 && (mtm[(1, 1)] - s2).abs() < 1e-12 {
                    Goal::Circle {
                        center: map(center),
                        radius_m: radius_m * s2.sqrt(),
                    }
                } else {
                    let mut points: Vec<P2> = (0..ELLIPSE_VERTICES)
                        .map(|i| {
                            let t = 2.0 * std::f64::consts::PI * i as f64 / ELLIPSE_VERTICES as f64;
                            map(&(center + V2::new(t.cos(), t.sin()) * *radius_m))
                        })
                        .collect();
                    if det < 0.0 {
                        points.reverse();
                    }
                    Goal::Polygon { points }
                }
            }
            Goal::Polygon { points } => {
                let mut points: Vec<P2> = points.iter().map(map).collect();
                if det < 0.0 {
                    points.reverse();
                }
                Goal::Polygon { points }
            }
        };
        // Clearances scale with the world: a squeezed world is checked against the robot as it is.
        Ok(out)
    }
}

/// A rotation matrix that is exact for multiples of 90 degrees, so that four quarter turns give the
/// original coordinates back bit for bit.
fn rotation(angle_rad: f64) -> Matrix2<f64> {
    let quarter = angle_rad / std::f64::consts::FRAC_PI_2;
    let (c, s) = if (quarter - quarter.round()).abs() < 1e-12 {
        match (quarter.round() as i64).rem_euclid(4) {
            0 => (1.0, 0.0),
            1 => (0.0, 1.0),
            2 => (-1.0, 0.0),
            _ => (0.0, -1.0),
        }
    } else {
        (angle_rad.cos(), angle_rad.sin())
    };
    Matrix2::new(c, -s, s, c)
}
