//! Detected line segments: consecutive lidar hits on the same wall form one segment, and its ends
//! are estimated from the gaps to the neighbouring rays. This is what a robot can know about
//! walls from its scanner, at the scanner's angular resolution.

use super::LidarScan;
use crate::geom::{P2, V2, cross};
use crate::world::WallIndex;
use serde::Serialize;

/// A wall piece seen by the lidar: a run of consecutive rays on one wall, from one end to the other
/// (the outermost hits, or where [`estimate_ends`] puts the ends).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct DetectedSegment {
    /// The wall the hits lie on.
    pub wall: WallIndex,
    /// The run's first ray (counter-clockwise order).
    pub first_ray: usize,
    /// The run's last ray.
    pub last_ray: usize,
    /// First end (at the run's first ray, counter-clockwise order), robot frame, metres.
    pub a_in_robot: [f64; 2],
    /// Second end (at the run's last ray), robot frame, metres.
    pub b_in_robot: [f64; 2],
    /// Number of rays in the run (1 gives a point segment).
    pub rays: usize,
}

impl DetectedSegment {
    /// The ends as points.
    pub fn ends(&self) -> (P2, P2) {
        (
            P2::new(self.a_in_robot[0], self.a_in_robot[1]),
            P2::new(self.b_in_robot[0], self.b_in_robot[1]),
        )
    }
}

/// Groups a scan's hits into segments and estimates where each wall piece really ends (see
/// [`estimate_ends`]). Rays are taken counter-clockwise; a run that continues across the scan's
/// seam (last ray to first) is one segment, since the lidar covers 360 degrees.
pub fn detect_segments(scan: &LidarScan) -> Vec<DetectedSegment> {
    let points = scan_points(scan);
    let mut segs = runs(scan, &points);
    ends_in_gaps(scan, &points, &mut segs);
    segs
}

/// Groups a scan's hits into segments whose ends are the first and last hit of each run.
pub fn hit_segments(scan: &LidarScan) -> Vec<DetectedSegment> {
    runs(scan, &scan_points(scan))
}

/// The hit point of every ray in the robot frame ([`LidarScan::point_in_robot`]), computed once
/// per scan for the runs, the fits and the ends.
fn scan_points(scan: &LidarScan) -> Vec<Option<P2>> {
    if scan.dirs_in_robot.len() != scan.hits.len() {
        return (0..scan.hits.len())
            .map(|i| scan.point_in_robot(i))
            .collect();
    }
    let [ox, oy] = scan.origin_in_robot;
    // The arithmetic of `point_in_robot`, without its lookups per ray.
    scan.hits
        .iter()
        .zip(scan.dirs_in_robot.iter())
        .map(|(h, u)| h.map(|h| P2::new(ox + h.distance_m * u.x, oy + h.distance_m * u.y)))
        .collect()
}

/// The runs of consecutive rays on one wall, in ray order; a run across the seam is one.
fn runs(scan: &LidarScan, points: &[Option<P2>]) -> Vec<DetectedSegment> {
    let n = scan.hits.len();
    let mut out: Vec<DetectedSegment> = Vec::with_capacity(32);
    for (i, (hit, p)) in scan.hits.iter().zip(points).enumerate() {
        let (Some(h), Some(p)) = (hit, p) else {
            continue;
        };
        match out.last_mut() {
            Some(r) if r.wall == h.wall && r.last_ray + 1 == i => {
                r.last_ray = i;
                r.b_in_robot = [p.x, p.y];
                r.rays += 1;
            }
            _ => out.push(DetectedSegment {
                wall: h.wall,
                first_ray: i,
                last_ray: i,
                a_in_robot: [p.x, p.y],
                b_in_robot: [p.x, p.y],
                rays: 1,
            }),
        }
    }
    if out.len() >= 2 {
        let (first, last) = (out[0], out[out.len() - 1]);
        if first.wall == last.wall && first.first_ray == 0 && last.last_ray == n - 1 {
            out.pop();
            out[0] = DetectedSegment {
                first_ray: last.first_ray,
                a_in_robot: last.a_in_robot,
                rays: first.rays + last.rays,
                ..first
            };
        }
    }
    out
}

/// A wall line fitted to points: a point on it and its unit direction.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Line {
    pub(crate) point: P2,
    pub(crate) dir: V2,
}

impl Line {
    /// Total least squares through the points of rays `first..=last` (cyclic); `None` for a
    /// single hit, which has no direction.
    fn fit(points: &[Option<P2>], first: usize, last: usize) -> Option<Self> {
        let n = points.len();
        let count = (last + n - first) % n + 1;
        if count < 2 {
            return None;
        }
        // The run in ray order: to the end of the scan, then on from its start across the seam.
        let head = &points[first..(first + count).min(n)];
        let tail = &points[..(first + count).saturating_sub(n)];
        Self::through(head.iter().chain(tail).filter_map(|p| *p))
    }

    /// Total least squares through `points` (the line that minimises the sum of squared
    /// perpendicular distances); `None` for fewer than two distinct points.
    pub(crate) fn through<I: Iterator<Item = P2> + Clone>(points: I) -> Option<Self> {
        // Two passes over the points (a point costs two multiply-adds): the centroid, then the
        // scatter about it.
        let (mut sx, mut sy, mut m) = (0.0, 0.0, 0.0);
        for p in points.clone() {
            sx += p.x;
            sy += p.y;
            m += 1.0;
        }
        if m < 2.0 {
            return None;
        }
        let c = P2::new(sx / m, sy / m);
        let (mut xx, mut xy, mut yy) = (0.0, 0.0, 0.0);
        for p in points {
            let (dx, dy) = (p.x - c.x, p.y - c.y);
            xx += dx * dx;
            xy += dx * dy;
            yy += dy * dy;
        }
        if xx + yy < 1e-24 {
            return None;
        }
        // Principal axis of the scatter: the angle that maximises the variance along it.
        let angle = 0.5 * (2.0 * xy).atan2(xx - yy);
        Some(Self {
            point: c,
            dir: V2::new(angle.cos(), angle.sin()),
        })
    }

    /// Perpendicular distance of `p` from the line.
    pub(crate) fn distance(&self, p: &P2) -> f64 {
        cross(&self.dir, &(p - self.point)).abs()
    }

    /// The foot of the perpendicular from `p` on the line.
    pub(crate) fn project(&self, p: &P2) -> P2 {
        self.point + self.dir * self.dir.dot(&(p - self.point))
    }

    /// The point of the line on the ray from `origin` along the unit vector `u`, and its distance.
    pub(crate) fn on_ray(&self, origin: &P2, u: &V2) -> Option<(P2, f64)> {
        let den = cross(u, &self.dir);
        if den.abs() < 1e-12 {
            return None;
        }
        let t = cross(&(self.point - origin), &self.dir) / den;
        (t > 0.0).then(|| (origin + u * t, t))
    }

    /// Where two lines cross, unless they are (nearly) parallel.
    pub(crate) fn meet(&self, other: &Line) -> Option<P2> {
        let den = cross(&self.dir, &other.dir);
        if den.abs() < 1e-9 {
            return None;
        }
        let s = cross(&(other.point - self.point), &other.dir) / den;
        Some(self.point + self.dir * s)
    }
}

/// The run that ray `beyond`, next to run `k`'s end (`after`: its last ray), belongs to. The runs
/// cover every hit in ray order, so that hit, if any, is the end of the neighbouring run.
fn neighbour(segs: &[DetectedSegment], k: usize, after: bool, beyond: usize) -> Option<usize> {
    let count = segs.len();
    let m = if after {
        (k + 1) % count
    } else {
        (k + count - 1) % count
    };
    let s = &segs[m];
    let end = if after { s.first_ray } else { s.last_ray };
    (m != k && end == beyond).then_some(m)
}

/// Whether the direction `v` lies in the counter-clockwise sweep from the unit vector `from` to
/// `to`, a gap between neighbouring rays (less than half a turn).
fn in_sweep(v: &V2, from: &V2, to: &V2) -> bool {
    let tol = 1e-12 * v.norm();
    cross(from, v) >= -tol && cross(v, to) >= -tol
}

/// Moves each segment's ends from its outermost hits to where the wall piece most likely ends.
///
/// A run's last hit is not the end of what the lidar saw: the wall goes on for some part of the
/// gap to the next ray, which sees something else. At 72 rays the gap is 5 degrees, 17 cm at
/// 2 m, enough to change which RLPR regions a wall spans (lidar and exact bits differed at 28 %
/// of random office poses). Within the gap:
///
/// - if the next ray's wall line crosses this one's inside the gap, the two walls meet there (a
///   corner seen from inside): both ends go to the crossing, where the true corner is;
/// - otherwise the wall ends at an unknown angle in the gap (it is occluded, turns away or leaves
///   the range): the end goes to the middle of the gap, within range, which halves the error
///   on average.
///
/// A single-hit run has no direction and keeps its point.
pub fn estimate_ends(scan: &LidarScan, segs: &mut [DetectedSegment]) {
    ends_in_gaps(scan, &scan_points(scan), segs);
}

/// [`estimate_ends`] for segments that are the runs of the scan, in ray order, with the scan's
/// points.
fn ends_in_gaps(scan: &LidarScan, points: &[Option<P2>], segs: &mut [DetectedSegment]) {
    let n = scan.hits.len();
    if n < 3 {
        return;
    }
    let origin = P2::new(scan.origin_in_robot[0], scan.origin_in_robot[1]);
    let lines: Vec<Option<Line>> = segs
        .iter()
        .map(|s| Line::fit(points, s.first_ray, s.last_ray))
        .collect();
    let count = segs.len();
    let dir = |i: usize| {
        scan.dirs_in_robot.get(i).copied().unwrap_or_else(|| {
            let a = scan.angles_rad[i];
            V2::new(a.cos(), a.sin())
        })
    };
    for k in 0..count {
        let Some(line) = lines[k] else { continue };
        let s = segs[k];
        if s.rays >= n {
            continue;
        }
        // The gap after the last ray (end b), then the gap before the first ray (end a).
        for after in [true, false] {
            let (edge, beyond) = if after {
                (s.last_ray, (s.last_ray + 1) % n)
            } else {
                (s.first_ray, (s.first_ray + n - 1) % n)
            };
            let (from, to) = if after {
                (dir(edge), dir(beyond))
            } else {
                (dir(beyond), dir(edge))
            };
            let corner = neighbour(segs, k, after, beyond)
                .and_then(|m| lines[m])
                .and_then(|other| line.meet(&other))
                .filter(|x| {
                    let v = x - origin;
                    v.norm() <= scan.range_m && in_sweep(&v, &from, &to)
                });
            // The middle of the gap: the bisector of its two rays.
            let estimate = corner.or_else(|| {
                let (p, t) = line.on_ray(&origin, &(from + to).try_normalize(1e-12)?)?;
                (t <= scan.range_m).then_some(p)
            });
            if let Some(p) = estimate {
                // Only the run bounds of the other segments are read, never their ends.
                if after {
                    segs[k].b_in_robot = [p.x, p.y];
                } else {
                    segs[k].a_in_robot = [p.x, p.y];
                }
            }
        }
    }
}
