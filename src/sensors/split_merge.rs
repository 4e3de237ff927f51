//! The pieces of one run of scan points: split-and-merge (iterative end-point fit) with the
//! refinement of the points at the pieces' boundaries. See [`super::extract`] for the method and
//! its sources.

use super::line_extraction::Extractor;
use super::lines::Line;
use crate::geom::P2;

/// A run's pieces as inclusive index ranges into the run's points, in order.
pub(super) type Pieces = Vec<(usize, usize)>;

/// A run's points with prefix sums of their moments, so that the least-squares line of any
/// stretch of them, and its squared residuals, cost a few operations instead of a pass over the
/// points: split-and-merge asks for many.
pub(super) struct Run<'a> {
    /// The points, robot frame.
    pub(super) pts: &'a [P2],
    /// Sums of x, y, xx, xy, yy of the points before each index (relative to the first point,
    /// which keeps the sums small and their differences exact enough).
    sums: Vec<[f64; 5]>,
}

impl<'a> Run<'a> {
    /// The run of `pts`.
    pub(super) fn new(pts: &'a [P2]) -> Self {
        Self::reusing(pts, Vec::with_capacity(pts.len() + 1))
    }

    /// The run of `pts`, with its sums in `buf` (cleared first), to be had back with
    /// [`Run::into_sums`].
    pub(super) fn reusing(pts: &'a [P2], mut buf: Vec<[f64; 5]>) -> Self {
        let o = pts.first().copied().unwrap_or_else(P2::origin);
        buf.clear();
        let mut acc = [0.0; 5];
        buf.push(acc);
        buf.extend(pts.iter().map(|p| {
            let (x, y) = (p.x - o.x, p.y - o.y);
            acc = [
                acc[0] + x,
                acc[1] + y,
                acc[2] + x * x,
                acc[3] + x * y,
                acc[4] + y * y,
            ];
            acc
        }));
        Self { pts, sums: buf }
    }

    /// The sums' buffer, for the next run.
    pub(super) fn into_sums(self) -> Vec<[f64; 5]> {
        self.sums
    }

    /// The mean and the scatter (xx, xy, yy) of points `lo..=hi`, relative to the first point.
    fn scatter(&self, lo: usize, hi: usize) -> (f64, [f64; 2], [f64; 3]) {
        let (a, b) = (self.sums[lo], self.sums[hi + 1]);
        let n = (hi + 1 - lo) as f64;
        let m = [(b[0] - a[0]) / n, (b[1] - a[1]) / n];
        let xx = (b[2] - a[2]) - n * m[0] * m[0];
        let xy = (b[3] - a[3]) - n * m[0] * m[1];
        let yy = (b[4] - a[4]) - n * m[1] * m[1];
        (n, m, [xx, xy, yy])
    }

    /// The total-least-squares line of points `lo..=hi` (as [`Line::through`]), if they are two
    /// or more distinct points.
    pub(super) fn line(&self, lo: usize, hi: usize) -> Option<Line> {
        if hi <= lo || hi >= self.pts.len() {
            return None;
        }
        let (_, m, [xx, xy, yy]) = self.scatter(lo, hi);
        if xx + yy < 1e-24 {
            return None;
        }
        // The major axis of the scatter, as its eigenvector: no trigonometry, which would cost
        // more than the rest of the fit. Of the two equivalent forms, the one away from zero.
        let half = 0.5 * (xx - yy);
        let big = 0.5 * (xx + yy) + (half * half + xy * xy).sqrt();
        let v = if xx >= yy {
            crate::geom::V2::new(big - yy, xy)
        } else {
            crate::geom::V2::new(xy, big - xx)
        };
        let o = self.pts[0];
        Some(Line {
            point: P2::new(o.x + m[0], o.y + m[1]),
            dir: v.try_normalize(1e-300)?,
        })
    }

    /// The sum of squared distances of points `lo..=hi` from their least-squares line: the
    /// smaller eigenvalue of their scatter matrix (0 for fewer than three points).
    fn squared_residuals(&self, lo: usize, hi: usize) -> f64 {
        if hi < lo + 2 || hi >= self.pts.len() {
            return 0.0;
        }
        let (_, _, [xx, xy, yy]) = self.scatter(lo, hi);
        let half = 0.5 * (xx - yy);
        (0.5 * (xx + yy) - (half * half + xy * xy).sqrt()).max(0.0)
    }

    /// Whether every point of `lo..=hi` is shown to lie within `tol_m` of the line through the
    /// two ends by the sum of their squared distances from it (from the sums, without a pass
    /// over the points): at most `tol_m` squared, so is each one. `false` says nothing.
    fn near_chord(&self, lo: usize, hi: usize, tol_m: f64) -> bool {
        if hi >= self.pts.len() {
            return false;
        }
        let (a, b) = (self.pts[lo], self.pts[hi]);
        let d = b - a;
        let len = d.norm();
        if len <= 1e-12 {
            return false;
        }
        let (nx, ny) = (-d.y / len, d.x / len);
        let (n, m, [xx, xy, yy]) = self.scatter(lo, hi);
        // The points' offsets from the chord: the scatter about their mean, plus the mean's.
        let o = self.pts[0];
        let off = nx * (o.x + m[0] - a.x) + ny * (o.y + m[1] - a.y);
        let sum = nx * nx * xx + 2.0 * nx * ny * xy + ny * ny * yy + n * off * off;
        sum <= tol_m * tol_m
    }

    /// Whether the least-squares line of points `lo..=hi` holds every one within `tol_m`.
    ///
    /// The squared residuals are the sum of the points' squared distances from that line: at
    /// most a quarter of `tol_m` squared, every point is within it; above `tol_m` squared times
    /// the points, one is not. Only in between are the points measured one by one. The margins
    /// are far above the sums' rounding (1e-12 m^2 at the lengths of a scan), so the answer is
    /// the one-by-one answer; a straight wall or a corner is told at once.
    pub(super) fn fits_within(&self, lo: usize, hi: usize, tol_m: f64) -> bool {
        if hi >= lo + 2 && hi < self.pts.len() {
            let s = self.squared_residuals(lo, hi);
            let tol2 = tol_m * tol_m;
            if s <= 0.25 * tol2 {
                return true;
            }
            if s > (hi + 1 - lo) as f64 * tol2 * (1.0 + 1e-6) + 1e-9 {
                return false;
            }
        }
        match self.line(lo, hi) {
            Some(line) => self.pts[lo..=hi].iter().all(|p| line.distance(p) <= tol_m),
            None => true,
        }
    }
}

/// The pieces of one run of points (steps 2 and 3 of [`super::extract`]'s method).
pub(super) fn split_and_merge(run: &Run, ex: &Extractor) -> Pieces {
    split_and_merge_cut(run, ex, None)
}

/// [`split_and_merge`], with the first split at `cut` (the first index of the right part) if
/// given: a run that goes all the way round has its ends next to each other, and their chord says
/// nothing about where it bends.
pub(super) fn split_and_merge_cut(run: &Run, ex: &Extractor, cut: Option<usize>) -> Pieces {
    // Room for a scan's usual dozen pieces, so that neither vector grows while splitting.
    let (mut pieces, mut stack) = (Vec::with_capacity(16), Vec::with_capacity(16));
    split_and_merge_into(run, ex, cut, &mut stack, &mut pieces);
    pieces
}

/// [`split_and_merge_cut`] into `pieces` (cleared first), with `stack` for the pieces still to
/// be split: extraction runs at every basic action, and these two vectors, allocated afresh for
/// every run of points, were a third of its allocations.
pub(super) fn split_and_merge_into(
    run: &Run,
    ex: &Extractor,
    cut: Option<usize>,
    stack: &mut Vec<(usize, usize)>,
    pieces: &mut Pieces,
) {
    pieces.clear();
    stack.clear();
    if run.pts.is_empty() {
        return;
    }
    // Depth first, left before right, so the pieces come out in order; a stack, not recursion,
    // so a long run cannot overflow it.
    let last = run.pts.len() - 1;
    match cut.filter(|&c| c > 0 && c <= last) {
        Some(c) => stack.extend([(c, last), (0, c - 1)]),
        None => stack.push((0, last)),
    }
    while let Some((lo, hi)) = stack.pop() {
        match split_point(run, lo, hi, ex) {
            Some(k) => {
                stack.push((k + 1, hi));
                stack.push((lo, k));
            }
            None => pieces.push((lo, hi)),
        }
    }
    let before = pieces.len();
    merge_in_place(run, pieces, ex);
    let merged = pieces.len() < before;
    let moved = refine(run, pieces, ex.split_m);
    // A piece that lost its boundary points to a neighbour may now be one line with the other.
    // Pieces that neither merged nor moved would be compared as before, and merge no more.
    if merged || moved {
        merge_in_place(run, pieces, ex);
    }
}

/// Where to split points `lo..=hi` (the last index of the left part), or `None` when no point
/// lies farther than the split distance from the chord between the ends (iterative end-point
/// fit), or when one line holds them all within it and the split is not significant (see
/// [`collinear`]).
fn split_point(run: &Run, lo: usize, hi: usize, ex: &Extractor) -> Option<usize> {
    let pts = run.pts;
    if hi < lo + 2 || run.near_chord(lo, hi, 0.9 * ex.split_m) {
        return None;
    }
    let (k, far_k) = farthest_from_chord(pts, lo, hi);
    if far_k <= ex.split_m {
        return None;
    }
    if run.fits_within(lo, hi, ex.split_m)
        && significance(run, (lo, k), (k + 1, hi), ex) <= 4.0 * ex.merge_chi2
    {
        // A noisy end tilts the chord enough to split a straight wall now and then; the pieces of
        // such a split would be too short to merge again reliably.
        return None;
    }
    // The bend point belongs to the side whose line it is nearer (a corner's nearest point lies
    // on one of the two walls). Next to an end, the end itself may be the point off the line (the
    // first point of the next wall): then it is peeled off alone.
    let near = |p: usize, part: (usize, usize)| {
        run.line(part.0, part.1)
            .map_or(f64::INFINITY, |l| l.distance(&pts[p]))
    };
    if k < lo + 2 {
        let peel = near(lo + 1, (lo + 2, hi)) <= ex.split_m;
        return Some(if peel { lo } else { lo + 1 });
    }
    if hi - k < 2 {
        let peel = near(hi - 1, (lo, hi - 2)) <= ex.split_m;
        return Some(if peel { hi - 1 } else { hi - 2 });
    }
    Some(if near(k, (lo, k - 1)) <= near(k, (k + 1, hi)) {
        k
    } else {
        k - 1
    })
}

/// The point of `lo + 1..hi` farthest from the chord between points `lo` and `hi`, where the run
/// bends most (with both ends at one point, the one farthest from them), and its distance: the
/// last of equally far points, as `Iterator::max_by` picks.
///
/// The distance is |cross(d, v)| / |d|. Dividing by the same positive |d| keeps the order, so the
/// largest numerator gives the largest distance; only numerators within a few units in the last
/// place of it can round to the same distance, and only those are divided to find the last one.
/// The same point and distance as dividing at every point, with one division instead of one per
/// point (split-and-merge asks for this at every piece of every scan).
fn farthest_from_chord(pts: &[P2], lo: usize, hi: usize) -> (usize, f64) {
    let (o, d) = (pts[lo], pts[hi] - pts[lo]);
    let len = d.norm();
    if len <= 1e-12 {
        let mut best = (lo + 1, (pts[lo + 1] - o).norm());
        for (i, p) in pts.iter().enumerate().take(hi).skip(lo + 2) {
            let f = (p - o).norm();
            if f.total_cmp(&best.1).is_ge() {
                best = (i, f);
            }
        }
        return best;
    }
    let num = |p: &P2| crate::geom::cross(&d, &(p - o)).abs();
    // One pass: the largest numerator, the last point with it, and the largest after that point.
    let (mut top, mut j_top, mut tail) = (0.0f64, hi - lo - 2, f64::NEG_INFINITY);
    for (j, p) in pts[lo + 1..hi].iter().enumerate() {
        let c = num(p);
        if c >= top {
            tail = f64::NEG_INFINITY;
            top = c;
            j_top = j;
        } else if c > tail {
            tail = c;
        }
    }
    let k_top = lo + 1 + j_top;
    let far = top / len;
    // A numerator whose quotient rounds to `far` is within 2^-51 of `top` relatively; 1e-15 is
    // wider than that and never admits one that does not (each is checked by its division).
    let floor = top * (1.0 - 1e-15);
    if tail < floor {
        return (k_top, far);
    }
    let k = (lo + 1..hi)
        .rev()
        .find(|&i| {
            let c = num(&pts[i]);
            c >= floor && c / len == far
        })
        .unwrap_or(hi - 1);
    (k, far)
}

/// Merges neighbouring pieces that are one wall (see [`collinear`]).
pub(super) fn merge(run: &Run, mut pieces: Pieces, ex: &Extractor) -> Pieces {
    merge_in_place(run, &mut pieces, ex);
    pieces
}

/// [`merge`] in place: the merged pieces never outnumber those read so far.
fn merge_in_place(run: &Run, pieces: &mut Pieces, ex: &Extractor) {
    let mut kept = 0;
    for r in 0..pieces.len() {
        let (lo, hi) = pieces[r];
        if kept > 0 && collinear(run, pieces[kept - 1], (lo, hi), ex) {
            pieces[kept - 1].1 = hi;
        } else {
            pieces[kept] = (lo, hi);
            kept += 1;
        }
    }
    pieces.truncate(kept);
}

/// Whether the neighbouring pieces `a` and `b` of a run are one wall: one line holds all their
/// points within the split distance, and it fits them nearly as well as their own two lines do.
/// The second is a likelihood-ratio test: for one wall cut in two, the squared residuals grow by
/// a chi-square of two degrees of freedom times the range variance, so that the two short arms of
/// a corner, which one line may hold within the split distance, stay apart while a noisy wall cut
/// by a tilted chord is joined again.
fn collinear(run: &Run, a: (usize, usize), b: (usize, usize), ex: &Extractor) -> bool {
    significance(run, a, b, ex) <= ex.merge_chi2 && run.fits_within(a.0, b.1, ex.split_m)
}

/// How much better two lines fit the neighbouring pieces `a` and `b` than one line does: the
/// growth of the squared residuals in range variances.
fn significance(run: &Run, a: (usize, usize), b: (usize, usize), ex: &Extractor) -> f64 {
    let extra = run.squared_residuals(a.0, b.1)
        - run.squared_residuals(a.0, a.1)
        - run.squared_residuals(b.0, b.1);
    extra / (ex.sigma_m * ex.sigma_m).max(1e-18)
}

/// Moves the points at the boundary of neighbouring pieces to the piece whose line they are
/// nearer: the split point is chosen on a chord, and near a corner a point of one wall can end up
/// on the other wall's piece, within its tolerance, cutting the corner off. Whether any piece
/// changed.
pub(super) fn refine(run: &Run, pieces: &mut Pieces, split_m: f64) -> bool {
    let pts = run.pts;
    let mut moved = absorb(run, pieces, split_m);
    for k in 1..pieces.len() {
        let (a, b) = (pieces[k - 1], pieces[k]);
        if a.1 + 1 != b.0 {
            continue;
        }
        let (Some(la), Some(lb)) = (run.line(a.0, a.1), run.line(b.0, b.1)) else {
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
        moved |= cut != a.1;
        pieces[k - 1].1 = cut;
        pieces[k].0 = cut + 1;
    }
    moved
}

/// Gives the points of pieces too short to have a direction of their own (one or two points, as
/// the two points either side of a corner at coarse rays) to the neighbouring line they lie on,
/// within `split_m`; a piece left empty is removed. Whether any piece changed.
fn absorb(run: &Run, pieces: &mut Pieces, split_m: f64) -> bool {
    let mut moved = false;
    let pts = run.pts;
    let line = |p: (usize, usize)| (p.1 > p.0 + 1).then(|| run.line(p.0, p.1)).flatten();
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
        moved |= front + back > 0;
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
    moved
}

/// Distance from the first point to the last.
pub(super) fn length(pts: &[P2]) -> f64 {
    match (pts.first(), pts.last()) {
        (Some(a), Some(b)) => (b - a).norm(),
        _ => 0.0,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The farthest point as found by dividing at every point, as split-and-merge did.
    fn farthest_by_division(pts: &[P2], lo: usize, hi: usize) -> (usize, f64) {
        let (o, d) = (pts[lo], pts[hi] - pts[lo]);
        let len = d.norm();
        let far = |i: usize| {
            let v = pts[i] - o;
            if len > 1e-12 {
                crate::geom::cross(&d, &v).abs() / len
            } else {
                v.norm()
            }
        };
        let (mut k, mut far_k) = (lo + 1, far(lo + 1));
        for i in lo + 2..hi {
            let f = far(i);
            if f.total_cmp(&far_k).is_ge() {
                (k, far_k) = (i, f);
            }
        }
        (k, far_k)
    }

    /// Noisy walls and corners, exact collinear and mirror-symmetric runs (ties), points that
    /// differ in the last bits, and runs whose ends coincide: the same point, the same bits.
    #[test]
    fn farthest_point_without_dividing_at_every_point() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand::rngs::StdRng::seed_from_u64(5);
        for case in 0..30_000 {
            let n = rng.random_range(3..40);
            let pts: Vec<P2> = (0..n)
                .map(|i| {
                    let x = i as f64 * 0.05;
                    match case % 5 {
                        0 => P2::new(x, rng.random_range(-0.01..0.01)),
                        1 => P2::new(x, 0.0),
                        2 => P2::new(x, (x - 0.025 * (n - 1) as f64).abs()),
                        3 => P2::new(x, 1e-3 + f64::from(rng.random_range(0..3)) * 1e-18),
                        _ => {
                            // All the way round: the ends coincide within round-off.
                            let a = std::f64::consts::TAU * i as f64 / (n - 1) as f64;
                            P2::new(a.cos(), a.sin())
                        }
                    }
                })
                .collect();
            let (lo, hi) = (0, n - 1);
            let (k, f) = farthest_from_chord(&pts, lo, hi);
            let (k0, f0) = farthest_by_division(&pts, lo, hi);
            assert_eq!((k, f.to_bits()), (k0, f0.to_bits()), "case {case}: {pts:?}");
        }
    }
    /// Noisy walls, corners and arcs at tolerances about their spread, so that both shortcuts of
    /// `fits_within` and the point-by-point check all answer: always the point-by-point answer;
    /// and `near_chord` never claims a run whose farthest point is beyond its tolerance.
    #[test]
    fn sums_answer_as_the_points_do() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand::rngs::StdRng::seed_from_u64(9);
        let (mut sure_yes, mut sure_no, mut measured, mut near) = (0, 0, 0, 0);
        for case in 0..20_000 {
            let n = rng.random_range(3..60);
            let noise = 10f64.powf(rng.random_range(-4.0..-1.5));
            let bend = rng.random_range(0.0..0.3);
            let pts: Vec<P2> = (0..n)
                .map(|i| {
                    let x = 2.0 + i as f64 * 0.05;
                    let y = 1.0 + 0.3 * x + rng.random_range(-noise..noise);
                    match case % 3 {
                        0 => P2::new(x, y),
                        1 => P2::new(x, y + bend * (x - 2.0 - 0.025 * (n - 1) as f64).abs()),
                        _ => P2::new(x, y + bend * (x - 2.0).powi(2)),
                    }
                })
                .collect();
            let run = Run::new(&pts);
            let (lo, hi) = (rng.random_range(0..n - 2), n - 1);
            let tol = noise * 10f64.powf(rng.random_range(-0.5..1.5));
            let by_points = run
                .line(lo, hi)
                .is_none_or(|l| pts[lo..=hi].iter().all(|p| l.distance(p) <= tol));
            assert_eq!(run.fits_within(lo, hi, tol), by_points, "case {case}");
            let s = run.squared_residuals(lo, hi);
            if s <= 0.25 * tol * tol {
                sure_yes += 1;
            } else if s > (hi + 1 - lo) as f64 * tol * tol {
                sure_no += 1;
            } else {
                measured += 1;
            }
            if run.near_chord(lo, hi, tol) {
                near += 1;
                assert!(farthest_from_chord(&pts, lo, hi).1 <= tol, "case {case}");
            }
        }
        assert!(sure_yes > 1000 && sure_no > 1000 && measured > 1000 && near > 1000);
    }
}
