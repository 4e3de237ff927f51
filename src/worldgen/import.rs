//! A world from an occupancy-grid map (ROS map_server, nav2 map_saver): the free space the robot
//! lives in, its boundary traced along the cells' edges, wall segments fitted to it with the
//! project's line fitting, and starts and a goal placed in it.
//!
//! 1. The grid is made as map_server makes it ([`crate::world::occupancy`]).
//! 2. Specks are dropped: occupied regions (8-connected) whose bounding box is smaller than the
//!    minimum obstacle on both sides become free, as the noise of a scan-built map they mostly
//!    are.
//! 3. The robot's region is the largest 4-connected region of free cells; free cells elsewhere
//!    (pockets inside walls, rays that leaked through a window) are dropped.
//! 4. Its boundary is traced (holes too: pillars, furniture) and walls are fitted to it. Where
//!    it meets unknown cells (or the map's edge), [`UnknownCells::Close`] makes walls too, so that
//!    the robot cannot leave the known map; [`UnknownCells::Open`] leaves those stretches open.
//! 5. Starts and the goal go into the region, keeping the robot's clearance ([`super::place`]).

use super::place::{Cells, GOAL_RADII, Landmarks, NO_CELL, PlaceConfig, START_MARGIN_M, place};
use super::trace::{Edge, boundary_loops, components, distance_to_outside};
use super::wall_fit::{Chain, FittedWall, WallFit, fit_chain};
use crate::error::{Error, Result};
use crate::world::file::MAX_COORDINATE_M;
use crate::world::map_yaml::MapMeta;
use crate::world::occupancy::{Cell, CellCounts, OccupancyGrid};
use crate::world::{Goal, Wall, World};
use serde::Serialize;
use std::path::Path;

/// The default fit tolerance, in cells: five sigmas of cell quantisation (see
/// `wall_fit.rs`); a wall then lies within a cell and a half of every boundary cell it
/// stands for.
pub const TOLERANCE_CELLS: f64 = 1.5;
/// The default minimum wall length, in cells.
pub const MIN_WALL_CELLS: f64 = 3.0;
/// The default minimum obstacle, in cells: occupied regions smaller than this on both sides are
/// specks.
pub const MIN_OBSTACLE_CELLS: f64 = 3.0;

/// What becomes of the free space's boundary with unknown cells.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum UnknownCells {
    /// Walls close the free space off where it meets unknown cells.
    #[default]
    Close,
    /// Only occupied cells make walls: where free space meets unknown cells, the world is open.
    Open,
}

/// How a map is imported. Lengths default to multiples of the map's resolution.
#[derive(Debug, Clone, PartialEq)]
pub struct ImportConfig {
    /// Fit tolerance, metres (default [`TOLERANCE_CELLS`] cells).
    pub tolerance_m: Option<f64>,
    /// Shortest wall, metres (default [`MIN_WALL_CELLS`] cells).
    pub min_wall_m: Option<f64>,
    /// Smallest obstacle kept, metres (default [`MIN_OBSTACLE_CELLS`] cells).
    pub min_obstacle_m: Option<f64>,
    /// What the boundary with unknown cells becomes.
    pub unknown: UnknownCells,
    /// Which walls are landmarks.
    pub landmarks: Landmarks,
    /// How many starts.
    pub starts: usize,
    /// The goal; `None` chooses one far from the starts.
    pub goal: Option<Goal>,
    /// The radius of a chosen goal, metres (default [`GOAL_RADII`] robot radii).
    pub goal_radius_m: Option<f64>,
    /// The robot's radius, metres.
    pub robot_radius_m: f64,
    /// The world's name (default: the map file's name).
    pub name: Option<String>,
}

impl Default for ImportConfig {
    fn default() -> Self {
        Self {
            tolerance_m: None,
            min_wall_m: None,
            min_obstacle_m: None,
            unknown: UnknownCells::default(),
            landmarks: Landmarks::default(),
            starts: super::place::DEFAULT_STARTS,
            goal: None,
            goal_radius_m: None,
            robot_radius_m: crate::world::file::DEFAULT_ROBOT_RADIUS_M,
            name: None,
        }
    }
}

/// What an import kept, dropped and how well the walls fit.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ImportReport {
    /// The map's YAML file.
    pub map: String,
    /// Cells per row and rows.
    pub size_cells: [usize; 2],
    /// Metres per cell.
    pub resolution_m: f64,
    /// The grid's cells by kind, as map_server reads them.
    pub cells: CellCounts,
    /// The settings used, metres.
    pub tolerance_m: f64,
    /// Shortest wall, metres.
    pub min_wall_m: f64,
    /// Smallest obstacle kept, metres.
    pub min_obstacle_m: f64,
    /// What the boundary with unknown cells became.
    pub unknown: UnknownCells,
    /// Occupied regions dropped as specks, and their cells.
    pub specks_dropped: usize,
    /// Cells of the dropped specks.
    pub speck_cells_dropped: usize,
    /// Free regions other than the robot's, dropped, and their cells.
    pub free_regions_dropped: usize,
    /// Cells of the dropped free regions.
    pub free_cells_dropped: usize,
    /// Cells of the robot's region.
    pub region_cells: usize,
    /// Unknown cells, none of which is free space or a wall; the ones on the region's boundary
    /// are closed off with walls ([`UnknownCells::Close`]) or left open.
    pub unknown_cells: usize,
    /// Unit edges of the region's boundary that face unknown cells or the map's edge.
    pub boundary_edges_facing_unknown: usize,
    /// Unit edges of the region's boundary, all told.
    pub boundary_edges: usize,
    /// Walls kept.
    pub walls: usize,
    /// Of them, walls that mostly face unknown cells (closing the map off).
    pub walls_facing_unknown: usize,
    /// Boundary stretches too short for a wall, dropped (open mode only).
    pub boundary_points_without_wall: usize,
    /// The largest distance of a boundary point (an edge's midpoint) from its wall, metres.
    pub fit_max_m: f64,
    /// The root mean square of those distances, metres.
    pub fit_rms_m: f64,
    /// Starts placed.
    pub starts: usize,
    /// Keys of the YAML that map_server does not read, ignored.
    pub ignored_keys: Vec<String>,
}

/// Imports the map whose YAML file is `yaml`.
pub fn import(yaml: &Path, config: &ImportConfig) -> Result<(World, ImportReport)> {
    let (meta, grid) = crate::world::occupancy::load(yaml)?;
    import_grid(&meta, &grid, config)
}

/// A checked length setting: the value given or the default in cells.
fn length(
    v: Option<f64>,
    cells: f64,
    resolution_m: f64,
    field: &str,
    zero_ok: bool,
) -> Result<f64> {
    let v = v.unwrap_or(cells * resolution_m);
    if v.is_finite() && (v > 0.0 || (zero_ok && v == 0.0)) && v <= MAX_COORDINATE_M {
        Ok(v)
    } else {
        Err(Error::config(
            field,
            format!(
                "{v}; expected a {} length in metres",
                if zero_ok { "non-negative" } else { "positive" }
            ),
        ))
    }
}

/// Imports a grid read from `meta`.
pub fn import_grid(
    meta: &MapMeta,
    grid: &OccupancyGrid,
    config: &ImportConfig,
) -> Result<(World, ImportReport)> {
    let res = grid.resolution_m;
    let tolerance_m = length(
        config.tolerance_m,
        TOLERANCE_CELLS,
        res,
        "import.tolerance_m",
        false,
    )?;
    let min_wall_m = length(
        config.min_wall_m,
        MIN_WALL_CELLS,
        res,
        "import.min_wall_m",
        true,
    )?;
    let min_obstacle_m = length(
        config.min_obstacle_m,
        MIN_OBSTACLE_CELLS,
        res,
        "import.min_obstacle_m",
        true,
    )?;
    let robot_radius_m = config.robot_radius_m;
    if !(robot_radius_m.is_finite() && robot_radius_m > 0.0) {
        return Err(Error::config(
            "import.robot_radius_m",
            format!("{robot_radius_m}; expected a positive radius in metres"),
        ));
    }
    check_extent(meta, grid)?;
    let (w, h) = (grid.width, grid.height);

    // Specks: occupied regions smaller than the minimum obstacle become free.
    let occupied: Vec<bool> = grid.cells.iter().map(|&c| c == Cell::Occupied).collect();
    let (label, comps) = components(w, h, &occupied, true);
    let speck: Vec<bool> = comps
        .iter()
        .map(|c| (c.extent_cells() as f64) * res < min_obstacle_m)
        .collect();
    let mut free: Vec<bool> = grid.cells.iter().map(|&c| c == Cell::Free).collect();
    for (k, &l) in label.iter().enumerate() {
        if l != super::trace::NONE && speck[l as usize] {
            free[k] = true;
        }
    }
    let specks_dropped = speck.iter().filter(|s| **s).count();
    let speck_cells_dropped = comps
        .iter()
        .zip(&speck)
        .filter(|(_, s)| **s)
        .map(|(c, _)| c.cells)
        .sum();

    // The robot's region: the largest free region.
    let (label, comps) = components(w, h, &free, false);
    let Some(main) =
        (0..comps.len()).max_by(|&a, &b| comps[a].cells.cmp(&comps[b].cells).then(b.cmp(&a)))
    else {
        return Err(Error::invalid(
            &meta.image,
            "pixels",
            format!(
                "no free cell (free_thresh {}, negate {}); expected a map with free space",
                meta.free_thresh,
                u8::from(meta.negate)
            ),
        ));
    };
    let region: Vec<bool> = label.iter().map(|&l| l == main as u32).collect();
    let region_cells = comps[main].cells;

    // Its boundary, fitted.
    let loops = boundary_loops(w, h, &region);
    let faces_unknown = |e: &Edge| e.outside.is_none_or(|k| grid.cells[k] == Cell::Unknown);
    let fit = WallFit {
        tolerance_m,
        min_wall_m,
        resolution_m: res,
    };
    let to_world = |x: f64, y: f64| grid.to_world(x, y);
    let mut fitted: Vec<FittedWall> = Vec::new();
    let (mut edges, mut edges_unknown, mut without_wall) = (0, 0, 0);
    for lp in &loops {
        edges += lp.len();
        let unknown = lp.iter().filter(|e| faces_unknown(e)).count();
        edges_unknown += unknown;
        if config.unknown == UnknownCells::Close || unknown == 0 {
            fitted.extend(fit_chain(
                Chain::new(lp, true, to_world, faces_unknown),
                &fit,
            ));
            continue;
        }
        for stretch in occupied_stretches(lp, &faces_unknown) {
            let before = fitted.len();
            fitted.extend(fit_chain(
                Chain::new(&stretch, false, to_world, faces_unknown),
                &fit,
            ));
            if fitted.len() == before {
                without_wall += stretch.len();
            }
        }
    }
    if fitted.is_empty() {
        return Err(Error::invalid(
            &meta.yaml,
            "-",
            "the free space has no boundary with occupied cells to fit walls to; expected a map \
             with walls (or import with unknown cells closed off)",
        ));
    }
    let errors: Vec<f64> = fitted
        .iter()
        .flat_map(|f| f.errors_m.iter().copied())
        .collect();
    let fit_max_m = errors.iter().copied().fold(0.0, f64::max);
    let fit_rms_m = (errors.iter().map(|e| e * e).sum::<f64>() / errors.len().max(1) as f64).sqrt();
    let mut walls: Vec<Wall> = fitted
        .iter()
        .map(|f| Wall {
            segment: f.segment,
            landmark: None,
            color: None,
        })
        .collect();
    config.landmarks.apply(&mut walls);

    // Starts and goal: region cells whose centres keep the clearance from the boundary, by more
    // than the walls can be off it.
    let dist = distance_to_outside(w, h, &region);
    let need_m = robot_radius_m + START_MARGIN_M + fit_max_m;
    let half_diagonal = std::f64::consts::FRAC_1_SQRT_2;
    let mut index = vec![NO_CELL; w * h];
    let mut cells = Cells {
        cell_m: res,
        ..Cells::default()
    };
    for k in 0..w * h {
        if region[k] && (dist[k] - half_diagonal) * res >= need_m {
            index[k] = cells.centers.len() as u32;
            cells
                .centers
                .push(grid.to_world((k % w) as f64 + 0.5, (k / w) as f64 + 0.5));
        }
    }
    cells.adj = vec![[NO_CELL; 4]; cells.centers.len()];
    for k in 0..w * h {
        let a = index[k];
        if a == NO_CELL {
            continue;
        }
        let (x, y) = (k % w, k / w);
        if x + 1 < w && index[k + 1] != NO_CELL {
            cells.adj[a as usize][0] = index[k + 1];
            cells.adj[index[k + 1] as usize][2] = a;
        }
        if y + 1 < h && index[k + w] != NO_CELL {
            cells.adj[a as usize][1] = index[k + w];
            cells.adj[index[k + w] as usize][3] = a;
        }
    }
    let place_config = PlaceConfig {
        starts: config.starts,
        goal: config.goal.clone(),
        goal_radius_m: config.goal_radius_m.unwrap_or(GOAL_RADII * robot_radius_m),
        robot_radius_m,
    };
    let (starts, goal) = place(&walls, &cells, &place_config, "import.goal")?;

    let name = config.name.clone().unwrap_or_else(|| {
        meta.yaml
            .file_stem()
            .map_or_else(|| "map".to_owned(), |s| s.to_string_lossy().into_owned())
    });
    let walls_facing_unknown = fitted.iter().filter(|f| f.faces_unknown).count();
    let description = format!(
        "Imported from {} ({w} x {h} cells of {res} m): {} walls fitted within {tolerance_m:.4} m \
         (max {fit_max_m:.3} m, RMS {fit_rms_m:.3} m off the traced boundary), {} of them closing \
         the map at unknown cells; {specks_dropped} specks and {} free cells outside the robot's \
         region dropped.",
        meta.yaml
            .file_name()
            .map_or_else(String::new, |s| s.to_string_lossy().into_owned()),
        walls.len(),
        walls_facing_unknown,
        free.iter().filter(|f| **f).count() - region_cells,
    );
    let world = World {
        name,
        description,
        wall_height_m: crate::world::file::DEFAULT_WALL_HEIGHT_M,
        wall_thickness_m: crate::world::file::DEFAULT_WALL_THICKNESS_M,
        robot_radius_m,
        walls,
        starts,
        goal,
    };
    let report = ImportReport {
        map: meta.yaml.display().to_string(),
        size_cells: [w, h],
        resolution_m: res,
        cells: grid.counts(),
        tolerance_m,
        min_wall_m,
        min_obstacle_m,
        unknown: config.unknown,
        specks_dropped,
        speck_cells_dropped,
        free_regions_dropped: comps.len() - 1,
        free_cells_dropped: comps
            .iter()
            .enumerate()
            .filter(|(i, _)| *i != main)
            .map(|(_, c)| c.cells)
            .sum(),
        region_cells,
        unknown_cells: grid.counts().unknown,
        boundary_edges_facing_unknown: edges_unknown,
        boundary_edges: edges,
        walls: world.walls.len(),
        walls_facing_unknown,
        boundary_points_without_wall: without_wall,
        fit_max_m,
        fit_rms_m,
        starts: world.starts.len(),
        ignored_keys: meta.ignored_keys.clone(),
    };
    Ok((world, report))
}

/// The map must fit the world format's coordinate range.
fn check_extent(meta: &MapMeta, grid: &OccupancyGrid) -> Result<()> {
    let corners = [
        grid.to_world(0.0, 0.0),
        grid.to_world(grid.width as f64, 0.0),
        grid.to_world(0.0, grid.height as f64),
        grid.to_world(grid.width as f64, grid.height as f64),
    ];
    if corners
        .iter()
        .any(|p| p.x.abs() > MAX_COORDINATE_M || p.y.abs() > MAX_COORDINATE_M)
    {
        return Err(Error::invalid(
            &meta.yaml,
            "origin",
            format!(
                "the map ({} x {} cells of {} m from ({}, {})) reaches beyond +-{MAX_COORDINATE_M:e} \
                 m; expected a map within the world format's range",
                grid.width, grid.height, grid.resolution_m, meta.origin_m[0], meta.origin_m[1]
            ),
        ));
    }
    Ok(())
}

/// The maximal stretches of a loop whose edges face occupied cells, each in loop order (a
/// stretch may run across the loop's start).
fn occupied_stretches(lp: &[Edge], faces_unknown: &impl Fn(&Edge) -> bool) -> Vec<Vec<Edge>> {
    let n = lp.len();
    let Some(open) = (0..n).find(|&k| faces_unknown(&lp[k])) else {
        return vec![lp.to_vec()];
    };
    let mut out = Vec::new();
    let mut cur = Vec::new();
    for k in 1..=n {
        let e = lp[(open + k) % n];
        if faces_unknown(&e) {
            if !cur.is_empty() {
                out.push(std::mem::take(&mut cur));
            }
        } else {
            cur.push(e);
        }
    }
    if !cur.is_empty() {
        out.push(cur);
    }
    out
}
