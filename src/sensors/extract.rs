//! Wall lines extracted from a scan's points alone, as a robot without a map must: no wall
//! identity, only ranges. Split-and-merge (iterative end-point fit), which Nguyen et al. (IROS
//! 2005; Autonomous Robots 23, 2007) found the best of six line extractors for indoor 2D scans in
//! speed and correctness, with a total-least-squares fit per line, as ROS's
//! `laser_line_extraction` does:
//!
//! 1. Rays with no return or a reading at the range limit are not points; neighbouring points
//!    farther apart than the gap limit ([`Extractor::gap_limit_m`]) are not neighbours. What is
//!    left falls into runs of neighbouring points, cyclically: a run may cross the scan's seam at
//!    0/360 degrees, and a run that goes all the way round (a closed room) is started again at one
//!    of its corners so that the wall across the seam stays whole.
//! 2. Each run is split at the point farthest from the chord between its ends, recursively, while
//!    some point lies farther than the split distance from the run's fitted line. The split point
//!    goes to the side whose line it is nearer.
//! 3. Neighbouring pieces are merged while the line fitted to both still holds every point within
//!    the split distance and fits them nearly as well as their own two lines (this rejoins walls
//!    that noise split). Points at the boundary of two pieces then go to the line they are nearer.
//! 4. Pieces of fewer than the minimum points are dropped. Each kept piece's line is fitted by
//!    least squares and its ends are its first and last points projected onto the line.
//! 5. As for `lidar` segments ([`super::estimate_ends`]), the ends then move into the gap to the
//!    next ray, where the wall most likely ends: to the corner where a neighbouring line meets
//!    this one, or else to the middle of the gap.

use super::LidarScan;
use super::line_extraction::Extractor;
use super::lines::Line;
use crate::geom::{P2, Segment2, V2};
use serde::Serialize;

/// A wall line found in a scan's points.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ExtractedLine {
    /// The ray of its first point (counter-clockwise order).
    pub first_ray: usize,
    /// The ray of its last point.
    pub last_ray: usize,
    /// Number of points it was fitted to.
    pub points: usize,
    /// First end (at the first ray's side), robot frame, metres.
    pub a_in_robot: [f64; 2],
    /// Second end (at the last ray's side), robot frame, metres.
    pub b_in_robot: [f64; 2],
}

impl ExtractedLine {
    /// The ends as a segment.
    pub fn segment(&self) -> Segment2 {
        Segment2::new(
            P2::new(self.a_in_robot[0], self.a_in_robot[1]),
            P2::new(self.b_in_robot[0], self.b_in_robot[1]),
        )
    }
}

/// A run's pieces as inclusive index ranges into the run's points, in order.
type Pieces = Vec<(usize, usize)>;

/// Extracts the wall lines of `scan` with the settings `ex`.
pub fn extract_lines(scan: &LidarScan, ex: &Extractor) -> Vec<ExtractedLine> {
    let n = scan.hits.len();
    if n < 3 {
        return Vec::new();
    }
    let points: Vec<Option<(P2, f64)>> = (0..n)
        .map(|i| {
            let h = scan.hits[i]?;
            // A reading at the limit is the scanner's "no return" (noise is clamped there), not a
            // wall: it would bend the line towards the range circle.
            let usable = h.distance_m.is_finite()
                && h.distance_m > 0.0
                && h.distance_m < ex.range_m * (1.0 - 1e-9);
            usable.then(|| scan.point_in_robot(i).map(|p| (p, h.distance_m)))?
        })
        .collect();
    let linked: Vec<bool> = (0..n)
        .map(|i| match (points[i], points[(i + 1) % n]) {
            (Some((p, r1)), Some((q, r2))) => (p - q).norm() <= ex.gap_limit_m(r1, r2),
            _ => false,
        })
        .collect();
    let mut found: Vec<Vec<usize>> = Vec::new();
    for (rays, cyclic) in runs(&points, &linked) {
        let pts: Vec<P2> = rays
            .iter()
            .filter_map(|&i| points[i].map(|p| p.0))
            .collect();
        let (rays, pts, pieces) = if cyclic {
            split_ring(rays, pts, ex)
        } else {
            let pieces = split_and_merge(&pts, ex);
            (rays, pts, pieces)
        };
        for (lo, hi) in pieces {
            if hi + 1 - lo >= ex.min_points && length(&pts[lo..=hi]) >= ex.min_length_m {
                found.push(rays[lo..=hi].to_vec());
            }
        }
    }
    let fits: Vec<(Line, P2, P2)> = found
        .iter()
        .filter_map(|rays| {
            let pts = rays.iter().filter_map(|&i| points[i].map(|p| p.0));
            let line = Line::through(pts)?;
            let first = points[rays[0]]?.0;
            let last = points[*rays.last()?]?.0;
            Some((line, line.project(&first), line.project(&last)))
        })
        .collect();
    if fits.len() != found.len() {
        // Unreachable for pieces of two or more distinct points; a degenerate piece (coincident
        // points) gives no line rather than a wrong one.
        return Vec::new();
    }
    let lines: Vec<ExtractedLine> = found
        .iter()
        .zip(&fits)
        .map(|(rays, (_, a, b))| ExtractedLine {
            first_ray: rays[0],
            last_ray: rays[rays.len() - 1],
            points: rays.len(),
            a_in_robot: [a.x, a.y],
            b_in_robot: [b.x, b.y],
        })
        .collect();
    let fitted: Vec<Line> = fits.iter().map(|f| f.0).collect();
    extend_ends(scan, &linked, lines, &fitted, ex.split_m)
}

/// The runs of neighbouring points, each as its rays in counter-clockwise order, and whether it
/// closes on itself (every point linked to the next, all the way round).
fn runs(points: &[Option<(P2, f64)>], linked: &[bool]) -> Vec<(Vec<usize>, bool)> {
    let n = points.len();
    let Some(brk) = linked.iter().position(|l| !l) else {
        return vec![((0..n).collect(), true)];
    };
    // Starting just after a break, no run is cut by the scan's seam.
    let mut out: Vec<(Vec<usize>, bool)> = Vec::new();
    let mut current: Vec<usize> = Vec::new();
    for k in 1..=n {
        let i = (brk + k) % n;
        if points[i].is_some() {
            current.push(i);
        }
        if !linked[i] && !current.is_empty() {
            out.push((std::mem::take(&mut current), false));
        }
    }
    out
}

/// Split-and-merge of a run that goes all the way round. Split first from an arbitrary start; if
/// the pieces at either side of the start are one line, start again at the end of the first
/// piece, a real split point, so that no line is cut at the start. Then the boundary at the start,
/// which the refinement of split points has not seen, is refined too.
fn split_ring(rays: Vec<usize>, pts: Vec<P2>, ex: &Extractor) -> (Vec<usize>, Vec<P2>, Pieces) {
    let len = pts.len();
    // First cut opposite the start, where the ring is farthest from it.
    let far = (0..len).max_by(|&i, &j| {
        (pts[i] - pts[0])
            .norm()
            .total_cmp(&(pts[j] - pts[0]).norm())
    });
    let pieces = split_and_merge_cut(&pts, ex, far);
    if pieces.len() < 2 {
        return (rays, pts, pieces);
    }
    let (first_hi, last_lo) = (pieces[0].1, pieces[pieces.len() - 1].0);
    let across: Vec<P2> = pts[last_lo..]
        .iter()
        .chain(&pts[..=first_hi])
        .copied()
        .collect();
    // The start cuts the run at an arbitrary point, not at a bend: one line holding both pieces
    // is enough to call them one wall.
    let (rays, pts, pieces) = if fits_within(across.iter().copied(), ex.split_m) {
        // Start again at the first bend, and cut first at the next one.
        let start = first_hi + 1;
        let next = (pieces.len() >= 3).then(|| pieces[1].1 + 1 - start);
        let (rays, pts) = (rotate(&rays, start), rotate(&pts, start));
        let pieces = split_and_merge_cut(&pts, ex, next.or(Some(len / 2)));
        (rays, pts, pieces)
    } else {
        (rays, pts, pieces)
    };
    if pieces.len() < 2 {
        return (rays, pts, pieces);
    }
    // Move the first piece to the end, so that its boundary with the last is inside the run.
    let shift = pieces[0].1 + 1;
    let (rays, pts) = (rotate(&rays, shift), rotate(&pts, shift));
    let mut moved: Pieces = pieces[1..]
        .iter()
        .map(|&(lo, hi)| (lo - shift, hi - shift))
        .collect();
    moved.push((len - shift, len - 1));
    refine(&pts, &mut moved, ex.split_m);
    let pieces = merge(&pts, moved, ex);
    (rays, pts, pieces)
}

/// `v` started at index `start`, cyclically.
fn rotate<T: Copy>(v: &[T], start: usize) -> Vec<T> {
    let len = v.len().max(1);
    (0..v.len()).map(|k| v[(start + k) % len]).collect()
}

/// The pieces of one run of points (step 2 and 3 of the module's method).
fn split_and_merge(pts: &[P2], ex: &Extractor) -> Pieces {
    split_and_merge_cut(pts, ex, None)
}

/// [`split_and_merge`], with the first split at `cut` (the first index of the right part) if
/// given: a run that goes all the way round has its ends next to each other, and their chord says
/// nothing about where it bends.
fn split_and_merge_cut(pts: &[P2], ex: &Extractor, cut: Option<usize>) -> Pieces {
    if pts.is_empty() {
        return Vec::new();
    }
    let mut pieces = Vec::new();
    // Depth first, left before right, so the pieces come out in order; a stack, not recursion,
    // so a long run cannot overflow it.
    let last = pts.len() - 1;
    let mut stack = match cut.filter(|&c| c > 0 && c <= last) {
        Some(c) => vec![(c, last), (0, c - 1)],
        None => vec![(0, last)],
    };
    while let Some((lo, hi)) = stack.pop() {
        match split_point(&pts[lo..=hi], ex) {
            Some(k) => {
                let k = lo + k;
                stack.push((k + 1, hi));
                stack.push((lo, k));
            }
            None => pieces.push((lo, hi)),
        }
    }
    let mut pieces = merge(pts, pieces, ex);
    refine(pts, &mut pieces, ex.split_m);
    // A piece that lost its boundary points to a neighbour may now be one line with the other.
    merge(pts, pieces, ex)
}

/// Where to split `pts` (the last index of the left part), or `None` when no point lies farther
/// than the split distance from the chord between the ends (iterative end-point fit), or when one
/// line holds them all within it and the split is not significant (see [`collinear`]).
fn split_point(pts: &[P2], ex: &Extractor) -> Option<usize> {
    let k = bend_point(pts, ex.split_m)?;
    if fits_within(pts.iter().copied(), ex.split_m)
        && significance(pts, (0, k), (k + 1, pts.len() - 1), ex) <= 4.0 * ex.merge_chi2
    {
        // A noisy end tilts the chord enough to split a straight wall now and then; the pieces of
        // such a split would be too short to merge again reliably.
        return None;
    }
    Some(k)
}

/// The point at which the chord says `pts` bend (the last index of the left part), if any point
/// lies farther than `split_m` from it.
fn bend_point(pts: &[P2], split_m: f64) -> Option<usize> {
    let last = pts.len().checked_sub(1)?;
    if pts.len() < 3 {
        return None;
    }
    // The point farthest from the chord is where the run bends most.
    let chord = Line::through([pts[0], pts[last]].into_iter())?;
    let far = |i: &usize| chord.distance(&pts[*i]);
    let k = (1..last).max_by(|i, j| far(i).total_cmp(&far(j)))?;
    if far(&k) <= split_m {
        return None;
    }
    // The bend point belongs to the side whose line it is nearer (a corner's nearest point lies
    // on one of the two walls). Next to an end, the end itself may be the point off the line (the
    // first point of the next wall): then it is peeled off alone.
    let fits = |p: &P2, part: &[P2]| {
        Line::through(part.iter().copied()).is_some_and(|l| l.distance(p) <= split_m)
    };
    if k < 2 {
        return Some(if fits(&pts[1], &pts[2..]) { 0 } else { 1 });
    }
    if last - k < 2 {
        let fits_left = fits(&pts[last - 1], &pts[..last - 1]);
        return Some(if fits_left { last - 1 } else { last - 2 });
    }
    let left = Line::through(pts[..k].iter().copied());
    let right = Line::through(pts[k + 1..].iter().copied());
    let (dl, dr) = (
        left.map_or(f64::INFINITY, |l| l.distance(&pts[k])),
        right.map_or(f64::INFINITY, |r| r.distance(&pts[k])),
    );
    Some(if dl <= dr { k } else { k - 1 })
}

/// Merges neighbouring pieces that are one wall (see [`collinear`]).
fn merge(pts: &[P2], pieces: Pieces, ex: &Extractor) -> Pieces {
    let mut out: Pieces = Vec::with_capacity(pieces.len());
    for (lo, hi) in pieces {
        match out.last_mut() {
            Some(prev) if collinear(pts, *prev, (lo, hi), ex) => prev.1 = hi,
            _ => out.push((lo, hi)),
        }
    }
    out
}

/// Whether the neighbouring pieces `a` and `b` of `pts` are one wall: one line holds all their
/// points within the split distance, and it fits them nearly as well as their own two lines do.
/// The second is a likelihood-ratio test: for one wall cut in two, the squared residuals grow by
/// a chi-square of two degrees of freedom times the range variance, so that the two short arms of
/// a corner, which one line may hold within the split distance, stay apart while a noisy wall cut
/// by a tilted chord is joined again.
fn collinear(pts: &[P2], a: (usize, usize), b: (usize, usize), ex: &Extractor) -> bool {
    let both = &pts[a.0..=b.1];
    if !fits_within(both.iter().copied(), ex.split_m) {
        return false;
    }
    significance(pts, a, b, ex) <= ex.merge_chi2
}

/// How much better two lines fit the neighbouring pieces `a` and `b` than one line does: the
/// growth of the squared residuals in range variances.
fn significance(pts: &[P2], a: (usize, usize), b: (usize, usize), ex: &Extractor) -> f64 {
    let extra = squared_residuals(&pts[a.0..=b.1])
        - squared_residuals(&pts[a.0..=a.1])
        - squared_residuals(&pts[b.0..=b.1]);
    extra / (ex.sigma_m * ex.sigma_m).max(1e-18)
}

/// The sum of squared distances of `pts` from their least-squares line (0 without a line).
fn squared_residuals(pts: &[P2]) -> f64 {
    Line::through(pts.iter().copied())
        .map_or(0.0, |l| pts.iter().map(|p| l.distance(p).powi(2)).sum())
}

/// Moves the points at the boundary of neighbouring pieces to the piece whose line they are
/// nearer: the split point is chosen on a chord, and near a corner a point of one wall can end up
/// on the other wall's piece, within its tolerance, cutting the corner off.
fn refine(pts: &[P2], pieces: &mut Pieces, split_m: f64) {
    absorb(pts, pieces, split_m);
    for k in 1..pieces.len() {
        let (a, b) = (pieces[k - 1], pieces[k]);
        if a.1 + 1 != b.0 {
            continue;
        }
        let (Some(la), Some(lb)) = (
            Line::through(pts[a.0..=a.1].iter().copied()),
            Line::through(pts[b.0..=b.1].iter().copied()),
        ) else {
            continue;
        };
        let mut cut = a.1;
        // Pieces keep at least two points each.
        while cut > a.0 + 1 && lb.distance(&pts[cut]) < la.distance(&pts[cut]) {
            cut -= 1;
        }
        while cut + 2 < b.1 && la.distance(&pts[cut + 1]) < lb.distance(&pts[cut + 1]) {
            cut += 1;
        }
        pieces[k - 1].1 = cut;
        pieces[k].0 = cut + 1;
    }
}

/// Gives the points of pieces too short to have a direction of their own (one or two points, as
/// the two points either side of a corner at coarse rays) to the neighbouring line they lie on,
/// within `split_m`; a piece left empty is removed.
fn absorb(pts: &[P2], pieces: &mut Pieces, split_m: f64) {
    let line = |p: (usize, usize)| {
        (p.1 > p.0 + 1)
            .then(|| Line::through(pts[p.0..=p.1].iter().copied()))
            .flatten()
    };
    let mut k = 0;
    while k < pieces.len() {
        let (lo, hi) = pieces[k];
        if hi > lo + 1 {
            k += 1;
            continue;
        }
        let prev = k
            .checked_sub(1)
            .filter(|&j| pieces[j].1 + 1 == lo)
            .and_then(|j| line(pieces[j]));
        let next = pieces
            .get(k + 1)
            .filter(|p| hi + 1 == p.0)
            .and_then(|&p| line(p));
        let near = |l: Option<Line>, p: &P2| l.map_or(f64::INFINITY, |l| l.distance(p));
        // Points go to the previous line from the front and to the next from the back, so every
        // piece stays a run of neighbours.
        let len = hi + 1 - lo;
        let mut front = 0;
        while front < len
            && near(prev, &pts[lo + front]) <= split_m
            && near(prev, &pts[lo + front]) <= near(next, &pts[lo + front])
        {
            front += 1;
        }
        let mut back = 0;
        while front + back < len && near(next, &pts[hi - back]) <= split_m {
            back += 1;
        }
        if front > 0 {
            pieces[k - 1].1 += front;
        }
        if back > 0 {
            pieces[k + 1].0 -= back;
        }
        if front + back == len {
            pieces.remove(k);
        } else {
            pieces[k] = (lo + front, hi - back);
            k += 1;
        }
    }
}

/// Whether the least-squares line of `pts` holds every one of them within `tol_m`.
fn fits_within<I: Iterator<Item = P2> + Clone>(pts: I, tol_m: f64) -> bool {
    match Line::through(pts.clone()) {
        Some(line) => pts.into_iter().all(|p| line.distance(&p) <= tol_m),
        None => true,
    }
}

/// Distance from the first point to the last.
fn length(pts: &[P2]) -> f64 {
    match (pts.first(), pts.last()) {
        (Some(a), Some(b)) => (b - a).norm(),
        _ => 0.0,
    }
}

/// Moves each line's ends into the gap beyond its outermost rays (step 5 of the module's method).
fn extend_ends(
    scan: &LidarScan,
    linked: &[bool],
    mut lines: Vec<ExtractedLine>,
    fitted: &[Line],
    split_m: f64,
) -> Vec<ExtractedLine> {
    let n = scan.hits.len();
    let origin = P2::new(scan.origin_in_robot[0], scan.origin_in_robot[1]);
    let mut owner = vec![usize::MAX; n];
    for (k, l) in lines.iter().enumerate() {
        for r in 0..l.points.min(n) {
            owner[(l.first_ray + r) % n] = k;
        }
    }
    let dir = |i: usize| {
        let i = i % n;
        scan.dirs_in_robot.get(i).copied().unwrap_or_else(|| {
            let a = scan.angles_rad[i];
            V2::new(a.cos(), a.sin())
        })
    };
    for (k, l) in lines.iter_mut().enumerate() {
        let line = fitted[k];
        for after in [true, false] {
            let (edge, beyond) = if after {
                (l.last_ray, (l.last_ray + 1) % n)
            } else {
                (l.first_ray, (l.first_ray + n - 1) % n)
            };
            let (from, to) = if after {
                (dir(edge), dir(beyond))
            } else {
                (dir(beyond), dir(edge))
            };
            // Two lines whose points are neighbours meet in a corner seen from inside, between
            // the two points. Noise can put the points nearest the corner on the wrong line, so
            // the corner may lie a few point spacings (plus the line tolerance) beyond them.
            let touching = if after { linked[edge] } else { linked[beyond] };
            let corner = match (
                owner[beyond],
                scan.point_in_robot(edge),
                scan.point_in_robot(beyond),
            ) {
                (m, Some(p), Some(q)) if m != usize::MAX && m != k && touching => {
                    let reach = 3.0 * (p - q).norm() + split_m;
                    line.meet(&fitted[m]).filter(|x| {
                        (x - origin).norm() <= scan.range_m
                            && (x - p).norm() <= reach
                            && (x - q).norm() <= reach
                    })
                }
                _ => None,
            };
            let estimate = corner.or_else(|| {
                let (p, t) = line.on_ray(&origin, &(from + to).try_normalize(1e-12)?)?;
                (t <= scan.range_m).then_some(p)
            });
            if let Some(p) = estimate {
                if after {
                    l.b_in_robot = [p.x, p.y];
                } else {
                    l.a_in_robot = [p.x, p.y];
                }
            }
        }
    }
    lines
}
