//! The scan's line fitting (split-and-merge, [`super::extract`]) applied to an ordered polyline of
//! points that is not a scan: the traced boundary of a map's free space, open or closed. The same
//! split, merge and refinement code serves both, so a boundary is cut into walls exactly as a scan
//! of it would be cut into lines.

use super::extract::split_ring;
use super::line_extraction::Extractor;
use super::lines::Line;
use super::split_merge::{Run, split_and_merge};
use crate::geom::P2;

/// How close a polyline's points must lie to their fitted lines.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PolylineFit {
    /// A piece is split while one of its points lies farther than this from its line, metres
    /// (the scan extractor's split distance).
    pub tolerance_m: f64,
    /// The points' scatter about the true line, metres (the scan extractor's range sigma): the
    /// merge test's unit.
    pub sigma_m: f64,
    /// The merge test's bound on the growth of squared residuals, in variances (the scan
    /// extractor's `merge_chi2`).
    pub merge_chi2: f64,
}

/// One straight piece of a polyline.
#[derive(Debug, Clone, Copy)]
pub struct Piece {
    /// Index of its first point in the polyline.
    pub first: usize,
    /// Index of its last point; for a closed polyline a piece may run across the end, and then
    /// `last < first`.
    pub last: usize,
    /// Its total-least-squares line: a point on it.
    pub point: P2,
    /// Its unit direction, from the first point's end towards the last's.
    pub dir: crate::geom::V2,
}

impl Piece {
    fn new(first: usize, last: usize, line: Line, from: &P2, to: &P2) -> Self {
        let dir = if line.dir.dot(&(to - from)) < 0.0 {
            -line.dir
        } else {
            line.dir
        };
        Self {
            first,
            last,
            point: line.point,
            dir,
        }
    }
}

impl PolylineFit {
    fn extractor(&self) -> Extractor {
        Extractor {
            min_points: 2,
            min_length_m: 0.0,
            split_m: self.tolerance_m,
            merge_chi2: self.merge_chi2,
            max_gap_m: f64::INFINITY,
            breakpoint_per_m: None,
            sigma_m: self.sigma_m,
            range_m: f64::INFINITY,
        }
    }
}

/// The straight pieces of the polyline `points`, in order. A closed polyline (`closed`: its last
/// point is the neighbour of its first) is cut as the scan extractor cuts a run that goes all the
/// way round, so that no piece is cut at the arbitrary first point. Pieces of one point (which have
/// no line) are left out; a polyline of fewer than two distinct points has none.
pub fn fit_polyline(points: &[P2], closed: bool, fit: &PolylineFit) -> Vec<Piece> {
    let ex = fit.extractor();
    let n = points.len();
    if n < 2 {
        return Vec::new();
    }
    // Point `i` of `pts` is point `(first + i) % n` of the polyline.
    let (first, pts, pieces) = if closed && n >= 3 {
        split_ring(points.to_vec(), &ex)
    } else {
        let pieces = split_and_merge(&Run::new(points), &ex);
        (0, points.to_vec(), pieces)
    };
    let run = Run::new(&pts);
    let order = |i: usize| (first + i) % n;
    pieces
        .iter()
        .filter_map(|&(lo, hi)| {
            let line = run.line(lo, hi)?;
            Some(Piece::new(order(lo), order(hi), line, &pts[lo], &pts[hi]))
        })
        .collect()
}
