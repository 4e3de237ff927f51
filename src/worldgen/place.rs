//! Start poses and a goal for a world made by a program (imported from a map, or generated): on a
//! graph of free cells that keep the robot's clearance, the goal far from everything (one end of
//! the longest shortest path) unless given, and the starts spread out from it and from each
//! other (farthest-point sampling by path length), each facing its longest free view. No random
//! draw: the same walls give the same starts.

use crate::error::{Error, Result};
use crate::geom::{P2, Pose2, Segment2, V2};
use crate::world::{Goal, Wall};
use std::collections::VecDeque;

/// Starts keep this much more than the robot's radius from every wall: the margin that training's
/// random starts keep (`experiment/train.rs`).
pub const START_MARGIN_M: f64 = 0.05;
/// The default goal radius, in robot radii: the paper's office goal (0.4 m for the 0.1 m robot).
pub const GOAL_RADII: f64 = 4.0;
/// The default number of starts: the paper's office tests from 20.
pub const DEFAULT_STARTS: usize = 20;
/// Directions a start may face: every 15 degrees.
const HEADINGS: usize = 24;

/// Which walls are landmarks.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Landmarks {
    /// Every wall its own landmark: wall i shows landmark i.
    #[default]
    PerWall,
    /// No wall is a landmark.
    None,
}

impl Landmarks {
    /// Sets the walls' landmarks.
    pub fn apply(self, walls: &mut [Wall]) {
        for (i, w) in walls.iter_mut().enumerate() {
            w.landmark = match self {
                Landmarks::PerWall => Some(i as u32),
                Landmarks::None => None,
            };
        }
    }
}

/// What to place.
#[derive(Debug, Clone, PartialEq)]
pub struct PlaceConfig {
    /// How many starts (fewer if the free space has no room for more).
    pub starts: usize,
    /// The goal; `None` chooses one far from everything.
    pub goal: Option<Goal>,
    /// The radius of a chosen goal, metres.
    pub goal_radius_m: f64,
    /// The robot's radius, metres.
    pub robot_radius_m: f64,
}

/// Cells of free space as a graph: centres and 4-neighbours ([`NO_CELL`] where there is none).
#[derive(Debug, Clone, Default)]
pub(super) struct Cells {
    /// Each cell's centre, metres.
    pub centers: Vec<P2>,
    /// Each cell's neighbours, +x, +y, -x, -y.
    pub adj: Vec<[u32; 4]>,
    /// The cells' size, metres.
    pub cell_m: f64,
}

/// No neighbour.
pub(super) const NO_CELL: u32 = u32::MAX;

impl Cells {
    /// The cells of a `cell_m` grid over `lo..hi` whose centres are inside (`inside`) and at
    /// least `clearance_m` from every wall, neighbours where the step between their centres
    /// crosses no wall.
    pub fn from_walls(
        walls: &[Wall],
        (lo, hi): (P2, P2),
        cell_m: f64,
        clearance_m: f64,
        inside: impl Fn(&P2) -> bool,
    ) -> Self {
        let nx = ((hi.x - lo.x) / cell_m).floor().max(0.0) as usize;
        let ny = ((hi.y - lo.y) / cell_m).floor().max(0.0) as usize;
        let center = |i: usize, j: usize| {
            P2::new(
                lo.x + (i as f64 + 0.5) * cell_m,
                lo.y + (j as f64 + 0.5) * cell_m,
            )
        };
        let clear = |p: &P2| {
            walls
                .iter()
                .all(|w| w.segment.distance_to_point(p) >= clearance_m)
        };
        let mut index = vec![NO_CELL; nx * ny];
        let mut cells = Cells {
            cell_m,
            ..Cells::default()
        };
        for j in 0..ny {
            for i in 0..nx {
                let c = center(i, j);
                if inside(&c) && clear(&c) {
                    index[j * nx + i] = cells.centers.len() as u32;
                    cells.centers.push(c);
                }
            }
        }
        // A wall that crossed the step between two centres would pass within half a step of one
        // of them: with both clear by more than that, no wall can cross it.
        let short = cell_m < 2.0 * clearance_m;
        let open = |a: &P2, b: &P2| {
            let step = Segment2::new(*a, *b);
            short || !walls.iter().any(|w| w.segment.intersects(&step))
        };
        cells.adj = vec![[NO_CELL; 4]; cells.centers.len()];
        for j in 0..ny {
            for i in 0..nx {
                let k = index[j * nx + i];
                if k == NO_CELL {
                    continue;
                }
                for (d, (di, dj)) in [(1isize, 0isize), (0, 1)].into_iter().enumerate() {
                    let (a, b) = (i as isize + di, j as isize + dj);
                    if a as usize >= nx || b as usize >= ny {
                        continue;
                    }
                    let n = index[b as usize * nx + a as usize];
                    if n != NO_CELL && open(&cells.centers[k as usize], &cells.centers[n as usize])
                    {
                        cells.adj[k as usize][d] = n;
                        cells.adj[n as usize][d + 2] = k;
                    }
                }
            }
        }
        cells
    }

    /// Steps from `sources` to every cell (`u32::MAX` where unreachable).
    fn distances(&self, sources: &[usize]) -> Vec<u32> {
        let mut dist = vec![u32::MAX; self.centers.len()];
        let mut queue = VecDeque::new();
        for &s in sources {
            dist[s] = 0;
            queue.push_back(s);
        }
        while let Some(k) = queue.pop_front() {
            for &n in &self.adj[k] {
                if n != NO_CELL && dist[n as usize] == u32::MAX {
                    dist[n as usize] = dist[k] + 1;
                    queue.push_back(n as usize);
                }
            }
        }
        dist
    }

    /// The reachable cell farthest from `sources` (the first of equals).
    fn farthest(&self, dist: &[u32]) -> usize {
        let mut best = 0;
        for (k, &d) in dist.iter().enumerate() {
            if d != u32::MAX && (dist[best] == u32::MAX || d > dist[best]) {
                best = k;
            }
        }
        best
    }

    /// The cells of the largest connected set (the first of equals).
    fn largest_component(&self) -> Vec<usize> {
        let mut seen = vec![false; self.centers.len()];
        let mut best: Vec<usize> = Vec::new();
        for s in 0..self.centers.len() {
            if seen[s] {
                continue;
            }
            let dist = self.distances(&[s]);
            let comp: Vec<usize> = (0..dist.len()).filter(|&k| dist[k] != u32::MAX).collect();
            comp.iter().for_each(|&k| seen[k] = true);
            if comp.len() > best.len() {
                best = comp;
            }
        }
        best
    }
}

/// Places starts and a goal. `goal_field` names the goal's config field in errors.
pub(super) fn place(
    walls: &[Wall],
    cells: &Cells,
    config: &PlaceConfig,
    goal_field: &str,
) -> Result<(Vec<Pose2>, Goal)> {
    if cells.centers.is_empty() {
        return Err(Error::config(
            goal_field,
            format!(
                "no free space keeps {:.3} m from every wall (the robot's radius {:.3} m and a \
                 {START_MARGIN_M} m margin); expected room for the robot to stand",
                config.robot_radius_m + START_MARGIN_M,
                config.robot_radius_m
            ),
        ));
    }
    let (goal, goal_cell) = match &config.goal {
        Some(g) => {
            let c = g.center();
            let near = (0..cells.centers.len())
                .min_by(|&a, &b| {
                    (cells.centers[a] - c)
                        .norm()
                        .total_cmp(&(cells.centers[b] - c).norm())
                })
                .filter(|&k| (cells.centers[k] - c).norm() <= cells.cell_m);
            let Some(k) = near else {
                return Err(Error::config(
                    goal_field,
                    format!(
                        "the goal's centre ({:.3}, {:.3}) is not in free space the robot can stand \
                         in ({:.3} m from every wall); expected a goal inside the map's free space",
                        c.x,
                        c.y,
                        config.robot_radius_m + START_MARGIN_M
                    ),
                ));
            };
            (g.clone(), k)
        }
        None => {
            let comp = cells.largest_component();
            let a = cells.farthest(&cells.distances(&comp[..1]));
            let from_a = cells.distances(&[a]);
            // The farthest cell from `a` where the goal's disc stays clear of the walls (so that
            // it lies in one room, one corridor); failing that, the farthest with a disc as
            // large as fits.
            let mut order: Vec<usize> = (0..from_a.len())
                .filter(|&k| from_a[k] != u32::MAX)
                .collect();
            order.sort_by(|&x, &y| from_a[y].cmp(&from_a[x]).then(x.cmp(&y)));
            let clear = |k: usize| {
                let c = round_mm(cells.centers[k]);
                walls
                    .iter()
                    .map(|w| w.segment.distance_to_point(&c))
                    .fold(f64::INFINITY, f64::min)
            };
            let b = order
                .iter()
                .copied()
                .find(|&k| clear(k) >= config.goal_radius_m)
                .unwrap_or(order[0]);
            let goal = Goal::Circle {
                center: round_mm(cells.centers[b]),
                radius_m: config.goal_radius_m.min((clear(b) * 1e3).floor() / 1e3),
            };
            (goal, b)
        }
    };
    let centre = goal.center();
    let keep_out = match &goal {
        Goal::Circle { radius_m, .. } => *radius_m,
        Goal::Polygon { points } => points
            .iter()
            .map(|p| (p - centre).norm())
            .fold(0.0, f64::max),
    } + config.robot_radius_m;
    let mut nearest = cells.distances(&[goal_cell]);
    let candidate = |k: usize, nearest: &[u32]| {
        nearest[k] != u32::MAX
            && nearest[k] > 0
            && (cells.centers[k] - centre).norm() > keep_out
            && !goal.contains(&cells.centers[k])
    };
    let clearance = config.robot_radius_m + 0.5 * START_MARGIN_M;
    let mut starts = Vec::new();
    while starts.len() < config.starts {
        let best = (0..cells.centers.len())
            .filter(|&k| candidate(k, &nearest))
            .max_by(|&a, &b| nearest[a].cmp(&nearest[b]).then(b.cmp(&a)));
        let Some(k) = best else { break };
        let from_k = cells.distances(&[k]);
        for (n, d) in nearest.iter_mut().zip(&from_k) {
            *n = (*n).min(*d);
        }
        let p = round_mm(cells.centers[k]);
        if walls
            .iter()
            .all(|w| w.segment.distance_to_point(&p) >= clearance)
        {
            starts.push(Pose2::new(p.x, p.y, longest_view(walls, &p)));
        }
    }
    if starts.is_empty() {
        return Err(Error::config(
            goal_field,
            "no free space outside the goal is reachable from it with the robot's clearance; \
             expected room for at least one start",
        ));
    }
    Ok((starts, goal))
}

/// The heading, of [`HEADINGS`] evenly spaced ones, along which the view to the first wall is
/// longest (the first of equals).
fn longest_view(walls: &[Wall], p: &P2) -> f64 {
    let mut best = (0.0, f64::NEG_INFINITY);
    for k in 0..HEADINGS {
        // Whole degrees in (-180, 180], as a world file holds them, so that the heading read back
        // from the file is this one bit for bit.
        let deg = (k * 360 / HEADINGS) as f64;
        let deg = if deg > 180.0 { deg - 360.0 } else { deg };
        let h = crate::geom::wrap_angle(deg.to_radians());
        let dir = V2::new(h.cos(), h.sin());
        let view = walls
            .iter()
            .filter_map(|w| crate::geom::ray_segment(p, &dir, &w.segment, 1e5))
            .fold(1e5, f64::min);
        if view > best.1 {
            best = (h, view);
        }
    }
    best.0
}

/// A point rounded to millimetres, for tidy files.
pub(super) fn round_mm(p: P2) -> P2 {
    let r = |v: f64| (v * 1e3).round() / 1e3;
    P2::new(r(p.x), r(p.y))
}
