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
    let mut segs = hit_segments(scan);
    estimate_ends(scan, &mut segs);
    segs
}

/// Groups a scan's hits into segments whose ends are the first and last hit of each run.
pub fn hit_segments(scan: &LidarScan) -> Vec<DetectedSegment> {
    let n = scan.hits.len();
    // Runs as (wall, first ray, last ray, count).
    let mut runs: Vec<(WallIndex, usize, usize, usize)> = Vec::with_capacity(32);
    for i in 0..n {
        let Some(h) = scan.hits[i] else { continue };
        match runs.last_mut() {
            Some(r) if r.0 == h.wall && r.2 + 1 == i => {
                r.2 = i;
                r.3 += 1;
            }
            _ => runs.push((h.wall, i, i, 1)),
        }
    }
    if runs.len() >= 2 {
        let (first, last) = (runs[0], runs[runs.len() - 1]);
        if first.0 == last.0 && first.1 == 0 && last.2 == n - 1 {
            runs.pop();
            runs[0] = (first.0, last.1, first.2, first.3 + last.3);
        }
    }
    let mut out = Vec::with_capacity(runs.len());
    for (wall, i, j, count) in runs {
        if let (Some(a), Some(b)) = (scan.point_in_robot(i), scan.point_in_robot(j)) {
            out.push(DetectedSegment {
                wall,
                first_ray: i,
                last_ray: j,
                a_in_robot: [a.x, a.y],
                b_in_robot: [b.x, b.y],
                rays: count,
            });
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
    /// Total least squares through the hits of rays `first..=last` (cyclic); `None` for a single
    /// hit, which has no direction.
    fn fit(scan: &LidarScan, first: usize, last: usize) -> Option<Self> {
        let n = scan.hits.len();
        let count = (last + n - first) % n + 1;
        if count < 2 {
            return None;
        }
        Self::through((0..count).filter_map(|k| scan.point_in_robot((first + k) % n)))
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
    let n = scan.hits.len();
    if n < 3 {
        return;
    }
    let origin = P2::new(scan.origin_in_robot[0], scan.origin_in_robot[1]);
    let lines: Vec<Option<Line>> = segs
        .iter()
        .map(|s| Line::fit(scan, s.first_ray, s.last_ray))
        .collect();
    let mut owner = vec![usize::MAX; n];
    for (k, s) in segs.iter().enumerate() {
        for r in 0..s.rays.min(n) {
            owner[(s.first_ray + r) % n] = k;
        }
    }
    let dir = |i: usize| {
        scan.dirs_in_robot.get(i).copied().unwrap_or_else(|| {
            let a = scan.angles_rad[i];
            V2::new(a.cos(), a.sin())
        })
    };
    let mut ends: Vec<([f64; 2], [f64; 2])> =
        segs.iter().map(|s| (s.a_in_robot, s.b_in_robot)).collect();
    for (k, s) in segs.iter().enumerate() {
        let Some(line) = lines[k] else { continue };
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
            let corner = match owner[beyond] {
                m if m != usize::MAX && m != k => lines[m].and_then(|other| line.meet(&other)),
                _ => None,
            }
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
                if after {
                    ends[k].1 = [p.x, p.y];
                } else {
                    ends[k].0 = [p.x, p.y];
                }
            }
        }
    }
    for (s, (a, b)) in segs.iter_mut().zip(ends) {
        s.a_in_robot = a;
        s.b_in_robot = b;
    }
}
