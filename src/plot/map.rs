//! An occupancy-grid map as a picture under a world: free cells white, occupied ones dark grey,
//! unknown ones the light grey map_saver writes for them (205), one pixel per cell, cropped to
//! the part of the map the world's picture shows.

use crate::geom::P2;
use crate::world::occupancy::{Cell, OccupancyGrid};
use resvg::tiny_skia;

/// Grey levels of the picture's cells.
const FREE: u8 = 255;
const OCCUPIED: u8 = 64;
const UNKNOWN: u8 = 205;

/// A grey raster placed in the world: rows from the top, its lower-left corner at `corner`, its
/// sides along the map's axes turned by `yaw_rad`.
#[derive(Debug, Clone, PartialEq)]
pub struct Backdrop {
    /// Grey values, rows from the top.
    pub pixels: Vec<u8>,
    /// Pixels per row.
    pub width_px: usize,
    /// Rows.
    pub height_px: usize,
    /// The lower-left corner, metres.
    pub corner: P2,
    /// The width, metres.
    pub width_m: f64,
    /// The height, metres.
    pub height_m: f64,
    /// The rotation about the corner, radians counter-clockwise.
    pub yaw_rad: f64,
}

impl Backdrop {
    /// The cells of `grid` that cover the box `lo..hi` (world coordinates); `None` if none does.
    pub fn from_grid(grid: &OccupancyGrid, lo: P2, hi: P2) -> Option<Self> {
        let corners = [
            grid.to_grid(&lo),
            grid.to_grid(&hi),
            grid.to_grid(&P2::new(lo.x, hi.y)),
            grid.to_grid(&P2::new(hi.x, lo.y)),
        ];
        let (mut x0, mut y0, mut x1, mut y1) = (f64::MAX, f64::MAX, f64::MIN, f64::MIN);
        for (x, y) in corners {
            (x0, y0, x1, y1) = (x0.min(x), y0.min(y), x1.max(x), y1.max(y));
        }
        let clamp = |v: f64, n: usize| v.clamp(0.0, n as f64) as usize;
        let (x0, x1) = (clamp(x0.floor(), grid.width), clamp(x1.ceil(), grid.width));
        let (y0, y1) = (
            clamp(y0.floor(), grid.height),
            clamp(y1.ceil(), grid.height),
        );
        if x1 <= x0 || y1 <= y0 {
            return None;
        }
        let (w, h) = (x1 - x0, y1 - y0);
        let mut pixels = Vec::with_capacity(w * h);
        for row in (y0..y1).rev() {
            pixels.extend((x0..x1).map(|x| match grid.at(x, row) {
                Cell::Free => FREE,
                Cell::Occupied => OCCUPIED,
                Cell::Unknown => UNKNOWN,
            }));
        }
        Some(Self {
            pixels,
            width_px: w,
            height_px: h,
            corner: grid.to_world(x0 as f64, y0 as f64),
            width_m: w as f64 * grid.resolution_m,
            height_m: h as f64 * grid.resolution_m,
            yaw_rad: grid.yaw_rad,
        })
    }

    /// The raster as a greyscale PNG file's bytes.
    pub fn png(&self) -> Result<Vec<u8>, String> {
        let mut out = Vec::new();
        let mut enc = png::Encoder::new(&mut out, self.width_px as u32, self.height_px as u32);
        enc.set_color(png::ColorType::Grayscale);
        enc.set_depth(png::BitDepth::Eight);
        let mut writer = enc.write_header().map_err(|e| e.to_string())?;
        writer
            .write_image_data(&self.pixels)
            .map_err(|e| e.to_string())?;
        writer.finish().map_err(|e| e.to_string())?;
        Ok(out)
    }

    /// The raster as a pixmap, for drawing under a PNG rendering.
    pub fn pixmap(&self) -> Option<tiny_skia::Pixmap> {
        let rgba: Vec<u8> = self.pixels.iter().flat_map(|&g| [g, g, g, 255]).collect();
        let size = tiny_skia::IntSize::from_wh(self.width_px as u32, self.height_px as u32)?;
        tiny_skia::Pixmap::from_vec(rgba, size)
    }
}
