//! A grid layout of a generated world: columns and rows of whole centimetres, each cell solid or
//! part of a region (a room, a corridor, a maze cell), and the openings between regions (doors,
//! maze passages). Its walls are the cell edges between different regions (solid and the outside
//! count as regions of their own), except the openings, merged into straight walls that end where
//! another wall meets them.

use crate::geom::{P2, Segment2};
use std::collections::BTreeSet;

/// A solid cell (a block, or outside).
pub(super) const SOLID: u32 = u32::MAX;

/// Columns and rows, cells and openings.
#[derive(Debug, Clone)]
pub(super) struct Layout {
    /// Column widths, centimetres.
    pub cols_cm: Vec<u32>,
    /// Row heights, centimetres.
    pub rows_cm: Vec<u32>,
    /// Each cell's region (`cells[row * columns + column]`), or [`SOLID`].
    pub cells: Vec<u32>,
    /// Open edges between neighbouring cells of different regions: (cell, cell), the smaller
    /// index first.
    pub open: BTreeSet<(usize, usize)>,
}

impl Layout {
    /// A layout of free cells, all of region 0, with no openings.
    pub fn new(cols_cm: Vec<u32>, rows_cm: Vec<u32>) -> Self {
        let n = cols_cm.len() * rows_cm.len();
        Self {
            cols_cm,
            rows_cm,
            cells: vec![0; n],
            open: BTreeSet::new(),
        }
    }

    /// Columns.
    pub fn nx(&self) -> usize {
        self.cols_cm.len()
    }

    /// Rows.
    pub fn ny(&self) -> usize {
        self.rows_cm.len()
    }

    /// The cell index of column `i`, row `j`.
    pub fn at(&self, i: usize, j: usize) -> usize {
        j * self.nx() + i
    }

    /// Opens the edge between two neighbouring cells.
    pub fn open_between(&mut self, a: usize, b: usize) {
        self.open.insert((a.min(b), a.max(b)));
    }

    /// The region of column `i`, row `j`; [`SOLID`] outside the grid.
    fn region(&self, i: isize, j: isize) -> u32 {
        if i < 0 || j < 0 || i as usize >= self.nx() || j as usize >= self.ny() {
            SOLID
        } else {
            self.cells[self.at(i as usize, j as usize)]
        }
    }

    /// Whether a wall stands between the cells (i1, j1) and (i2, j2) (one may be outside).
    fn wall_between(&self, i1: isize, j1: isize, i2: isize, j2: isize) -> bool {
        let (a, b) = (self.region(i1, j1), self.region(i2, j2));
        if a == b {
            return false;
        }
        let inside = |i: isize, j: isize| {
            (i >= 0 && j >= 0 && (i as usize) < self.nx() && (j as usize) < self.ny())
                .then(|| self.at(i as usize, j as usize))
        };
        match (inside(i1, j1), inside(i2, j2)) {
            (Some(p), Some(q)) => !self.open.contains(&(p.min(q), p.max(q))),
            _ => true,
        }
    }

    /// Grid line positions, metres: the columns' left edges and the last right edge.
    fn lines(sizes: &[u32]) -> Vec<f64> {
        let mut at = vec![0u32];
        for s in sizes {
            at.push(at[at.len() - 1] + s);
        }
        at.into_iter().map(|cm| f64::from(cm) / 100.0).collect()
    }

    /// The walls, as straight segments: vertical ones column line by column line, then
    /// horizontal ones row line by row line.
    pub fn walls(&self) -> Vec<Segment2> {
        let (nx, ny) = (self.nx() as isize, self.ny() as isize);
        let xs = Self::lines(&self.cols_cm);
        let ys = Self::lines(&self.rows_cm);
        // Unit edges: vertical on column line i between rows j and j + 1; horizontal on row line
        // j between columns i and i + 1.
        let v = |i: isize, j: isize| j >= 0 && j < ny && self.wall_between(i - 1, j, i, j);
        let h = |i: isize, j: isize| i >= 0 && i < nx && self.wall_between(i, j - 1, i, j);
        // A grid point where a wall comes in from the side ends the walls through it.
        let crossed_v = |i: isize, j: isize| h(i - 1, j) || h(i, j);
        let crossed_h = |i: isize, j: isize| v(i, j - 1) || v(i, j);
        let mut out = Vec::new();
        for i in 0..=nx {
            let mut start: Option<isize> = None;
            for j in 0..=ny {
                let on = v(i, j);
                if let Some(s) = start
                    && (!on || crossed_v(i, j))
                {
                    out.push(Segment2::new(
                        P2::new(xs[i as usize], ys[s as usize]),
                        P2::new(xs[i as usize], ys[j as usize]),
                    ));
                    start = None;
                }
                if on && start.is_none() {
                    start = Some(j);
                }
            }
        }
        for j in 0..=ny {
            let mut start: Option<isize> = None;
            for i in 0..=nx {
                let on = h(i, j);
                if let Some(s) = start
                    && (!on || crossed_h(i, j))
                {
                    out.push(Segment2::new(
                        P2::new(xs[s as usize], ys[j as usize]),
                        P2::new(xs[i as usize], ys[j as usize]),
                    ));
                    start = None;
                }
                if on && start.is_none() {
                    start = Some(i);
                }
            }
        }
        out
    }

    /// Whether a point lies in a free cell (not solid, not outside).
    pub fn is_free(&self, p: &P2) -> bool {
        let find = |sizes: &[u32], v: f64| {
            let lines = Self::lines(sizes);
            (v >= 0.0 && v < lines[lines.len() - 1]).then(|| lines.partition_point(|&x| x <= v) - 1)
        };
        match (find(&self.cols_cm, p.x), find(&self.rows_cm, p.y)) {
            (Some(i), Some(j)) => self.cells[self.at(i, j)] != SOLID,
            _ => false,
        }
    }

    /// The size, metres.
    pub fn size_m(&self) -> (f64, f64) {
        let sum = |v: &[u32]| f64::from(v.iter().sum::<u32>()) / 100.0;
        (sum(&self.cols_cm), sum(&self.rows_cm))
    }
}
