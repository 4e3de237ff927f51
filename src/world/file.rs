//! `worlds/*.toml`: the hand-written world format, its validation and its writer.
//!
//! ```toml
//! name = "office"
//! description = "The paper's Fig. 1"
//! wall_height_m = 0.5        # for the 3D extrusion (default 0.5)
//! wall_thickness_m = 0.05    # for the 3D extrusion (default 0.05)
//! robot_radius_m = 0.1       # starts must be at least this far from every wall (default 0.1)
//!
//! [goal]                     # a disc ...
//! center = [14.4, 4.0]
//! radius_m = 0.4
//! # polygon = [[0, 0], [1, 0], [1, 1]]   # ... or a polygon
//!
//! [[walls]]
//! a = [0.0, 0.0]
//! b = [12.0, 0.0]
//! landmark = 0               # optional; each id is one unique colour
//! color = "#e6194b"          # optional display colour
//!
//! [[starts]]
//! x = 1.5
//! y = 0.6
//! heading_deg = 0.0
//!
//! [map]                      # optional: the occupancy-grid map an imported world came from,
//! yaml = "maps/room.yaml"    # relative to this file (`qnav world render` draws it underneath)
//!
//! [[regions]]                # optional: named parts for the evaluation measures and pictures
//! name = "bottom-left"       # unique in the world
//! kind = "corridor"          # corridor, curve, junction or room
//! polygon = [[1.0, 0.0], [5.5, 0.0], [5.5, 1.0], [1.0, 1.0]]   # simple, on the map
//! ```
//!
//! Points are exactly `[x_m, y_m]`; every number in metres lies within [`MAX_COORDINATE_M`];
//! headings within [`MAX_HEADING_DEG`]; starts and the goal lie inside the walls' bounding box,
//! starts outside the goal; the name and description hold no control characters (the
//! description may span lines).

use super::regions::Region;
use super::{Goal, LandmarkId, Wall, World};
use crate::error::{Error, Result};
use crate::geom::{Pose2, Segment2, polygon_area};
use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::Path;

/// Default wall height for the 3D extrusion, metres.
pub const DEFAULT_WALL_HEIGHT_M: f64 = 0.5;
/// Default wall thickness for the 3D extrusion, metres.
pub const DEFAULT_WALL_THICKNESS_M: f64 = 0.05;
/// Default robot radius that start poses are checked against, metres.
pub const DEFAULT_ROBOT_RADIUS_M: f64 = 0.1;
/// Walls shorter than this are rejected as zero-length, metres.
pub const MIN_WALL_LENGTH_M: f64 = 1e-6;
pub use super::checks::MAX_COORDINATE_M;
/// The largest start heading, degrees: |heading_deg| <= this (a full turn either way).
pub const MAX_HEADING_DEG: f64 = 360.0;

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct WorldFile {
    name: String,
    #[serde(default)]
    description: String,
    #[serde(default = "default_wall_height")]
    wall_height_m: f64,
    #[serde(default = "default_wall_thickness")]
    wall_thickness_m: f64,
    #[serde(default = "default_robot_radius")]
    robot_radius_m: f64,
    goal: Option<GoalFile>,
    #[serde(default)]
    walls: Vec<WallFile>,
    #[serde(default)]
    starts: Vec<StartFile>,
    map: Option<MapFile>,
    #[serde(default)]
    regions: Vec<super::regions::RegionFile>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct MapFile {
    yaml: String,
}

fn default_wall_height() -> f64 {
    DEFAULT_WALL_HEIGHT_M
}
fn default_wall_thickness() -> f64 {
    DEFAULT_WALL_THICKNESS_M
}
fn default_robot_radius() -> f64 {
    DEFAULT_ROBOT_RADIUS_M
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct WallFile {
    a: Vec<f64>,
    b: Vec<f64>,
    landmark: Option<LandmarkId>,
    color: Option<String>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct StartFile {
    x: f64,
    y: f64,
    heading_deg: f64,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct GoalFile {
    center: Option<Vec<f64>>,
    radius_m: Option<f64>,
    polygon: Option<Vec<Vec<f64>>>,
}

/// Reads and validates a world file.
pub fn load(path: &Path) -> Result<World> {
    let text = crate::error::read_to_string(path)?;
    parse(&text, path)
}

/// The occupancy-grid map a world file records (`[map] yaml`), resolved against the file's
/// directory; `None` for a world without one. The file is read and validated whole.
pub fn recorded_map(path: &Path) -> Result<Option<std::path::PathBuf>> {
    let text = crate::error::read_to_string(path)?;
    parse(&text, path)?;
    let file: WorldFile =
        toml::from_str(&text).map_err(|e| Error::invalid(path, "-", e.to_string()))?;
    Ok(file.map.map(|m| match path.parent() {
        Some(dir) if Path::new(&m.yaml).is_relative() => dir.join(&m.yaml),
        _ => std::path::PathBuf::from(&m.yaml),
    }))
}

/// Parses and validates a world from TOML text; `path` is used in messages only.
pub fn parse(text: &str, path: &Path) -> Result<World> {
    Ok(parse_annotated(text, path)?.0)
}

/// Reads and validates a world file with its regions.
pub fn load_annotated(path: &Path) -> Result<(World, Vec<Region>)> {
    let text = crate::error::read_to_string(path)?;
    parse_annotated(&text, path)
}

/// [`parse`], with the world's regions (validated against it), which the world itself does not
/// carry.
pub fn parse_annotated(text: &str, path: &Path) -> Result<(World, Vec<Region>)> {
    let file: WorldFile = toml::from_str(text).map_err(|e| {
        let (location, hint) = match e.span() {
            Some(span) => locate(text, span.start),
            None => ("-".to_owned(), String::new()),
        };
        Error::invalid(path, location, format!("{}{hint}", e.message().trim()))
    })?;
    validate(file, path)
}

/// Names the item (`walls[3]`, `goal`, ...) and the line and column of a byte offset, for TOML
/// errors that only come with a span.
fn locate(text: &str, offset: usize) -> (String, String) {
    let before = &text[..offset.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let column = before.len() - before.rfind('\n').map_or(0, |i| i + 1) + 1;
    let mut counts: BTreeMap<String, usize> = BTreeMap::new();
    let mut item = String::from("top level");
    // The offset's own line counts: for a missing field the span is the table's header itself.
    let line_end = text[before.len()..]
        .find('\n')
        .map_or(text.len(), |i| before.len() + i);
    for l in text[..line_end].lines() {
        // Headers may carry a comment: `[[walls]]  # the north wall`.
        let t = l.split('#').next().unwrap_or("").trim();
        if let Some(name) = t.strip_prefix("[[").and_then(|r| r.strip_suffix("]]")) {
            let n = counts.entry(name.trim().to_owned()).or_insert(0);
            item = format!("{}[{}]", name.trim(), *n);
            *n += 1;
        } else if let Some(name) = t.strip_prefix('[').and_then(|r| r.strip_suffix(']')) {
            item = name.trim().to_owned();
        }
    }
    (item, format!(" (line {line}, column {column})"))
}

fn finite(v: f64, path: &Path, location: &str, what: &str) -> Result<f64> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(Error::invalid(
            path,
            location,
            format!("{v} is not finite; expected {what}"),
        ))
    }
}

/// A finite number of metres within +-[`MAX_COORDINATE_M`].
fn metres(v: f64, path: &Path, location: &str, what: &str) -> Result<f64> {
    let v = finite(v, path, location, what)?;
    if v.abs() > MAX_COORDINATE_M {
        return Err(Error::invalid(
            path,
            location,
            format!(
                "{v:?} m is too large; expected {what} of at most {MAX_COORDINATE_M:e} m in \
                 magnitude (the full backend's f32 physics loses precision beyond)"
            ),
        ));
    }
    Ok(v)
}

/// A positive number of metres within [`MAX_COORDINATE_M`].
fn positive(v: f64, path: &Path, location: &str, what: &str) -> Result<f64> {
    let v = metres(v, path, location, what)?;
    if v > 0.0 {
        Ok(v)
    } else {
        Err(Error::invalid(
            path,
            location,
            format!("{v} is not positive; expected {what}"),
        ))
    }
}

fn validate(file: WorldFile, path: &Path) -> Result<(World, Vec<Region>)> {
    let wall_height_m = positive(
        file.wall_height_m,
        path,
        "wall_height_m",
        "a height in metres",
    )?;
    let wall_thickness_m = positive(
        file.wall_thickness_m,
        path,
        "wall_thickness_m",
        "a thickness in metres",
    )?;
    let robot_radius_m = positive(
        file.robot_radius_m,
        path,
        "robot_radius_m",
        "a radius in metres",
    )?;
    if file.name.trim().is_empty() {
        return Err(Error::invalid(path, "name", "empty; expected a name"));
    }
    check_text(&file.name, false, path, "name", "a name")?;
    check_text(
        &file.description,
        true,
        path,
        "description",
        "a description",
    )?;

    if let Some(m) = &file.map {
        if m.yaml.trim().is_empty() {
            return Err(Error::invalid(
                path,
                "map.yaml",
                "empty; expected the path of the map's YAML file",
            ));
        }
        check_text(&m.yaml, false, path, "map.yaml", "a file path")?;
    }
    if file.walls.is_empty() {
        return Err(Error::invalid(
            path,
            "walls",
            "no walls; expected at least one [[walls]] with a and b",
        ));
    }
    let mut walls = Vec::with_capacity(file.walls.len());
    let mut landmark_owner: BTreeMap<LandmarkId, usize> = BTreeMap::new();
    for (i, w) in file.walls.iter().enumerate() {
        let a = point(&w.a, path, &format!("walls[{i}].a"))?;
        let b = point(&w.b, path, &format!("walls[{i}].b"))?;
        if (b - a).norm() < MIN_WALL_LENGTH_M {
            return Err(Error::invalid(
                path,
                format!("walls[{i}].b"),
                format!(
                    "wall has zero length (a == b == [{}, {}]); expected two distinct ends",
                    a.x, a.y
                ),
            ));
        }
        if let Some(id) = w.landmark
            && let Some(first) = landmark_owner.insert(id, i)
        {
            return Err(Error::invalid(
                path,
                format!("walls[{i}].landmark"),
                format!(
                    "landmark {id} is already used by walls[{first}]; expected each landmark id on one wall only"
                ),
            ));
        }
        if let Some(c) = &w.color
            && !is_hex_color(c)
        {
            return Err(Error::invalid(
                path,
                format!("walls[{i}].color"),
                format!("{c:?} is not a colour; expected \"#rrggbb\""),
            ));
        }
        walls.push(Wall {
            segment: Segment2::new(a, b),
            landmark: w.landmark,
            color: w.color.clone(),
        });
    }

    let goal = match file.goal {
        None => {
            return Err(Error::invalid(
                path,
                "goal",
                "missing; expected a [goal] table with center and radius_m, or with polygon",
            ));
        }
        Some(g) => validate_goal(g, path)?,
    };

    let mut starts = Vec::with_capacity(file.starts.len());
    for (i, s) in file.starts.iter().enumerate() {
        let x = metres(s.x, path, &format!("starts[{i}].x"), "metres")?;
        let y = metres(s.y, path, &format!("starts[{i}].y"), "metres")?;
        let location = format!("starts[{i}].heading_deg");
        let h = finite(s.heading_deg, path, &location, "degrees")?;
        if h.abs() > MAX_HEADING_DEG {
            return Err(Error::invalid(
                path,
                location,
                format!("{h:?} degrees; expected a heading within +-{MAX_HEADING_DEG} degrees"),
            ));
        }
        starts.push(Pose2::new(x, y, crate::geom::wrap_angle(h.to_radians())));
    }
    if starts.is_empty() {
        return Err(Error::invalid(
            path,
            "starts",
            "no start poses; expected at least one [[starts]] with x, y and heading_deg",
        ));
    }

    let world = World {
        name: file.name,
        description: file.description,
        wall_height_m,
        wall_thickness_m,
        robot_radius_m,
        walls,
        starts,
        goal,
    };
    check_world(&world, path)?;
    let regions = super::regions::validate(&file.regions, &world, path)?;
    Ok((world, regions))
}

fn validate_goal(g: GoalFile, path: &Path) -> Result<Goal> {
    match (g.center, g.radius_m, g.polygon) {
        (Some(c), Some(r), None) => {
            let center = point(&c, path, "goal.center")?;
            let radius_m = positive(r, path, "goal.radius_m", "a radius in metres")?;
            Ok(Goal::Circle { center, radius_m })
        }
        (None, None, Some(poly)) => {
            let mut points = Vec::with_capacity(poly.len());
            for (i, p) in poly.iter().enumerate() {
                points.push(point(p, path, &format!("goal.polygon[{i}]"))?);
            }
            if points.len() < 3 || polygon_area(&points).abs() < 1e-9 {
                return Err(Error::invalid(
                    path,
                    "goal.polygon",
                    format!(
                        "the polygon is empty ({} points, area {:.3e} m^2); expected at least 3 points enclosing an area",
                        points.len(),
                        polygon_area(&points).abs()
                    ),
                ));
            }
            Ok(Goal::Polygon { points })
        }
        (Some(_), None, None) => Err(Error::invalid(
            path,
            "goal.radius_m",
            "missing; a goal with a center needs radius_m",
        )),
        (None, Some(_), None) => Err(Error::invalid(
            path,
            "goal.center",
            "missing; a goal with radius_m needs a center",
        )),
        (None, None, None) => Err(Error::invalid(
            path,
            "goal",
            "empty; expected center and radius_m, or polygon",
        )),
        _ => Err(Error::invalid(
            path,
            "goal",
            "both a disc and a polygon; expected either center and radius_m, or polygon",
        )),
    }
}

pub use super::checks::{check_clearance, check_world};
use super::checks::{check_text, is_hex_color, point};
pub use super::save::{
    save, save_annotated, save_with_map, to_toml, to_toml_annotated, to_toml_with_map,
};
