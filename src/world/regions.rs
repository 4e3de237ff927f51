//! Named regions of a world (`[[regions]]` in its file): corridors, curves, junctions and rooms,
//! each a simple polygon. They annotate a world for the measures of its evaluations (which
//! corridors a run visited, its path through each curve) and for pictures. A [`World`] does not
//! carry them: training, sensing and the simulator see the same world with or without them.

use super::World;
use crate::error::{Error, Result};
use crate::geom::{P2, Segment2, polygon_area, polygon_contains};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// What a region is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum RegionKind {
    /// A straight stretch of corridor between two curves or junctions.
    Corridor,
    /// A corner where a corridor turns, with no other way out.
    Curve,
    /// Where three or more corridors meet.
    Junction,
    /// A hall or room wider than a corridor.
    Room,
}

impl RegionKind {
    /// The name in a world file.
    pub fn name(self) -> &'static str {
        match self {
            RegionKind::Corridor => "corridor",
            RegionKind::Curve => "curve",
            RegionKind::Junction => "junction",
            RegionKind::Room => "room",
        }
    }

    /// The light fill a picture draws it in.
    pub fn fill(self) -> &'static str {
        match self {
            RegionKind::Corridor => "#9ecae1",
            RegionKind::Curve => "#fdae6b",
            RegionKind::Junction => "#a1d99b",
            RegionKind::Room => "#bcbddc",
        }
    }
}

/// One region.
#[derive(Debug, Clone, PartialEq)]
pub struct Region {
    /// Its name, unique in its world.
    pub name: String,
    /// What it is.
    pub kind: RegionKind,
    /// Vertices in order, metres.
    pub polygon: Vec<P2>,
}

impl Region {
    /// Whether `p` lies in the region (its boundary counts).
    pub fn contains(&self, p: &P2) -> bool {
        polygon_contains(&self.polygon, p)
    }

    /// Whether `p` lies in the region's interior, more than `margin_m` from its boundary.
    pub fn contains_inside(&self, p: &P2, margin_m: f64) -> bool {
        self.contains(p) && self.edges().all(|e| e.distance_to_point(p) > margin_m)
    }

    fn edges(&self) -> impl Iterator<Item = Segment2> + '_ {
        let n = self.polygon.len();
        (0..n).map(move |i| Segment2::new(self.polygon[i], self.polygon[(i + 1) % n]))
    }

    /// Area, square metres.
    pub fn area_m2(&self) -> f64 {
        polygon_area(&self.polygon).abs()
    }
}

/// The first of `regions` that holds `p` (regions only share boundaries).
pub fn region_of(regions: &[Region], p: &P2) -> Option<usize> {
    regions.iter().position(|r| r.contains(p))
}

/// A region as its file writes it.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RegionFile {
    name: String,
    kind: RegionKind,
    polygon: Vec<Vec<f64>>,
}

/// Regions smaller than this are refused as degenerate, square metres.
pub const MIN_REGION_AREA_M2: f64 = 1e-4;

/// Validates the regions of a world file against its `world`.
pub(super) fn validate(files: &[RegionFile], world: &World, path: &Path) -> Result<Vec<Region>> {
    let mut regions: Vec<Region> = Vec::with_capacity(files.len());
    for (i, f) in files.iter().enumerate() {
        let at = |field: &str| format!("regions[{i}].{field}");
        if f.name.trim().is_empty() {
            return Err(Error::invalid(path, at("name"), "empty; expected a name"));
        }
        super::checks::check_text(&f.name, false, path, &at("name"), "a name")?;
        if let Some(j) = regions.iter().position(|r| r.name == f.name) {
            return Err(Error::invalid(
                path,
                at("name"),
                format!(
                    "{:?} is already the name of regions[{j}]; expected each region's name once",
                    f.name
                ),
            ));
        }
        let mut polygon = Vec::with_capacity(f.polygon.len());
        for (k, p) in f.polygon.iter().enumerate() {
            let location = at(&format!("polygon[{k}]"));
            let p = super::checks::point(p, path, &location)?;
            if !world.on_map(&p) {
                let (lo, hi) = world.wall_bounds().unwrap_or((p, p));
                return Err(Error::invalid(
                    path,
                    location,
                    format!(
                        "({}, {}) is off the map; expected every vertex inside the walls' bounding \
                         box x {}..{}, y {}..{}",
                        p.x, p.y, lo.x, hi.x, lo.y, hi.y
                    ),
                ));
            }
            polygon.push(p);
        }
        let region = Region {
            name: f.name.clone(),
            kind: f.kind,
            polygon,
        };
        if region.polygon.len() < 3 || region.area_m2() < MIN_REGION_AREA_M2 {
            return Err(Error::invalid(
                path,
                at("polygon"),
                format!(
                    "{} points enclosing {:.3e} m^2; expected at least 3 points enclosing at least \
                     {MIN_REGION_AREA_M2:e} m^2",
                    region.polygon.len(),
                    region.area_m2()
                ),
            ));
        }
        if let Some((a, b)) = self_crossing(&region.polygon) {
            return Err(Error::invalid(
                path,
                at("polygon"),
                format!(
                    "its edges {a} and {b} cross; expected a simple polygon, vertices in order \
                     around it"
                ),
            ));
        }
        regions.push(region);
    }
    Ok(regions)
}

/// Two non-adjacent edges of `polygon` that meet, if any.
fn self_crossing(polygon: &[P2]) -> Option<(usize, usize)> {
    let n = polygon.len();
    let edge = |i: usize| Segment2::new(polygon[i], polygon[(i + 1) % n]);
    for i in 0..n {
        for j in i + 2..n {
            if i == 0 && j == n - 1 {
                continue;
            }
            if edge(i).intersects(&edge(j)) {
                return Some((i, j));
            }
        }
    }
    None
}

/// How well regions annotate a world's reachable free space.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cover {
    /// Share of the free space's sample points inside some region.
    pub covered: f64,
    /// Share of them inside two regions' interiors at once.
    pub overlapping: f64,
    /// Sample points (free space cells) counted.
    pub points: usize,
}

/// Samples the space a robot of `radius_m` reaches from the world's starts on a grid of `cell_m`
/// and counts the points that `regions` cover, and cover twice.
pub fn cover(world: &World, regions: &[Region], radius_m: f64, cell_m: f64) -> Cover {
    let free = super::free_space::FreeSpace::new(world, radius_m, cell_m);
    let centres = free.centres();
    let (mut covered, mut twice) = (0usize, 0usize);
    for p in &centres {
        if region_of(regions, p).is_some() {
            covered += 1;
        }
        if regions
            .iter()
            .filter(|r| r.contains_inside(p, 1e-9))
            .count()
            > 1
        {
            twice += 1;
        }
    }
    let n = centres.len().max(1) as f64;
    Cover {
        covered: covered as f64 / n,
        overlapping: twice as f64 / n,
        points: centres.len(),
    }
}
