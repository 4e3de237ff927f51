//! Detected line segments: consecutive lidar hits on the same wall form one segment. This is what
//! a robot can know about walls from its scanner, at the scanner's angular resolution.

use super::LidarScan;
use crate::geom::P2;
use crate::world::WallIndex;
use serde::Serialize;

/// A wall piece seen by the lidar: the first and last hit of a run of consecutive rays on one wall.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct DetectedSegment {
    /// The wall the hits lie on.
    pub wall: WallIndex,
    /// First end (the run's first ray, counter-clockwise order), robot frame, metres.
    pub a_in_robot: [f64; 2],
    /// Second end (the run's last ray), robot frame, metres.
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

/// Groups a scan's hits into segments. Rays are taken counter-clockwise; a run that continues
/// across the scan's seam (last ray to first) is one segment, since the lidar covers 360 degrees.
pub fn detect_segments(scan: &LidarScan) -> Vec<DetectedSegment> {
    let n = scan.hits.len();
    // Runs as (wall, first ray, last ray, count).
    let mut runs: Vec<(WallIndex, usize, usize, usize)> = Vec::new();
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
    runs.into_iter()
        .filter_map(|(wall, i, j, count)| {
            let a = scan.point_in_robot(i)?;
            let b = scan.point_in_robot(j)?;
            Some(DetectedSegment {
                wall,
                a_in_robot: [a.x, a.y],
                b_in_robot: [b.x, b.y],
                rays: count,
            })
        })
        .collect()
}
