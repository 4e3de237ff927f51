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
//!    that point lies farther than the split distance from the chord, unless the run's fitted line
//!    holds every point within the split distance and two lines would not fit significantly
//!    better (a noisy end tilts the chord of a straight wall). The split point goes to the side
//!    whose line it is nearer.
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
use super::split_merge::{
    Pieces, Run, length, merge, refine, split_and_merge_cut, split_and_merge_into,
};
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

/// What one extraction fills and the next reuses: extraction runs at every basic action, and
/// its many small vectors, allocated afresh, cost more than the fits.
#[derive(Default)]
struct Scratch {
    /// Each ray's point (the origin where it has none) and range (NaN where it has none).
    xy: Vec<P2>,
    range: Vec<f64>,
    /// Whether ray `i`'s point is the neighbour of ray `i + 1`'s.
    linked: Vec<bool>,
    /// The runs of neighbouring points: first ray, number of points (a run's rays follow each
    /// other, cyclically), and whether it is a ring.
    runs: Vec<(usize, usize, bool)>,
    /// The points of a run across the scan's seam, in ray order.
    pts: Vec<P2>,
    /// The current run's moment sums.
    sums: Vec<[f64; 5]>,
    /// The line fitted to each extracted line, and the line owning each ray.
    fitted: Vec<Line>,
    owner: Vec<usize>,
    /// The current run's pieces, and the pieces still to be split.
    pieces: Pieces,
    stack: Vec<(usize, usize)>,
}

thread_local! {
    static SCRATCH: std::cell::RefCell<Scratch> = std::cell::RefCell::new(Scratch::default());
}

/// Extracts the wall lines of `scan` with the settings `ex`.
pub fn extract_lines(scan: &LidarScan, ex: &Extractor) -> Vec<ExtractedLine> {
    let mut lines = Vec::new();
    extract_lines_into(scan, ex, &mut lines);
    lines
}

/// [`extract_lines`] into `lines` (cleared first).
pub fn extract_lines_into(scan: &LidarScan, ex: &Extractor, lines: &mut Vec<ExtractedLine>) {
    lines.clear();
    SCRATCH.with(|s| match s.try_borrow_mut() {
        Ok(mut s) => extract_with(scan, ex, &mut s, lines),
        // Only a re-entrant call (none today) would find the buffers taken.
        Err(_) => extract_with(scan, ex, &mut Scratch::default(), lines),
    });
}

fn extract_with(scan: &LidarScan, ex: &Extractor, s: &mut Scratch, lines: &mut Vec<ExtractedLine>) {
    let n = scan.hits.len();
    if n < 3 {
        return;
    }
    // A reading at the limit is the scanner's "no return" (noise is clamped there), not a
    // wall: it would bend the line towards the range circle.
    let limit_m = ex.range_m * (1.0 - 1e-9);
    fill_points(scan, limit_m, &mut s.xy, &mut s.range);
    let (xy, range) = (&s.xy, &s.range);
    // A ray without a point has a NaN range, which fails every comparison.
    let link = |p: &P2, q: &P2, r1: f64, r2: f64| {
        r1 > 0.0 && r2 > 0.0 && (p - q).norm() <= ex.gap_limit_m(r1, r2)
    };
    s.linked.clear();
    s.linked.extend(
        xy.windows(2)
            .zip(range.windows(2))
            .map(|(p, r)| link(&p[0], &p[1], r[0], r[1])),
    );
    s.linked
        .push(link(&xy[n - 1], &xy[0], range[n - 1], range[0]));
    runs(&s.range, &s.linked, &mut s.runs);
    s.fitted.clear();
    for r in 0..s.runs.len() {
        let (first, count, cyclic) = s.runs[r];
        if cyclic {
            let (offset, pts, pieces) = split_ring(s.xy.clone(), ex);
            let run = Run::new(&pts);
            keep_lines(&run, offset, n, &pieces, ex, lines, &mut s.fitted);
            continue;
        }
        let pts = if first + count <= n {
            &s.xy[first..first + count]
        } else {
            s.pts.clear();
            s.pts.extend_from_slice(&s.xy[first..]);
            s.pts.extend_from_slice(&s.xy[..first + count - n]);
            &s.pts[..]
        };
        let run = Run::reusing(pts, std::mem::take(&mut s.sums));
        split_and_merge_into(&run, ex, None, &mut s.stack, &mut s.pieces);
        keep_lines(&run, first, n, &s.pieces, ex, lines, &mut s.fitted);
        s.sums = run.into_sums();
    }
    extend_ends(scan, &s.linked, lines, &s.fitted, ex.split_m, &mut s.owner);
}

/// Adds the pieces of a run that are long enough, with their fitted lines; the run's points are
/// those of rays `first`, `first + 1`, ... (of `n`, cyclically).
fn keep_lines(
    run: &Run,
    first: usize,
    n: usize,
    pieces: &Pieces,
    ex: &Extractor,
    lines: &mut Vec<ExtractedLine>,
    fitted: &mut Vec<Line>,
) {
    let pts = run.pts;
    let ray = |i: usize| (first + i) % n;
    for &(lo, hi) in pieces {
        if hi + 1 - lo < ex.min_points || length(&pts[lo..=hi]) < ex.min_length_m {
            continue;
        }
        // Two or more distinct points always have a line; coincident ones give none rather than
        // a wrong one.
        let Some(line) = run.line(lo, hi) else {
            continue;
        };
        let (a, b) = (line.project(&pts[lo]), line.project(&pts[hi]));
        lines.push(ExtractedLine {
            first_ray: ray(lo),
            last_ray: ray(hi),
            points: hi + 1 - lo,
            a_in_robot: [a.x, a.y],
            b_in_robot: [b.x, b.y],
        });
        fitted.push(line);
    }
}

/// Each ray's point in the robot frame (as [`LidarScan::point_in_robot`] computes it) and its
/// range, if its reading is a return below `limit_m`; else the origin and NaN. Into `xy` and
/// `range`, cleared first.
fn fill_points(scan: &LidarScan, limit_m: f64, xy: &mut Vec<P2>, range: &mut Vec<f64>) {
    let n = scan.hits.len();
    let reading = |h: &Option<super::LidarHit>| match h {
        Some(h) if h.distance_m > 0.0 && h.distance_m < limit_m => h.distance_m,
        _ => f64::NAN,
    };
    range.clear();
    xy.clear();
    if scan.dirs_in_robot.len() == n {
        // The arithmetic of `point_in_robot`, in one pass over the rays.
        let [ox, oy] = scan.origin_in_robot;
        range.resize(n, f64::NAN);
        xy.resize(n, P2::origin());
        let out = range.iter_mut().zip(xy.iter_mut());
        for ((r, p), (h, u)) in out.zip(scan.hits.iter().zip(scan.dirs_in_robot.iter())) {
            let d = reading(h);
            *r = d;
            if d > 0.0 {
                *p = P2::new(ox + d * u.x, oy + d * u.y);
            }
        }
    } else {
        range.extend(scan.hits.iter().map(reading));
        xy.extend((0..n).map(|i| {
            let p = (range[i] > 0.0).then(|| scan.point_in_robot(i)).flatten();
            p.unwrap_or_else(P2::origin)
        }));
    }
}

/// The runs of neighbouring points, each as its first ray and number of points (its rays follow
/// each other, cyclically: a ray without a point is never linked), and whether it closes on
/// itself (every point linked to the next, all the way round).
fn runs(range: &[f64], linked: &[bool], out: &mut Vec<(usize, usize, bool)>) {
    let n = range.len();
    out.clear();
    let Some(brk) = linked.iter().position(|l| !l) else {
        out.push((0, n, true));
        return;
    };
    // Starting just after a break, no run is cut by the scan's seam; the rays after it, then
    // those up to it.
    let (mut first, mut count) = (0, 0);
    let mut step = |i: usize, r: f64, l: bool| {
        if r > 0.0 {
            if count == 0 {
                first = i;
            }
            count += 1;
        }
        if !l && count > 0 {
            out.push((first, count, false));
            count = 0;
        }
    };
    let cut = brk + 1;
    for (j, (r, l)) in range[cut..].iter().zip(&linked[cut..]).enumerate() {
        step(cut + j, *r, *l);
    }
    for (i, (r, l)) in range[..cut].iter().zip(&linked[..cut]).enumerate() {
        step(i, *r, *l);
    }
}

/// Split-and-merge of a run that goes all the way round. Split first from an arbitrary start; if
/// the pieces at either side of the start are one line, start again at the end of the first
/// piece, a real split point, so that no line is cut at the start. Then the boundary at the start,
/// which the refinement of split points has not seen, is refined too. Returns the points as cut
/// (started again at a bend) with the index in `pts` of their first, and the pieces.
pub(super) fn split_ring(pts: Vec<P2>, ex: &Extractor) -> (usize, Vec<P2>, Pieces) {
    let len = pts.len();
    // First cut opposite the start, where the ring is farthest from it.
    let far = (0..len).max_by(|&i, &j| {
        (pts[i] - pts[0])
            .norm()
            .total_cmp(&(pts[j] - pts[0]).norm())
    });
    let pieces = split_and_merge_cut(&Run::new(&pts), ex, far);
    if pieces.len() < 2 {
        return (0, pts, pieces);
    }
    let (first_hi, last_lo) = (pieces[0].1, pieces[pieces.len() - 1].0);
    let across: Vec<P2> = pts[last_lo..]
        .iter()
        .chain(&pts[..=first_hi])
        .copied()
        .collect();
    // The start cuts the run at an arbitrary point, not at a bend: one line holding both pieces
    // is enough to call them one wall.
    let whole = Run::new(&across).fits_within(0, across.len() - 1, ex.split_m);
    let (offset, pts, pieces) = if whole {
        // Start again at the first bend, and cut first at the next one.
        let start = first_hi + 1;
        let next = (pieces.len() >= 3).then(|| pieces[1].1 + 1 - start);
        let pts = rotate(&pts, start);
        let pieces = split_and_merge_cut(&Run::new(&pts), ex, next.or(Some(len / 2)));
        (start % len, pts, pieces)
    } else {
        (0, pts, pieces)
    };
    if pieces.len() < 2 {
        return (offset, pts, pieces);
    }
    // Move the first piece to the end, so that its boundary with the last is inside the run.
    let shift = pieces[0].1 + 1;
    let pts = rotate(&pts, shift);
    let mut moved: Pieces = pieces[1..]
        .iter()
        .map(|&(lo, hi)| (lo - shift, hi - shift))
        .collect();
    moved.push((len - shift, len - 1));
    let run = Run::new(&pts);
    refine(&run, &mut moved, ex.split_m);
    let pieces = merge(&run, moved, ex);
    ((offset + shift) % len, pts, pieces)
}

/// `v` started at index `start`, cyclically.
fn rotate<T: Copy>(v: &[T], start: usize) -> Vec<T> {
    let start = start % v.len().max(1);
    let mut out = Vec::with_capacity(v.len());
    out.extend_from_slice(&v[start..]);
    out.extend_from_slice(&v[..start]);
    out
}

/// Moves each line's ends into the gap beyond its outermost rays (step 5 of the module's method).
fn extend_ends(
    scan: &LidarScan,
    linked: &[bool],
    lines: &mut [ExtractedLine],
    fitted: &[Line],
    split_m: f64,
    owner: &mut Vec<usize>,
) {
    let n = scan.hits.len();
    let origin = P2::new(scan.origin_in_robot[0], scan.origin_in_robot[1]);
    owner.clear();
    owner.resize(n, usize::MAX);
    for (k, l) in lines.iter().enumerate() {
        // Rays first_ray, first_ray + 1, ... (cyclically), as many as the line has points.
        let m = l.points.min(n);
        let first = l.first_ray % n;
        let wrapped = (first + m).saturating_sub(n);
        owner[first..first + m - wrapped].fill(k);
        owner[..wrapped].fill(k);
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
}
