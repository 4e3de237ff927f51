//! Free space: the poses a robot of a given radius can reach from the world's starts, on a grid.
//! Random training starts are drawn from it, so they never lie inside a block or a wall.

use super::World;
use crate::geom::{P2, Pose2};
use rand::Rng;
use std::collections::VecDeque;

/// Grid cells reachable from the starts with `radius_m` clearance from every wall.
#[derive(Debug, Clone)]
pub struct FreeSpace {
    origin: P2,
    cell_m: f64,
    cells: Vec<(usize, usize)>,
    clearance_m: f64,
}

impl FreeSpace {
    /// Flood-fills a grid of `cell_m` from the world's starts through cells whose centres are at
    /// least `clearance_m` from every wall (moves between neighbours must not cross a wall).
    pub fn new(world: &World, clearance_m: f64, cell_m: f64) -> Self {
        let (lo, hi) = world.bounds();
        let nx = ((hi.x - lo.x) / cell_m).ceil() as usize + 1;
        let ny = ((hi.y - lo.y) / cell_m).ceil() as usize + 1;
        let center = |i: usize, j: usize| {
            P2::new(
                lo.x + (i as f64 + 0.5) * cell_m,
                lo.y + (j as f64 + 0.5) * cell_m,
            )
        };
        let free = |p: &P2| world.nearest_wall(p).is_some_and(|(d, _)| d >= clearance_m);
        let mut seen = vec![false; nx * ny];
        let mut queue = VecDeque::new();
        for s in &world.starts {
            let i = ((s.x_m - lo.x) / cell_m).floor().max(0.0) as usize;
            let j = ((s.y_m - lo.y) / cell_m).floor().max(0.0) as usize;
            if i < nx && j < ny && free(&center(i, j)) && !seen[j * nx + i] {
                seen[j * nx + i] = true;
                queue.push_back((i, j));
            }
        }
        let mut cells = Vec::new();
        while let Some((i, j)) = queue.pop_front() {
            cells.push((i, j));
            let here = center(i, j);
            let neighbours = [
                (i.wrapping_sub(1), j),
                (i + 1, j),
                (i, j.wrapping_sub(1)),
                (i, j + 1),
            ];
            for (a, b) in neighbours {
                if a >= nx || b >= ny || seen[b * nx + a] {
                    continue;
                }
                let there = center(a, b);
                let step = crate::geom::Segment2::new(here, there);
                if free(&there) && !world.walls.iter().any(|w| w.segment.intersects(&step)) {
                    seen[b * nx + a] = true;
                    queue.push_back((a, b));
                }
            }
        }
        cells.sort_unstable_by_key(|&(i, j)| (j, i));
        Self {
            origin: lo,
            cell_m,
            cells,
            clearance_m,
        }
    }

    /// Number of reachable cells.
    pub fn cells(&self) -> usize {
        self.cells.len()
    }

    /// The centres of the reachable cells, row by row.
    pub fn centres(&self) -> Vec<P2> {
        let c = |k: usize| (k as f64 + 0.5) * self.cell_m;
        (self.cells.iter())
            .map(|&(i, j)| P2::new(self.origin.x + c(i), self.origin.y + c(j)))
            .collect()
    }

    /// Area of the reachable region, square metres.
    pub fn area_m2(&self) -> f64 {
        self.cells.len() as f64 * self.cell_m * self.cell_m
    }

    /// The share of the reachable cells that `points` pass through: how much of the world a set
    /// of trajectories explored.
    pub fn visited_share<'a>(&self, points: impl IntoIterator<Item = &'a P2>) -> f64 {
        if self.cells.is_empty() {
            return 0.0;
        }
        let mut visited = vec![false; self.cells.len()];
        for p in points {
            let cell = (
                ((p.x - self.origin.x) / self.cell_m).floor(),
                ((p.y - self.origin.y) / self.cell_m).floor(),
            );
            if cell.0 < 0.0 || cell.1 < 0.0 {
                continue;
            }
            let cell = (cell.0 as usize, cell.1 as usize);
            // Cells are sorted by (row, column).
            if let Ok(k) = self
                .cells
                .binary_search_by_key(&(cell.1, cell.0), |&(i, j)| (j, i))
            {
                visited[k] = true;
            }
        }
        visited.iter().filter(|v| **v).count() as f64 / self.cells.len() as f64
    }

    /// A random pose in free space: a random reachable cell, a random point in it that keeps the
    /// clearance, and a random heading. `None` if nothing is reachable.
    pub fn sample<R: Rng + ?Sized>(&self, world: &World, rng: &mut R) -> Option<Pose2> {
        if self.cells.is_empty() {
            return None;
        }
        for _ in 0..64 {
            let (i, j) = self.cells[rng.random_range(0..self.cells.len())];
            let p = P2::new(
                self.origin.x + (i as f64 + rng.random_range(0.0..1.0)) * self.cell_m,
                self.origin.y + (j as f64 + rng.random_range(0.0..1.0)) * self.cell_m,
            );
            if world
                .nearest_wall(&p)
                .is_some_and(|(d, _)| d >= self.clearance_m)
            {
                let h = rng.random_range(-std::f64::consts::PI..std::f64::consts::PI);
                return Some(Pose2::new(p.x, p.y, h));
            }
        }
        // Cell centres are always clear: fall back to one.
        let (i, j) = self.cells[rng.random_range(0..self.cells.len())];
        Some(Pose2::new(
            self.origin.x + (i as f64 + 0.5) * self.cell_m,
            self.origin.y + (j as f64 + 0.5) * self.cell_m,
            0.0,
        ))
    }
}
