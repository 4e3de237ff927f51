//! Exact ray casting against fixed line segments: one ray at a time, or a fan of evenly spaced
//! rays from one origin (a lidar scan) at once.
//!
//! Casting ray by ray tests every segment against every ray (72 rays x 22 walls in the office). A
//! segment can only be hit by the rays inside the angle it subtends from the origin, and for
//! evenly spaced rays those are a run of indices computed from two `atan2`s. Each segment is
//! tested against that run, widened by one ray on each side so that rounding in the angles can
//! never drop a ray, with the same exact test and the same tie rule as
//! [`SegmentCaster::cast_ray`]: the answers are bit for bit those of casting each ray alone (a test
//! checks it over random poses).

use super::{P2, RaysToSegment, Segment2, V2, ray_segment};
use std::f64::consts::TAU;

/// The first segment a ray meets.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RayHit {
    /// Distance from the ray's origin, metres.
    pub distance_m: f64,
    /// The segment that was hit, by index: a world's wall index for a caster built from its walls.
    pub wall: usize,
}

/// Rays evenly around the full circle: ray `i` of `n` points at angle `first_rad + i * TAU / n`,
/// along `dirs[i]` (the caller's unit vectors for exactly those angles, so that both ways of
/// casting use the same directions).
#[derive(Debug, Clone, Copy)]
pub struct Fan<'a> {
    /// Direction of ray 0, radians (world frame).
    pub first_rad: f64,
    /// Unit direction of each ray.
    pub dirs: &'a [V2],
}

/// Fixed segments (a world's walls) that rays are cast against by exact f64 geometry.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct SegmentCaster {
    segments: Vec<Segment2>,
}

impl SegmentCaster {
    /// A caster over `segments`; hits name them by their position in this order.
    pub fn new(segments: impl IntoIterator<Item = Segment2>) -> Self {
        Self {
            segments: segments.into_iter().collect(),
        }
    }

    /// The segments, in hit-index order.
    pub fn segments(&self) -> &[Segment2] {
        &self.segments
    }

    /// The first segment on a ray from `origin` along unit vector `dir` within `max_range_m`, by
    /// exact geometry over every segment. On a tie (a ray through a corner) the lower index wins,
    /// so the answer does not depend on floating-point accidents of iteration order.
    pub fn cast_ray(&self, origin: &P2, dir: &V2, max_range_m: f64) -> Option<RayHit> {
        let mut best: Option<RayHit> = None;
        for (i, seg) in self.segments.iter().enumerate() {
            if let Some(d) = ray_segment(origin, dir, seg, max_range_m)
                && best.is_none_or(|b| d < b.distance_m - 1e-12)
            {
                best = Some(RayHit {
                    distance_m: d,
                    wall: i,
                });
            }
        }
        best
    }

    /// The first segment on every ray of `fan` within `max_range_m`, into `out` (resized to the
    /// number of rays). Same answers as [`SegmentCaster::cast_ray`] per ray.
    pub fn cast_fan(
        &self,
        origin: &P2,
        fan: &Fan<'_>,
        max_range_m: f64,
        out: &mut Vec<Option<RayHit>>,
    ) {
        let n = fan.dirs.len();
        out.clear();
        out.resize(n, None);
        if n == 0 {
            return;
        }
        let step_rad = TAU / n as f64;
        for (wall, seg) in self.segments.iter().enumerate() {
            // Nothing beyond range can be hit: every hit is at least this far.
            let near = seg.distance_to_point(origin);
            if near > max_range_m {
                continue;
            }
            let rays = RaysToSegment::new(origin, seg, max_range_m);
            let mut test = |i: usize| {
                if let Some(d) = rays.hit(&fan.dirs[i])
                    && out[i].is_none_or(|b| d < b.distance_m - 1e-12)
                {
                    out[i] = Some(RayHit {
                        distance_m: d,
                        wall,
                    });
                }
            };
            match index_run(origin, seg.a, seg.b, fan.first_rad, step_rad, near) {
                // Each ray at most once, even when the widened run covers the whole circle:
                // lo >= -1 and hi < lo + n, so the run is at most two ranges of indices.
                Some((lo, hi)) if hi - lo + 1 < n as i64 => {
                    let n = n as i64;
                    let (lo, hi) = if lo < 0 { (lo + n, hi + n) } else { (lo, hi) };
                    // Exclusive ranges: an inclusive one is slower to iterate.
                    for i in lo as usize..(hi.min(n - 1) + 1) as usize {
                        test(i);
                    }
                    for i in 0..(hi - n + 1).max(0) as usize {
                        test(i);
                    }
                }
                _ => {
                    for i in 0..n {
                        test(i);
                    }
                }
            }
        }
    }
}

/// The run of ray indices (unwrapped: taken modulo the ray count) whose angles lie in the angle
/// the segment subtends from `origin`, widened by one ray each side; `None` when the origin is
/// (nearly) on the segment, where the angles are ill-conditioned: test every ray.
fn index_run(
    origin: &P2,
    a: P2,
    b: P2,
    first_rad: f64,
    step_rad: f64,
    near_m: f64,
) -> Option<(i64, i64)> {
    let (va, vb) = (a - origin, b - origin);
    if near_m < 1e-9 {
        return None;
    }
    let ta = va.y.atan2(va.x);
    let tb = vb.y.atan2(vb.x);
    // The segment subtends less than half a turn from a point off it; the short way round
    // from a to b is signed by the cross product.
    let mut span = super::wrap_angle(tb - ta);
    let start = if span >= 0.0 { ta } else { tb };
    span = span.abs();
    if span.is_nan() || span >= std::f64::consts::PI - 1e-9 {
        return None;
    }
    let rel = (start - first_rad).rem_euclid(TAU);
    let lo = (rel / step_rad).floor() as i64 - 1;
    let hi = ((rel + span) / step_rad).ceil() as i64 + 1;
    Some((lo, hi))
}

/// Unit vectors of `n` rays evenly over the circle from `first_rad`, as [`Fan`] wants them.
pub fn circle_dirs(first_rad: f64, n: usize) -> Vec<V2> {
    let step = TAU / n as f64;
    (0..n)
        .map(|i| {
            let a = first_rad + step * i as f64;
            V2::new(a.cos(), a.sin())
        })
        .collect()
}
