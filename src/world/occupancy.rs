//! An occupancy grid as ROS map_server makes it from a map's YAML and image: every cell free,
//! occupied or unknown.
//!
//! The rules are nav2_map_server's `loadMapFromFile` (navigation2,
//! `nav2_map_server/src/map_io.cpp`, commit a3a97043e), as the ROS map_server wiki documents them:
//! a pixel's shade `s` in [0, 1] (its grey value over the largest value; colour pixels averaged
//! over their channels) has occupancy `p = 1 - s`, or `p = s` with `negate`; then
//!
//! - trinary and scale: `p >= occupied_thresh` is occupied, `p <= free_thresh` free, anything
//!   between unknown; a pixel that is not fully opaque is unknown. (Scale mode gives the cells
//!   between the thresholds costs from 0 to 100; a wall is there or not, so for qnav they are
//!   unknown as in trinary mode.)
//! - raw: the 8-bit grey value is the occupancy in percent; values above 100 are unknown, and
//!   the thresholds classify the rest (`negate` and transparency do not apply, as in nav2).
//!
//! The image's first row is the map's top: the grid's row 0 is the image's last row, and the
//! lower-left corner of cell (0, 0) is at `origin`, the map turned by the origin's yaw about it.

use super::map_image::{self, MapImage};
use super::map_yaml::{self, MapMeta, MapMode};
use crate::error::Result;
use crate::geom::{P2, V2};
use std::path::Path;

/// What a cell of the map is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Cell {
    /// Free space.
    Free,
    /// An obstacle.
    Occupied,
    /// Not known to be either.
    Unknown,
}

/// An occupancy grid: rows from the bottom, `cells[row * width + column]`.
#[derive(Debug, Clone, PartialEq)]
pub struct OccupancyGrid {
    /// Cells per row.
    pub width: usize,
    /// Rows.
    pub height: usize,
    /// Metres per cell.
    pub resolution_m: f64,
    /// The lower-left corner of cell (0, 0), metres.
    pub origin_m: [f64; 2],
    /// The grid's rotation about its origin, radians counter-clockwise.
    pub yaw_rad: f64,
    /// The cells.
    pub cells: Vec<Cell>,
}

/// How many cells of each kind a grid has.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, serde::Serialize)]
pub struct CellCounts {
    /// Free cells.
    pub free: usize,
    /// Occupied cells.
    pub occupied: usize,
    /// Unknown cells.
    pub unknown: usize,
}

/// Reads a map: its YAML, its image, and the grid they make.
pub fn load(yaml: &Path) -> Result<(MapMeta, OccupancyGrid)> {
    let meta = map_yaml::load(yaml)?;
    let image = map_image::load(&meta.image).map_err(|e| match e {
        crate::error::Error::Io { path, source } => crate::error::Error::invalid(
            yaml,
            "image",
            format!(
                "{} cannot be read ({source}); expected the map's image there (a relative image \
                 is found beside the YAML file)",
                path.display()
            ),
        ),
        e => e,
    })?;
    let grid = OccupancyGrid::from_image(&meta, &image);
    Ok((meta, grid))
}

impl OccupancyGrid {
    /// The grid map_server makes of `image` with the settings of `meta`.
    pub fn from_image(meta: &MapMeta, image: &MapImage) -> Self {
        let (w, h) = (image.width, image.height);
        let max = f64::from(image.maxval);
        let classify = |p: f64| {
            if p >= meta.occupied_thresh {
                Cell::Occupied
            } else if p <= meta.free_thresh {
                Cell::Free
            } else {
                Cell::Unknown
            }
        };
        let cell = |k: usize| {
            let s = f64::from(image.shade[k]) / max;
            match meta.mode {
                MapMode::Trinary | MapMode::Scale => {
                    if image.opaque.as_ref().is_some_and(|o| !o[k]) {
                        return Cell::Unknown;
                    }
                    classify(if meta.negate { s } else { 1.0 - s })
                }
                MapMode::Raw => {
                    let v = (s * 255.0).round();
                    if v <= 100.0 {
                        classify(v / 100.0)
                    } else {
                        Cell::Unknown
                    }
                }
            }
        };
        let mut cells = Vec::with_capacity(w * h);
        for row in 0..h {
            let top = (h - 1 - row) * w;
            cells.extend((top..top + w).map(cell));
        }
        Self {
            width: w,
            height: h,
            resolution_m: meta.resolution_m,
            origin_m: meta.origin_m,
            yaw_rad: meta.origin_yaw_rad,
            cells,
        }
    }

    /// The cell at column `x`, row `y`.
    pub fn at(&self, x: usize, y: usize) -> Cell {
        self.cells[y * self.width + x]
    }

    /// The world point at grid coordinates (`x`, `y`) in cells from the origin corner: cell
    /// (i, j)'s centre is at (i + 0.5, j + 0.5).
    pub fn to_world(&self, x: f64, y: f64) -> P2 {
        let (c, s) = (self.yaw_rad.cos(), self.yaw_rad.sin());
        let v = V2::new(x, y) * self.resolution_m;
        P2::new(
            self.origin_m[0] + c * v.x - s * v.y,
            self.origin_m[1] + s * v.x + c * v.y,
        )
    }

    /// The grid coordinates of a world point (the inverse of [`OccupancyGrid::to_world`]).
    pub fn to_grid(&self, p: &P2) -> (f64, f64) {
        let (c, s) = (self.yaw_rad.cos(), self.yaw_rad.sin());
        let (dx, dy) = (p.x - self.origin_m[0], p.y - self.origin_m[1]);
        (
            (c * dx + s * dy) / self.resolution_m,
            (-s * dx + c * dy) / self.resolution_m,
        )
    }

    /// How many cells of each kind the grid has.
    pub fn counts(&self) -> CellCounts {
        let mut n = CellCounts::default();
        for c in &self.cells {
            match c {
                Cell::Free => n.free += 1,
                Cell::Occupied => n.occupied += 1,
                Cell::Unknown => n.unknown += 1,
            }
        }
        n
    }
}
