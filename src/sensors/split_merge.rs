//! The pieces of one run of scan points: split-and-merge (iterative end-point fit) with the
//! refinement of the points at the pieces' boundaries. See [`super::extract`] for the method and
//! its sources.

use super::line_extraction::Extractor;
use super::lines::Line;
use crate::geom::P2;

/// A run's pieces as inclusive index ranges into the run's points, in order.
pub(super) type Pieces = Vec<(usize, usize)>;

/// The pieces of one run of points (step 2 and 3 of the module's method).
pub(super) fn split_and_merge(pts: &[P2], ex: &Extractor) -> Pieces {
    split_and_merge_cut(pts, ex, None)
}

/// [`split_and_merge`], with the first split at `cut` (the first index of the right part) if
/// given: a run that goes all the way round has its ends next to each other, and their chord says
/// nothing about where it bends.
pub(super) fn split_and_merge_cut(pts: &[P2], ex: &Extractor, cut: Option<usize>) -> Pieces {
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
pub(super) fn merge(pts: &[P2], pieces: Pieces, ex: &Extractor) -> Pieces {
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
pub(super) fn refine(pts: &[P2], pieces: &mut Pieces, split_m: f64) {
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
pub(super) fn fits_within<I: Iterator<Item = P2> + Clone>(pts: I, tol_m: f64) -> bool {
    match Line::through(pts.clone()) {
        Some(line) => pts.into_iter().all(|p| line.distance(&p) <= tol_m),
        None => true,
    }
}

/// Distance from the first point to the last.
pub(super) fn length(pts: &[P2]) -> f64 {
    match (pts.first(), pts.last()) {
        (Some(a), Some(b)) => (b - a).norm(),
        _ => 0.0,
    }
}
