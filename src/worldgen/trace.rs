//! Grid topology for importing maps: connected components of cells, the boundary loops of a
//! region along the cells' edges, and each cell's distance to the region's outside.

/// A connected set of cells.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) struct Component {
    /// Its cells.
    pub cells: usize,
    /// Its bounding box in cells, columns and rows inclusive: (min x, min y, max x, max y).
    pub bbox: (usize, usize, usize, usize),
}

impl Component {
    /// The larger side of its bounding box, cells.
    pub fn extent_cells(&self) -> usize {
        let (x0, y0, x1, y1) = self.bbox;
        (x1 - x0 + 1).max(y1 - y0 + 1)
    }
}

/// No component (a cell that is not a member).
pub(super) const NONE: u32 = u32::MAX;

/// The components of the cells with `member[k]`, 4-connected or (`eight`) 8-connected, numbered
/// in the order of their first cell (rows from the bottom, columns from the left), with each
/// cell's component or [`NONE`].
pub(super) fn components(
    width: usize,
    height: usize,
    member: &[bool],
    eight: bool,
) -> (Vec<u32>, Vec<Component>) {
    let mut label = vec![NONE; member.len()];
    let mut comps = Vec::new();
    let mut stack = Vec::new();
    for start in 0..member.len() {
        if !member[start] || label[start] != NONE {
            continue;
        }
        let id = comps.len() as u32;
        let mut c = Component {
            cells: 0,
            bbox: (start % width, start / width, start % width, start / width),
        };
        label[start] = id;
        stack.push(start);
        while let Some(k) = stack.pop() {
            let (x, y) = (k % width, k / width);
            c.cells += 1;
            c.bbox = (
                c.bbox.0.min(x),
                c.bbox.1.min(y),
                c.bbox.2.max(x),
                c.bbox.3.max(y),
            );
            for (dx, dy) in NEIGHBOURS[..if eight { 8 } else { 4 }].iter().copied() {
                let (nx, ny) = (x as isize + dx, y as isize + dy);
                if nx < 0 || ny < 0 || nx >= width as isize || ny >= height as isize {
                    continue;
                }
                let n = ny as usize * width + nx as usize;
                if member[n] && label[n] == NONE {
                    label[n] = id;
                    stack.push(n);
                }
            }
        }
        comps.push(c);
    }
    (label, comps)
}

/// The 4 edge neighbours, then the 4 corner neighbours.
const NEIGHBOURS: [(isize, isize); 8] = [
    (1, 0),
    (0, 1),
    (-1, 0),
    (0, -1),
    (1, 1),
    (-1, 1),
    (-1, -1),
    (1, -1),
];

/// One unit edge of a region's boundary, directed so that the region lies on its left.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) struct Edge {
    /// Its start, a cell corner in grid coordinates (column, row).
    pub from: (usize, usize),
    /// Its direction: 0 +x, 1 +y, 2 -x, 3 -y.
    pub dir: u8,
    /// The cell outside the region across it, or `None` beyond the grid's edge.
    pub outside: Option<usize>,
}

impl Edge {
    /// Its direction as a unit step.
    pub fn step(&self) -> (f64, f64) {
        match self.dir {
            0 => (1.0, 0.0),
            1 => (0.0, 1.0),
            2 => (-1.0, 0.0),
            _ => (0.0, -1.0),
        }
    }

    /// Its midpoint, grid coordinates.
    pub fn midpoint(&self) -> (f64, f64) {
        let (dx, dy) = self.step();
        (self.from.0 as f64 + 0.5 * dx, self.from.1 as f64 + 0.5 * dy)
    }

    /// Its end, grid coordinates.
    pub fn end(&self) -> (f64, f64) {
        let (dx, dy) = self.step();
        (self.from.0 as f64 + dx, self.from.1 as f64 + dy)
    }
}

/// The closed loops of edges between the cells with `inside[k]` and the rest (the grid's edge
/// included), region on the left: outer boundaries run counter-clockwise, holes clockwise. The
/// region is taken as 4-connected: where two region cells touch only at a corner, the loops keep
/// them apart. Loops come in the order of their first edge.
pub(super) fn boundary_loops(width: usize, height: usize, inside: &[bool]) -> Vec<Vec<Edge>> {
    let is_in = |x: isize, y: isize| {
        x >= 0
            && y >= 0
            && (x as usize) < width
            && (y as usize) < height
            && inside[y as usize * width + x as usize]
    };
    let cell = |x: isize, y: isize| {
        (x >= 0 && y >= 0 && (x as usize) < width && (y as usize) < height)
            .then(|| y as usize * width + x as usize)
    };
    let mut edges = Vec::new();
    for y in 0..height as isize {
        for x in 0..width as isize {
            if !is_in(x, y) {
                continue;
            }
            let (ux, uy) = (x as usize, y as usize);
            if !is_in(x, y - 1) {
                edges.push(Edge {
                    from: (ux, uy),
                    dir: 0,
                    outside: cell(x, y - 1),
                });
            }
            if !is_in(x + 1, y) {
                edges.push(Edge {
                    from: (ux + 1, uy),
                    dir: 1,
                    outside: cell(x + 1, y),
                });
            }
            if !is_in(x, y + 1) {
                edges.push(Edge {
                    from: (ux + 1, uy + 1),
                    dir: 2,
                    outside: cell(x, y + 1),
                });
            }
            if !is_in(x - 1, y) {
                edges.push(Edge {
                    from: (ux, uy + 1),
                    dir: 3,
                    outside: cell(x - 1, y),
                });
            }
        }
    }
    // At most two edges leave a corner (two where region cells touch only there).
    let vertex = |p: (usize, usize)| p.1 * (width + 1) + p.0;
    let mut out = vec![[usize::MAX; 2]; (width + 1) * (height + 1)];
    for (i, e) in edges.iter().enumerate() {
        let slot = &mut out[vertex(e.from)];
        if slot[0] == usize::MAX {
            slot[0] = i;
        } else {
            slot[1] = i;
        }
    }
    let mut used = vec![false; edges.len()];
    let mut loops = Vec::new();
    for start in 0..edges.len() {
        if used[start] {
            continue;
        }
        let mut lp = Vec::new();
        let mut e = start;
        loop {
            used[e] = true;
            lp.push(edges[e]);
            let (ex, ey) = edges[e].end();
            let slot = out[vertex((ex as usize, ey as usize))];
            // Of two ways on, the left turn, which keeps diagonal region cells apart.
            let left = (edges[e].dir + 1) % 4;
            let next = match slot {
                [a, usize::MAX] => a,
                [a, b] => {
                    if edges[a].dir == left {
                        a
                    } else {
                        b
                    }
                }
            };
            if next == usize::MAX || used[next] {
                break;
            }
            e = next;
        }
        loops.push(lp);
    }
    loops
}

/// Each cell's distance, in cells, from its centre to the nearest centre of a cell outside the
/// region (beyond the grid's edge counts as outside): the exact Euclidean distance transform of
/// Felzenszwalb and Huttenlocher (Theory of Computing 8, 2012), 0 outside the region.
pub(super) fn distance_to_outside(width: usize, height: usize, inside: &[bool]) -> Vec<f64> {
    // One cell of outside all round.
    let (w, h) = (width + 2, height + 2);
    const FAR: f64 = 1e20;
    let mut f = vec![0.0; w * h];
    for y in 0..height {
        for x in 0..width {
            if inside[y * width + x] {
                f[(y + 1) * w + x + 1] = FAR;
            }
        }
    }
    let mut buf = Scratch::new(w.max(h));
    let mut line = vec![0.0; w.max(h)];
    for x in 0..w {
        for y in 0..h {
            line[y] = f[y * w + x];
        }
        buf.transform(&line[..h]);
        for y in 0..h {
            f[y * w + x] = buf.d[y];
        }
    }
    for y in 0..h {
        buf.transform(&f[y * w..(y + 1) * w]);
        f[y * w..(y + 1) * w].copy_from_slice(&buf.d[..w]);
    }
    let mut out = vec![0.0; width * height];
    for y in 0..height {
        for x in 0..width {
            out[y * width + x] = f[(y + 1) * w + x + 1].sqrt();
        }
    }
    out
}

/// The buffers of the one-dimensional squared distance transform.
struct Scratch {
    d: Vec<f64>,
    v: Vec<usize>,
    z: Vec<f64>,
}

impl Scratch {
    fn new(n: usize) -> Self {
        Self {
            d: vec![0.0; n],
            v: vec![0; n],
            z: vec![0.0; n + 1],
        }
    }

    /// `d[q] = min over p of (q - p)^2 + f[p]`: the lower envelope of parabolas.
    fn transform(&mut self, f: &[f64]) {
        let n = f.len();
        let (v, z) = (&mut self.v, &mut self.z);
        let mut k = 0;
        v[0] = 0;
        z[0] = f64::NEG_INFINITY;
        z[1] = f64::INFINITY;
        for q in 1..n {
            let fq = f[q] + (q * q) as f64;
            // z[0] is minus infinity, so k stays at or above 0.
            let mut s;
            loop {
                let p = v[k];
                s = (fq - (f[p] + (p * p) as f64)) / (2.0 * (q - p) as f64);
                if s > z[k] {
                    break;
                }
                k -= 1;
            }
            k += 1;
            v[k] = q;
            z[k] = s;
            z[k + 1] = f64::INFINITY;
        }
        let mut k = 0;
        for q in 0..n {
            while z[k + 1] < q as f64 {
                k += 1;
            }
            let p = v[k];
            let dq = q as f64 - p as f64;
            self.d[q] = dq * dq + f[p];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 3 x 2 block inside a 5 x 4 grid: one counter-clockwise loop of 10 edges; a 2 x 2 ring
    /// of cells round one hole: an outer loop and a clockwise hole loop; two cells that touch
    /// at a corner only: two loops.
    #[test]
    fn loops_go_round_blocks_holes_and_diagonal_cells() {
        let mut inside = vec![false; 20];
        for y in 1..3 {
            for x in 1..4 {
                inside[y * 5 + x] = true;
            }
        }
        let loops = boundary_loops(5, 4, &inside);
        assert_eq!(loops.len(), 1);
        assert_eq!(loops[0].len(), 10);
        assert_eq!(loops[0][0].from, (1, 1));
        let ring: Vec<bool> = (0..9).map(|k| k != 4).collect();
        let loops = boundary_loops(3, 3, &ring);
        assert_eq!(loops.iter().map(Vec::len).collect::<Vec<_>>(), [12, 4]);
        // The hole's loop turns clockwise: its first edge runs -x along the hole's bottom.
        assert_eq!((loops[1][0].from, loops[1][0].dir), ((2, 1), 2));
        let diagonal = [true, false, false, true];
        assert_eq!(boundary_loops(2, 2, &diagonal).len(), 2);
        let (_, comps) = components(2, 2, &diagonal, false);
        assert_eq!(comps.len(), 2);
        let (_, comps) = components(2, 2, &diagonal, true);
        assert_eq!(comps.len(), 1);
    }

    /// The distance transform against brute force on a grid with scattered outside cells.
    #[test]
    fn distance_transform_is_exact() {
        let (w, h) = (23, 17);
        let inside: Vec<bool> = (0..w * h).map(|k| (k * 7919) % 13 != 0).collect();
        let d = distance_to_outside(w, h, &inside);
        for y in 0..h {
            for x in 0..w {
                let mut best = f64::INFINITY;
                for yy in -1..=h as isize {
                    for xx in -1..=w as isize {
                        let out = xx < 0
                            || yy < 0
                            || xx >= w as isize
                            || yy >= h as isize
                            || !inside[yy as usize * w + xx as usize];
                        if out {
                            let (dx, dy) = (xx - x as isize, yy - y as isize);
                            best = best.min(((dx * dx + dy * dy) as f64).sqrt());
                        }
                    }
                }
                assert_eq!(d[y * w + x], best, "cell ({x}, {y})");
            }
        }
    }
}
