//! Wall segments fitted to a grid region's boundary loops with the project's line fitting
//! (split-and-merge, [`crate::sensors::polyline`]), and how far the boundary lies from them.
//!
//! The points fitted are the midpoints of the boundary's unit edges: on a straight wall at any
//! angle they lie on the edge between the region's cells and the rest, within half a cell, and
//! on an axis-aligned wall exactly on it. Neighbouring walls meet where their lines cross (a
//! corner), so that a closed loop stays closed; walls shorter than the minimum length are merged
//! into their neighbours.

use super::trace::Edge;
use crate::geom::{P2, Segment2};
use crate::sensors::lines::Line;
use crate::sensors::polyline::{PolylineFit, fit_polyline};

/// The fitting's settings, metres.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct WallFit {
    /// No boundary point lies farther than this from its wall's line when split-and-merge is done.
    pub tolerance_m: f64,
    /// Walls shorter than this are merged into their neighbours.
    pub min_wall_m: f64,
    /// The cell size.
    pub resolution_m: f64,
}

/// One loop's chain of boundary points, or a stretch of it.
pub(super) struct Chain {
    /// The edges' midpoints, world coordinates.
    pub points: Vec<P2>,
    /// Each edge's end, world coordinates.
    pub ends: Vec<P2>,
    /// The first edge's start.
    pub start: P2,
    /// Each edge faces an unknown cell (or the grid's edge).
    pub unknown: Vec<bool>,
    /// The chain is a whole loop.
    pub closed: bool,
}

impl Chain {
    /// A loop's edges, or a stretch of them, in world coordinates.
    pub fn new(
        edges: &[Edge],
        closed: bool,
        to_world: impl Fn(f64, f64) -> P2,
        unknown: impl Fn(&Edge) -> bool,
    ) -> Self {
        let start = edges
            .first()
            .map_or(P2::origin(), |e| to_world(e.from.0 as f64, e.from.1 as f64));
        Self {
            points: edges
                .iter()
                .map(|e| {
                    let (x, y) = e.midpoint();
                    to_world(x, y)
                })
                .collect(),
            ends: edges
                .iter()
                .map(|e| {
                    let (x, y) = e.end();
                    to_world(x, y)
                })
                .collect(),
            start,
            unknown: edges.iter().map(&unknown).collect(),
            closed,
        }
    }
}

/// A fitted wall with the boundary points it stands for.
#[derive(Debug, Clone)]
pub(super) struct FittedWall {
    /// The wall.
    pub segment: Segment2,
    /// Most of its boundary faces unknown cells: it closes the map off rather than stands for an
    /// obstacle.
    pub faces_unknown: bool,
    /// Its boundary points' distances from it, metres.
    pub errors_m: Vec<f64>,
}

/// A piece of a chain: points `first` to `last` (round the end of a closed chain when
/// `last < first`) and their line.
#[derive(Debug, Clone, Copy)]
struct Part {
    first: usize,
    last: usize,
    line: Line,
}

impl Chain {
    /// The indices of points `first` to `last`, round the end if need be.
    fn span(&self, first: usize, last: usize) -> impl Iterator<Item = usize> + Clone {
        let n = self.points.len();
        let count = (last + n - first) % n + 1;
        (0..count).map(move |k| (first + k) % n)
    }

    /// The last point of the part starting at `starts[i]`.
    fn last_of(&self, starts: &[usize], i: usize) -> usize {
        let n = self.points.len();
        match starts.get(i + 1) {
            Some(&next) => next - 1,
            None if self.closed => (starts[0] + n - 1) % n,
            None => n - 1,
        }
    }

    fn line(&self, first: usize, last: usize) -> Option<Line> {
        Line::through(self.span(first, last).map(|k| self.points[k]))
    }

    /// The parts that start at `starts` (sorted), each up to the next one's start, with their
    /// lines (`None` for a part of one point).
    fn parts(&self, starts: &[usize]) -> Vec<Option<Part>> {
        (0..starts.len())
            .map(|i| {
                let (first, last) = (starts[i], self.last_of(starts, i));
                self.line(first, last)
                    .map(|line| Part { first, last, line })
            })
            .collect()
    }
}

/// Fits walls to a chain; a chain whose points do not make at least one line gives none.
///
/// 1. Split-and-merge cuts the chain into pieces; a piece one of whose points lies farther than
///    the tolerance from its least-squares line (split-and-merge holds the points to the chord
///    between a piece's ends, and moves boundary points between pieces) is split again at that
///    point, as the end-point fit does.
/// 2. Pieces shorter than the minimum wall are merged into their neighbours, shortest first,
///    where every boundary point of the walls that changes stays within the tolerance of its
///    wall; the others stay.
pub(super) fn fit_chain(chain: Chain, fit: &WallFit) -> Vec<FittedWall> {
    let n = chain.points.len();
    let polyline = PolylineFit {
        tolerance_m: fit.tolerance_m,
        // The tolerance is five sigmas of the boundary's scatter about the true wall, as the scan
        // extractor's split distance is five range sigmas; at the default 1.5 cells, sigma is
        // 0.3 cells, the scatter of cell quantisation itself (1 / sqrt(12) = 0.29 cells).
        sigma_m: fit.tolerance_m / 5.0,
        merge_chi2: crate::sensors::LineExtraction::default().merge_chi2,
    };
    let pieces = fit_polyline(&chain.points, chain.closed, &polyline);
    if pieces.is_empty() || n < 2 {
        return Vec::new();
    }
    let mut starts: Vec<usize> = pieces.iter().map(|p| p.first).collect();
    starts.sort_unstable();
    starts.dedup();
    if !chain.closed {
        starts[0] = 0;
    }
    split_to_tolerance(&chain, &mut starts, fit.tolerance_m);
    // Parts of one point have no line: they join a neighbour.
    while let Some(i) = chain.parts(&starts).iter().position(Option::is_none) {
        if starts.len() == 1 {
            return Vec::new();
        }
        remove_part(&mut starts, i, chain.closed, n);
    }
    let min_parts = if chain.closed { 3 } else { 1 };
    let mut kept = std::collections::BTreeSet::new();
    let mut unfixable = std::collections::BTreeSet::new();
    loop {
        let parts: Vec<Part> = chain.parts(&starts).into_iter().flatten().collect();
        let geo = geometry(&chain, &parts, fit);
        let short = (0..parts.len())
            .map(|i| (i, geo.walls[i].length()))
            .filter(|&(i, len)| len < fit.min_wall_m && !kept.contains(&starts[i]))
            .min_by(|a, b| a.1.total_cmp(&b.1));
        if let Some((i, _)) = short {
            if parts.len() <= min_parts {
                if !chain.closed {
                    // An open stretch shorter than a wall is no wall.
                    return Vec::new();
                }
                kept.insert(starts[i]);
                continue;
            }
            let mut trial = starts.clone();
            remove_part(&mut trial, i, chain.closed, n);
            if within(&chain, &trial, i, fit) {
                starts = trial;
            } else {
                kept.insert(starts[i]);
            }
            continue;
        }
        // Where walls meet away from the traced corner, a point there may lie farther than the
        // tolerance from every wall: the part is split at the worst such point, and the two
        // parts stay (however short) so that this ends.
        let worst = (0..parts.len())
            .flat_map(|i| {
                let part = parts[i];
                chain
                    .span(part.first, part.last)
                    .zip(errors(&chain, &parts, &geo, i))
                    .map(move |(k, e)| (i, k, e))
            })
            .filter(|&(_, k, e)| e > fit.tolerance_m && !unfixable.contains(&k))
            .max_by(|a, b| a.2.total_cmp(&b.2));
        let Some((i, k, _)) = worst else {
            return walls(&chain, &parts, &geo);
        };
        let cut = if k == parts[i].first { (k + 1) % n } else { k };
        if starts.contains(&cut) || chain.line(cut, parts[i].last).is_none() {
            // The point is at the part's end: a split there would leave a part of one point.
            unfixable.insert(k);
            continue;
        }
        kept.insert(starts[i]);
        kept.insert(cut);
        starts.push(cut);
        starts.sort_unstable();
    }
}

/// Splits parts at their point farthest from their line while it is farther than `tol_m`.
fn split_to_tolerance(chain: &Chain, starts: &mut Vec<usize>, tol_m: f64) {
    let mut i = 0;
    while i < starts.len() {
        let (first, last) = (starts[i], chain.last_of(starts, i));
        let far = chain.line(first, last).and_then(|line| {
            chain
                .span(first, last)
                .map(|k| (k, line.distance(&chain.points[k])))
                .filter(|&(_, d)| d > tol_m)
                .max_by(|a, b| a.1.total_cmp(&b.1))
        });
        match far {
            Some((k, _)) => {
                // The farthest point starts the second part (or follows the first point).
                let cut = if k == first {
                    (k + 1) % chain.points.len()
                } else {
                    k
                };
                starts.push(cut);
                starts.sort_unstable();
                starts.dedup();
                // The part now starting at `first` is looked at again.
                i = starts.iter().position(|&s| s == first).unwrap_or(0);
            }
            None => i += 1,
        }
    }
}

/// Whether the walls around where part `i` was (now parts `i - 2` to `i + 1` of `starts`) hold
/// every one of their boundary points within the tolerance.
fn within(chain: &Chain, starts: &[usize], i: usize, fit: &WallFit) -> bool {
    let parts: Vec<Option<Part>> = chain.parts(starts);
    if parts.iter().any(Option::is_none) {
        return false;
    }
    let parts: Vec<Part> = parts.into_iter().flatten().collect();
    let m = parts.len();
    let geo = geometry(chain, &parts, fit);
    (0..4).all(|k| {
        let j = if chain.closed {
            (i + m + m - 2 + k) % m
        } else {
            match (i + k).checked_sub(2) {
                Some(j) if j < m => j,
                _ => return true,
            }
        };
        errors(chain, &parts, &geo, j).all(|e| e <= fit.tolerance_m)
    })
}

/// Removes part `i`: its first half goes to the part before it, the rest to the part after it
/// (round the loop for a closed chain; at an open chain's end, all to its one neighbour).
fn remove_part(starts: &mut Vec<usize>, i: usize, closed: bool, n: usize) {
    let m = starts.len();
    let first = starts[i];
    let count = match starts.get(i + 1) {
        Some(&next) => next - first,
        None if closed => (starts[0] + n - first - 1) % n + 1,
        None => n - first,
    };
    let split = (first + count / 2) % n;
    let next = (i + 1) % m;
    if closed || i + 1 < m {
        starts[next] = split;
    }
    if !closed && i == 0 && m > 1 {
        starts[1] = 0;
    }
    starts.remove(i);
    starts.sort_unstable();
    starts.dedup();
}

/// The walls of a chain's parts, each on its part's line, and the steps between them.
struct Geometry {
    /// Part `i`'s wall.
    walls: Vec<Segment2>,
    /// The step from part `i`'s wall to the next part's, where their lines do not meet near
    /// the traced corner (nearly parallel lines: a jog in the boundary).
    steps: Vec<Option<Segment2>>,
}

/// Where the parts' walls end: neighbouring walls meet where their lines cross, if that is near
/// the traced corner; otherwise each ends at the corner's projection on its line and a step
/// joins them. An open chain's walls end at its ends, projected on the first and last lines.
fn geometry(chain: &Chain, parts: &[Part], fit: &WallFit) -> Geometry {
    let m = parts.len();
    // Lines meet beyond the traced corner by up to about the tolerance on each; farther, they
    // are nearly parallel.
    let reach = 2.0 * fit.tolerance_m + 2.0 * fit.resolution_m;
    let joint = |a: &Part, b: &Part| {
        let corner = chain.ends[a.last];
        match a.line.meet(&b.line) {
            Some(x) if (x - corner).norm() <= reach => (round_um(x), round_um(x)),
            _ => (
                round_um(a.line.project(&corner)),
                round_um(b.line.project(&corner)),
            ),
        }
    };
    // joints[i]: the end of part i - 1's wall and the start of part i's.
    let mut joints: Vec<(P2, P2)> = Vec::with_capacity(m + 1);
    if chain.closed {
        joints.extend((0..m).map(|i| joint(&parts[(i + m - 1) % m], &parts[i])));
        joints.push(joints[0]);
    } else {
        let start = round_um(parts[0].line.project(&chain.start));
        joints.push((start, start));
        joints.extend((1..m).map(|i| joint(&parts[i - 1], &parts[i])));
        let end = round_um(parts[m - 1].line.project(&chain.ends[parts[m - 1].last]));
        joints.push((end, end));
    }
    Geometry {
        walls: (0..m)
            .map(|i| Segment2::new(joints[i].1, joints[i + 1].0))
            .collect(),
        steps: (0..m)
            .map(|i| {
                let (a, b) = joints[i + 1];
                ((b - a).norm() >= crate::world::file::MIN_WALL_LENGTH_M)
                    .then(|| Segment2::new(a, b))
            })
            .collect(),
    }
}

/// The distances of part `i`'s boundary points from the walls: from its own wall, the steps at
/// its ends and its neighbours' walls, whichever is nearest (a point at a corner may lie nearer
/// the wall round it).
fn errors<'a>(
    chain: &'a Chain,
    parts: &'a [Part],
    geo: &'a Geometry,
    i: usize,
) -> impl Iterator<Item = f64> + 'a {
    let m = parts.len();
    let (prev, next) = if chain.closed {
        (Some((i + m - 1) % m), Some((i + 1) % m))
    } else {
        (i.checked_sub(1), (i + 1 < m).then_some(i + 1))
    };
    let mut near: Vec<Segment2> = vec![geo.walls[i]];
    near.extend(geo.steps[i]);
    if let Some(p) = prev {
        near.push(geo.walls[p]);
        near.extend(geo.steps[p]);
    }
    if let Some(n) = next {
        near.push(geo.walls[n]);
    }
    chain.span(parts[i].first, parts[i].last).map(move |k| {
        near.iter()
            .map(|s| s.distance_to_point(&chain.points[k]))
            .fold(f64::INFINITY, f64::min)
    })
}

/// A point rounded to micrometres, so that world files hold 1.25 rather than 1.2500000000000002.
fn round_um(p: P2) -> P2 {
    // Adding 0 turns -0 into 0.
    let r = |v: f64| (v * 1e6).round() / 1e6 + 0.0;
    P2::new(r(p.x), r(p.y))
}

/// The walls of the parts (and the steps between them), with their boundary points' errors.
fn walls(chain: &Chain, parts: &[Part], geo: &Geometry) -> Vec<FittedWall> {
    let mut out = Vec::with_capacity(parts.len());
    for (i, p) in parts.iter().enumerate() {
        let span = chain.span(p.first, p.last);
        let unknown = span.clone().filter(|&k| chain.unknown[k]).count();
        let faces_unknown = 2 * unknown > span.count();
        let errors_m: Vec<f64> = errors(chain, parts, geo, i).collect();
        if geo.walls[i].length() >= crate::world::file::MIN_WALL_LENGTH_M {
            out.push(FittedWall {
                segment: geo.walls[i],
                faces_unknown,
                errors_m,
            });
        } else if let Some(last) = out.last_mut() {
            // A wall of no length: its points are measured with the wall before.
            last.errors_m.extend(errors_m);
        }
        if let Some(step) = geo.steps[i] {
            out.push(FittedWall {
                segment: step,
                faces_unknown,
                errors_m: Vec::new(),
            });
        }
    }
    out
}
