//! Exact ray casting against fixed line segments: one ray at a time, or a fan of evenly spaced
//! rays from one origin (a lidar scan) at once.
//!
//! Casting ray by ray tests every segment against every ray (72 rays x 22 walls in the office). A
//! segment can only be hit by the rays inside the angle it subtends from the origin, and for
//! evenly spaced rays those are a run of indices computed from two `atan2`s. Each segment is
//! tested against that run, widened by a bound on the rounding of the angles and on the hit
//! test's tolerance (or by a whole ray where that bound is not small), so that no ray it can hit
//! is dropped, with the same exact test and the same tie rule as
//! [`SegmentCaster::cast_ray`]: the answers are bit for bit those of casting each ray alone (a test
//! checks it over random poses).

use super::{EPS_M, P2, RaysToSegment, Segment2, V2, ray_segment};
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
    /// Each segment's length, metres: the fan's margins need it for every wall of every scan.
    lengths_m: Vec<f64>,
}

impl SegmentCaster {
    /// A caster over `segments`; hits name them by their position in this order.
    pub fn new(segments: impl IntoIterator<Item = Segment2>) -> Self {
        let segments: Vec<Segment2> = segments.into_iter().collect();
        Self {
            lengths_m: segments.iter().map(|s| (s.b - s.a).norm()).collect(),
            segments,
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
        let angles = RunAngles::for_fan(fan.first_rad, step_rad);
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
            match index_run(origin, seg, self.lengths_m[wall], &angles, near) {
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

/// How [`index_run`] finds the angles of a segment's ends for one fan. Only which rays are tested
/// depends on them, never a hit: every ray the segment can reach must lie in the run, which is
/// widened by one ray each side, so angles off by less than a ray's spacing give the same answers.
struct RunAngles {
    /// The fan's first ray direction in [0, 2 pi).
    first_rad: f64,
    step_rad: f64,
    /// Whether [`fast_atan2`] is far more accurate than the ray spacing (every fan of fewer than
    /// about 3,000 rays); else `f64::atan2`.
    fast: bool,
    /// How close to half a turn a segment may subtend before every ray is tested instead: the
    /// short way round from one end to the other must be told from the long way.
    max_span_rad: f64,
}

impl RunAngles {
    fn for_fan(first_rad: f64, step_rad: f64) -> Self {
        let fast = step_rad > 1e3 * FAST_ATAN2_MAX_ERR_RAD;
        Self {
            first_rad: first_rad.rem_euclid(TAU),
            step_rad,
            fast,
            max_span_rad: if fast {
                std::f64::consts::PI - 10.0 * FAST_ATAN2_MAX_ERR_RAD
            } else {
                std::f64::consts::PI - 1e-9
            },
        }
    }

    fn angle(&self, v: V2) -> f64 {
        if self.fast {
            fast_atan2(v.y, v.x)
        } else {
            v.y.atan2(v.x)
        }
    }
}

/// The run of ray indices (unwrapped: taken modulo the ray count) whose angles lie in the angle
/// the segment subtends from `origin` (of length `len_m`), widened by [`tight_margin_rad`] or else
/// by one ray each side; `None` when the origin is
/// (nearly) on the segment or on its line, where the angles are ill-conditioned: test every ray.
fn index_run(
    origin: &P2,
    seg: &Segment2,
    len_m: f64,
    angles: &RunAngles,
    near_m: f64,
) -> Option<(i64, i64)> {
    let (va, vb) = (seg.a - origin, seg.b - origin);
    if near_m < 1e-9 {
        return None;
    }
    let ta = angles.angle(va);
    let tb = angles.angle(vb);
    // The segment subtends less than half a turn from a point off it; the short way round
    // from a to b is signed by the cross product. Both angles lie in [-pi, pi].
    let mut span = tb - ta;
    if span > std::f64::consts::PI {
        span -= TAU;
    } else if span <= -std::f64::consts::PI {
        span += TAU;
    }
    let start = if span >= 0.0 { ta } else { tb };
    span = span.abs();
    if span.is_nan() || span >= angles.max_span_rad {
        return None;
    }
    let mut rel = start - angles.first_rad;
    while rel < 0.0 {
        rel += TAU;
    }
    let margin = tight_margin_rad(len_m, angles, near_m);
    let (lo, hi) = match margin {
        Some(m) => (
            ((rel - m) / angles.step_rad).ceil() as i64,
            ((rel + span + m) / angles.step_rad).floor() as i64,
        ),
        None => (
            (rel / angles.step_rad).floor() as i64 - 1,
            ((rel + span) / angles.step_rad).ceil() as i64 + 1,
        ),
    };
    Some((lo, hi))
}

/// How far beyond the angle a segment subtends a ray may still be reported to hit it, when that
/// is far below the ray spacing: the run then holds only the rays inside the angle widened by it,
/// about one ray fewer at each end than widening by a whole ray (2 % of a color-RLPR training
/// action's instructions). The hit test lets a ray touch the segment up to EPS_M of its length beyond each end,
/// which from `near_m` away is at most `2 EPS_M len_m / near_m` radians; [`fast_atan2`] is off by at
/// most [`FAST_ATAN2_MAX_ERR_RAD`] per end; and from at least a millimetre away, a ray that can
/// reach the segment within range crosses its line at an angle whose rounding is far below 1e-9.
/// Nearer, or with a margin not far below the spacing, `None`: widen by a whole ray.
fn tight_margin_rad(len_m: f64, angles: &RunAngles, near_m: f64) -> Option<f64> {
    if !angles.fast || near_m < 1e-3 {
        return None;
    }
    let m = 1e-5 + 2.0 * EPS_M * len_m / near_m;
    (m < 0.25 * angles.step_rad).then_some(m)
}

/// The most [`fast_atan2`] is off, radians (measured over a fine grid by a test: 1.7e-6).
const FAST_ATAN2_MAX_ERR_RAD: f64 = 2e-6;

/// `y.atan2(x)` to within [`FAST_ATAN2_MAX_ERR_RAD`], in [-pi, pi]: a minimax polynomial for the
/// arctangent on [0, 1] and the octant's symmetries. A lidar fan needs two per wall, and the
/// library's exact `atan2` cost more than all the ray tests of a wall.
fn fast_atan2(y: f64, x: f64) -> f64 {
    use std::f64::consts::{FRAC_PI_2, PI};
    let (ax, ay) = (x.abs(), y.abs());
    let (lo, hi) = if ax < ay { (ax, ay) } else { (ay, ax) };
    if hi == 0.0 {
        return 0.0;
    }
    let t = lo / hi;
    let s = t * t;
    let mut r = t
        * (0.999_977_218_992_832_2
            + s * (-0.332_622_825_208_236_7
                + s * (0.193_540_357_137_578_7
                    + s * (-0.116_426_430_637_326_34
                        + s * (0.052_647_292_591_471_676 + s * -0.011_719_111_687_925_629)))));
    if ay > ax {
        r = FRAC_PI_2 - r;
    }
    if x < 0.0 {
        r = PI - r;
    }
    if y < 0.0 { -r } else { r }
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

#[cfg(test)]
mod tests {
    use super::*;

    /// The bound the fan relies on, over a grid of every direction far finer than its error.
    #[test]
    fn fast_atan2_is_within_its_bound() {
        let mut worst: f64 = 0.0;
        let n = 2_000_000;
        for i in 0..n {
            let a = -std::f64::consts::PI + TAU * (f64::from(i) + 0.5) / f64::from(n);
            for r in [1e-3, 1.0, 37.0] {
                let (y, x) = (r * a.sin(), r * a.cos());
                let d = crate::geom::wrap_angle(fast_atan2(y, x) - y.atan2(x)).abs();
                worst = worst.max(d);
            }
        }
        assert!(worst < FAST_ATAN2_MAX_ERR_RAD, "{worst}");
        assert_eq!(fast_atan2(0.0, 0.0), 0.0);
        assert!((fast_atan2(0.0, -1.0) - std::f64::consts::PI).abs() < 1e-15);
        assert!((fast_atan2(-1.0, 0.0) + std::f64::consts::FRAC_PI_2).abs() < 1e-5);
    }
}
