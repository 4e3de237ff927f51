//! Plane geometry in metres and radians: poses, segments, rays and the exact tests that the
//! reference backend, the world validator and (later) RLPR share.

pub mod rays;

pub use rays::{Fan, RayHit, SegmentCaster, circle_dirs};

use nalgebra::{Point2, Rotation2, Vector2};
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// A point in the plane, metres.
pub type P2 = Point2<f64>;
/// A vector in the plane, metres.
pub type V2 = Vector2<f64>;

/// Tolerance for geometric predicates, metres. Far below any distance that matters for a robot of
/// 0.2 m and far above f64 round-off for worlds of tens of metres.
pub const EPS_M: f64 = 1e-9;

/// Wraps an angle into (-pi, pi].
pub fn wrap_angle(angle_rad: f64) -> f64 {
    let mut a = angle_rad.rem_euclid(2.0 * PI);
    if a > PI {
        a -= 2.0 * PI;
    }
    a
}

/// A planar pose: position and heading (counter-clockwise from +x) in the world frame.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Pose2 {
    /// x, metres.
    pub x_m: f64,
    /// y, metres.
    pub y_m: f64,
    /// Heading, radians counter-clockwise from +x.
    pub heading_rad: f64,
}

impl Pose2 {
    /// A pose from metres and radians.
    pub fn new(x_m: f64, y_m: f64, heading_rad: f64) -> Self {
        Self {
            x_m,
            y_m,
            heading_rad,
        }
    }

    /// The position as a point.
    pub fn position(&self) -> P2 {
        P2::new(self.x_m, self.y_m)
    }

    /// The unit vector along the heading.
    pub fn forward(&self) -> V2 {
        V2::new(self.heading_rad.cos(), self.heading_rad.sin())
    }

    /// Maps a point from this pose's frame (x forward, y left) to the parent frame.
    pub fn transform_point(&self, p_in_local: &P2) -> P2 {
        let world_from_local = Rotation2::new(self.heading_rad);
        self.position() + world_from_local * p_in_local.coords
    }

    /// Maps a point from the parent frame into this pose's frame.
    pub fn inverse_transform_point(&self, p_in_parent: &P2) -> P2 {
        let local_from_world = Rotation2::new(-self.heading_rad);
        P2::from(local_from_world * (p_in_parent - self.position()))
    }

    /// Maps a direction from this pose's frame to the parent frame.
    pub fn transform_vector(&self, v_in_local: &V2) -> V2 {
        Rotation2::new(self.heading_rad) * v_in_local
    }

    /// The pose of `local` (given in this pose's frame) in the parent frame.
    pub fn compose(&self, local: &Pose2) -> Pose2 {
        let p = self.transform_point(&local.position());
        Pose2::new(p.x, p.y, wrap_angle(self.heading_rad + local.heading_rad))
    }
}

/// A line segment between two points.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Segment2 {
    /// First end.
    pub a: P2,
    /// Second end.
    pub b: P2,
}

impl Segment2 {
    /// A segment from its ends.
    pub fn new(a: P2, b: P2) -> Self {
        Self { a, b }
    }

    /// Length, metres.
    pub fn length(&self) -> f64 {
        (self.b - self.a).norm()
    }

    /// The point at parameter `t` in [0, 1] from `a` to `b`.
    pub fn at(&self, t: f64) -> P2 {
        self.a + (self.b - self.a) * t
    }

    /// Distance from a point to the closest point of the segment.
    pub fn distance_to_point(&self, p: &P2) -> f64 {
        let ab = self.b - self.a;
        let len2 = ab.norm_squared();
        if len2 <= EPS_M * EPS_M {
            return (p - self.a).norm();
        }
        let t = ((p - self.a).dot(&ab) / len2).clamp(0.0, 1.0);
        (p - self.at(t)).norm()
    }

    /// Whether two segments share at least one point (touching counts).
    pub fn intersects(&self, other: &Segment2) -> bool {
        let d1 = cross(&(other.b - other.a), &(self.a - other.a));
        let d2 = cross(&(other.b - other.a), &(self.b - other.a));
        let d3 = cross(&(self.b - self.a), &(other.a - self.a));
        let d4 = cross(&(self.b - self.a), &(other.b - self.a));
        if ((d1 > EPS_M && d2 < -EPS_M) || (d1 < -EPS_M && d2 > EPS_M))
            && ((d3 > EPS_M && d4 < -EPS_M) || (d3 < -EPS_M && d4 > EPS_M))
        {
            return true;
        }
        // Collinear or touching cases: an end lies on the other segment.
        other.distance_to_point(&self.a) <= EPS_M
            || other.distance_to_point(&self.b) <= EPS_M
            || self.distance_to_point(&other.a) <= EPS_M
            || self.distance_to_point(&other.b) <= EPS_M
    }

    /// Smallest distance between two segments (0 when they intersect).
    pub fn distance_to_segment(&self, other: &Segment2) -> f64 {
        if self.intersects(other) {
            return 0.0;
        }
        self.distance_to_point(&other.a)
            .min(self.distance_to_point(&other.b))
            .min(other.distance_to_point(&self.a))
            .min(other.distance_to_point(&self.b))
    }
}

/// z component of the 2D cross product.
pub fn cross(u: &V2, v: &V2) -> f64 {
    u.x * v.y - u.y * v.x
}

/// Distance along a ray from `origin` in unit direction `dir` to the first point of `seg`, if the
/// ray meets it within `max_range_m`. A ray starting on the segment reports 0. A ray running along
/// a collinear segment reports the distance to its nearer end.
pub fn ray_segment(origin: &P2, dir: &V2, seg: &Segment2, max_range_m: f64) -> Option<f64> {
    RaysToSegment::new(origin, seg, max_range_m).hit(dir)
}

/// [`ray_segment`] for many rays from one origin to one segment: what does not depend on the
/// ray is computed once (a lidar fan tests dozens of rays per wall), with the same arithmetic, so
/// every answer is bit for bit [`ray_segment`]'s.
#[derive(Debug, Clone, Copy)]
pub struct RaysToSegment {
    origin: P2,
    seg: Segment2,
    /// b - a.
    e: V2,
    /// a - origin.
    w: V2,
    /// cross(w, e): the numerator of the distance along any ray.
    we: f64,
    max_range_m: f64,
}

impl RaysToSegment {
    /// Rays from `origin` to `seg` within `max_range_m`.
    pub fn new(origin: &P2, seg: &Segment2, max_range_m: f64) -> Self {
        let e = seg.b - seg.a;
        let w = seg.a - origin;
        Self {
            origin: *origin,
            seg: *seg,
            e,
            w,
            we: cross(&w, &e),
            max_range_m,
        }
    }

    /// The distance along the ray in unit direction `dir`, as [`ray_segment`] gives it.
    #[inline]
    pub fn hit(&self, dir: &V2) -> Option<f64> {
        let denom = cross(dir, &self.e);
        if denom.abs() <= 1e-15 {
            return self.parallel(dir);
        }
        let t = self.we / denom;
        let u = cross(&self.w, dir) / denom;
        if t >= -EPS_M && (-EPS_M..=1.0 + EPS_M).contains(&u) && t <= self.max_range_m {
            Some(t.max(0.0))
        } else {
            None
        }
    }

    /// Parallel: only a collinear segment can be hit, at its nearer end in front of the ray.
    #[cold]
    fn parallel(&self, dir: &V2) -> Option<f64> {
        if cross(&self.w, dir).abs() > EPS_M {
            return None;
        }
        let ta = self.w.dot(dir);
        let tb = (self.seg.b - self.origin).dot(dir);
        let (near, far) = if ta <= tb { (ta, tb) } else { (tb, ta) };
        if far < 0.0 {
            return None;
        }
        let t = near.max(0.0);
        (t <= self.max_range_m).then_some(t)
    }
}

/// An oriented rectangle: a pose and half extents along its local x and y.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OrientedBox {
    /// Centre and orientation of the box.
    pub pose: Pose2,
    /// Half length along the local x axis, metres.
    pub half_x_m: f64,
    /// Half width along the local y axis, metres.
    pub half_y_m: f64,
}

impl OrientedBox {
    /// The four corners, counter-clockwise from the back right.
    pub fn corners(&self) -> [P2; 4] {
        let (hx, hy) = (self.half_x_m, self.half_y_m);
        [
            P2::new(-hx, -hy),
            P2::new(hx, -hy),
            P2::new(hx, hy),
            P2::new(-hx, hy),
        ]
        .map(|c| self.pose.transform_point(&c))
    }

    /// Whether a point in the parent frame lies inside or on the box.
    pub fn contains(&self, p: &P2) -> bool {
        let q = self.pose.inverse_transform_point(p);
        q.x.abs() <= self.half_x_m + EPS_M && q.y.abs() <= self.half_y_m + EPS_M
    }

    /// Whether a segment touches or crosses the box.
    pub fn intersects_segment(&self, seg: &Segment2) -> bool {
        if self.contains(&seg.a) || self.contains(&seg.b) {
            return true;
        }
        let c = self.corners();
        (0..4).any(|i| Segment2::new(c[i], c[(i + 1) % 4]).intersects(seg))
    }
}

/// Whether a point lies inside a simple polygon (even-odd rule; points on the boundary count).
pub fn polygon_contains(polygon: &[P2], p: &P2) -> bool {
    let n = polygon.len();
    if n < 3 {
        return false;
    }
    let mut inside = false;
    for i in 0..n {
        let (a, b) = (polygon[i], polygon[(i + 1) % n]);
        if Segment2::new(a, b).distance_to_point(p) <= EPS_M {
            return true;
        }
        if (a.y > p.y) != (b.y > p.y) {
            let x_cross = a.x + (p.y - a.y) / (b.y - a.y) * (b.x - a.x);
            if p.x < x_cross {
                inside = !inside;
            }
        }
    }
    inside
}

/// Signed area of a polygon (positive when counter-clockwise), square metres.
pub fn polygon_area(polygon: &[P2]) -> f64 {
    let n = polygon.len();
    (0..n)
        .map(|i| cross(&polygon[i].coords, &polygon[(i + 1) % n].coords))
        .sum::<f64>()
        / 2.0
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wrap_angle_range() {
        assert!((wrap_angle(3.0 * PI) - PI).abs() < 1e-12);
        assert!((wrap_angle(-PI) - PI).abs() < 1e-12);
        assert!((wrap_angle(-0.5) + 0.5).abs() < 1e-12);
        assert!((wrap_angle(7.0) - (7.0 - 2.0 * PI)).abs() < 1e-12);
    }

    #[test]
    fn ray_hits_segment_head_on() {
        let seg = Segment2::new(P2::new(2.0, -1.0), P2::new(2.0, 1.0));
        let d = ray_segment(&P2::origin(), &V2::new(1.0, 0.0), &seg, 10.0).unwrap();
        assert!((d - 2.0).abs() < 1e-12);
        assert_eq!(
            ray_segment(&P2::origin(), &V2::new(-1.0, 0.0), &seg, 10.0),
            None
        );
        assert_eq!(
            ray_segment(&P2::origin(), &V2::new(1.0, 0.0), &seg, 1.5),
            None
        );
    }

    #[test]
    fn ray_at_45_degrees() {
        let seg = Segment2::new(P2::new(0.0, 3.0), P2::new(10.0, 3.0));
        let dir = V2::new(1.0, 1.0).normalize();
        let d = ray_segment(&P2::origin(), &dir, &seg, 10.0).unwrap();
        assert!((d - 3.0 * 2f64.sqrt()).abs() < 1e-12);
    }

    #[test]
    fn collinear_ray_hits_near_end() {
        let seg = Segment2::new(P2::new(5.0, 0.0), P2::new(3.0, 0.0));
        let d = ray_segment(&P2::origin(), &V2::new(1.0, 0.0), &seg, 10.0).unwrap();
        assert!((d - 3.0).abs() < 1e-12);
    }

    #[test]
    fn box_and_segment() {
        let b = OrientedBox {
            pose: Pose2::new(0.0, 0.0, PI / 4.0),
            half_x_m: 1.0,
            half_y_m: 0.5,
        };
        // The box's tip along its diagonal x axis reaches (0.707, 0.707).
        let near = Segment2::new(P2::new(0.7, -5.0), P2::new(0.7, 5.0));
        let far = Segment2::new(P2::new(1.2, -5.0), P2::new(1.2, 5.0));
        assert!(b.intersects_segment(&near));
        assert!(!b.intersects_segment(&far));
    }

    #[test]
    fn polygon_inside_outside() {
        let sq = [
            P2::new(0.0, 0.0),
            P2::new(1.0, 0.0),
            P2::new(1.0, 1.0),
            P2::new(0.0, 1.0),
        ];
        assert!(polygon_contains(&sq, &P2::new(0.5, 0.5)));
        assert!(polygon_contains(&sq, &P2::new(1.0, 0.5)));
        assert!(!polygon_contains(&sq, &P2::new(1.5, 0.5)));
        assert!((polygon_area(&sq) - 1.0).abs() < 1e-12);
    }

    #[test]
    fn pose_round_trip() {
        let pose = Pose2::new(1.0, 2.0, 0.7);
        let p = P2::new(0.3, -0.4);
        let q = pose.inverse_transform_point(&pose.transform_point(&p));
        assert!((p - q).norm() < 1e-12);
    }
}
