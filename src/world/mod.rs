//! Worlds: wall segments (each wall may be a landmark), start poses and a goal region. Plain data;
//! reading, writing and checking the `worlds/*.toml` files lives in [`file`](mod@file).

pub mod angles;
mod checks;
pub mod file;
pub mod free_space;
pub mod map_image;
pub mod map_yaml;
pub mod occupancy;
pub mod regions;
mod save;
pub mod transform;

use crate::geom::{P2, Pose2, Segment2, polygon_contains};

/// A landmark's identity: in the paper every wall has its own unique colour.
pub type LandmarkId = u32;

/// Index of a wall in [`World::walls`].
pub type WallIndex = usize;

/// One wall: a segment in the plane, optionally a landmark.
#[derive(Debug, Clone, PartialEq)]
pub struct Wall {
    /// The segment, metres.
    pub segment: Segment2,
    /// The landmark this wall shows to the landmark scanner, if any.
    pub landmark: Option<LandmarkId>,
    /// Display colour (`#rrggbb`) for pictures; by default derived from the landmark id.
    pub color: Option<String>,
}

impl Wall {
    /// The colour to draw this wall in: its own, the landmark's, or grey for a plain wall.
    pub fn display_color(&self) -> String {
        match (&self.color, self.landmark) {
            (Some(c), _) => c.clone(),
            (None, Some(id)) => landmark_color(id),
            (None, None) => "#808080".to_owned(),
        }
    }
}

/// The goal region.
#[derive(Debug, Clone, PartialEq)]
pub enum Goal {
    /// A disc.
    Circle {
        /// Centre, metres.
        center: P2,
        /// Radius, metres.
        radius_m: f64,
    },
    /// A simple polygon, vertices in order.
    Polygon {
        /// Vertices, metres.
        points: Vec<P2>,
    },
}

impl Goal {
    /// Whether a point is inside the goal region (the boundary counts).
    pub fn contains(&self, p: &P2) -> bool {
        match self {
            Goal::Circle { center, radius_m } => (p - center).norm() <= *radius_m,
            Goal::Polygon { points } => polygon_contains(points, p),
        }
    }

    /// A representative inner point: the centre of the disc or the polygon's centroid.
    pub fn center(&self) -> P2 {
        match self {
            Goal::Circle { center, .. } => *center,
            Goal::Polygon { points } => polygon_centroid(points),
        }
    }
}

/// Area centroid of a simple polygon (vertex mean for degenerate ones).
pub fn polygon_centroid(points: &[P2]) -> P2 {
    let n = points.len();
    let area = crate::geom::polygon_area(points);
    if n == 0 {
        return P2::origin();
    }
    if area.abs() < 1e-12 {
        let sum = points.iter().fold(P2::origin().coords, |s, p| s + p.coords);
        return P2::from(sum / n as f64);
    }
    let (mut cx, mut cy) = (0.0, 0.0);
    for i in 0..n {
        let (a, b) = (points[i], points[(i + 1) % n]);
        let w = a.x * b.y - b.x * a.y;
        cx += (a.x + b.x) * w;
        cy += (a.y + b.y) * w;
    }
    P2::new(cx / (6.0 * area), cy / (6.0 * area))
}

/// A world: walls, start poses and a goal region, in metres.
#[derive(Debug, Clone, PartialEq)]
pub struct World {
    /// Short name.
    pub name: String,
    /// What the world is for.
    pub description: String,
    /// Height of the walls when extruded to 3D, metres.
    pub wall_height_m: f64,
    /// Thickness of the walls when extruded to 3D, metres.
    pub wall_thickness_m: f64,
    /// The robot radius the start poses were checked against, metres.
    pub robot_radius_m: f64,
    /// The walls.
    pub walls: Vec<Wall>,
    /// Start poses of test runs (and of training episodes by default).
    pub starts: Vec<Pose2>,
    /// The goal region.
    pub goal: Goal,
}

impl World {
    /// Where a freshly built backend puts the robot: the first start (a validated world has one),
    /// or the origin for a world built in code without starts.
    pub fn first_start(&self) -> Pose2 {
        self.starts
            .first()
            .copied()
            .unwrap_or(Pose2::new(0.0, 0.0, 0.0))
    }

    /// The landmark ids used, in ascending order.
    pub fn landmarks(&self) -> Vec<LandmarkId> {
        let mut ids: Vec<LandmarkId> = self.walls.iter().filter_map(|w| w.landmark).collect();
        ids.sort_unstable();
        ids.dedup();
        ids
    }

    /// Axis-aligned bounds of walls, starts and goal: (min corner, max corner).
    pub fn bounds(&self) -> (P2, P2) {
        let mut lo = P2::new(f64::INFINITY, f64::INFINITY);
        let mut hi = P2::new(f64::NEG_INFINITY, f64::NEG_INFINITY);
        let mut add = |p: &P2| {
            lo = P2::new(lo.x.min(p.x), lo.y.min(p.y));
            hi = P2::new(hi.x.max(p.x), hi.y.max(p.y));
        };
        for w in &self.walls {
            add(&w.segment.a);
            add(&w.segment.b);
        }
        for s in &self.starts {
            add(&s.position());
        }
        match &self.goal {
            Goal::Circle { center, radius_m } => {
                add(&(center - crate::geom::V2::new(*radius_m, *radius_m)));
                add(&(center + crate::geom::V2::new(*radius_m, *radius_m)));
            }
            Goal::Polygon { points } => points.iter().for_each(&mut add),
        }
        (lo, hi)
    }

    /// Axis-aligned bounds of the walls alone, the map: (min corner, max corner); `None` for a
    /// world without walls.
    pub fn wall_bounds(&self) -> Option<(P2, P2)> {
        let mut ends = self.walls.iter().flat_map(|w| [w.segment.a, w.segment.b]);
        let first = ends.next()?;
        Some(ends.fold((first, first), |(lo, hi), p| {
            (
                P2::new(lo.x.min(p.x), lo.y.min(p.y)),
                P2::new(hi.x.max(p.x), hi.y.max(p.y)),
            )
        }))
    }

    /// Whether a point lies on the map: inside (or on the edge of) the walls' bounding box. A
    /// world without walls has no map, and every point is on it.
    pub fn on_map(&self, p: &P2) -> bool {
        self.wall_bounds()
            .is_none_or(|(lo, hi)| (lo.x..=hi.x).contains(&p.x) && (lo.y..=hi.y).contains(&p.y))
    }

    /// Distance from a point to the nearest wall, and that wall; `None` for a world without walls.
    pub fn nearest_wall(&self, p: &P2) -> Option<(f64, WallIndex)> {
        self.walls
            .iter()
            .enumerate()
            .map(|(i, w)| (w.segment.distance_to_point(p), i))
            .min_by(|a, b| a.0.total_cmp(&b.0))
    }
}

/// The display colour of a landmark id: hues spread by the golden angle so that neighbouring ids
/// look different, the same id always the same colour.
pub fn landmark_color(id: LandmarkId) -> String {
    let hue = (f64::from(id) * 137.507_764) % 360.0;
    let (s, l) = (0.70, if id.is_multiple_of(2) { 0.45 } else { 0.58 });
    let c = (1.0 - (2.0 * l - 1.0f64).abs()) * s;
    let hp = hue / 60.0;
    let x = c * (1.0 - (hp % 2.0 - 1.0).abs());
    let (r, g, b) = match hp as u32 {
        0 => (c, x, 0.0),
        1 => (x, c, 0.0),
        2 => (0.0, c, x),
        3 => (0.0, x, c),
        4 => (x, 0.0, c),
        _ => (c, 0.0, x),
    };
    let m = l - c / 2.0;
    let to = |v: f64| ((v + m) * 255.0).round().clamp(0.0, 255.0) as u8;
    format!("#{:02x}{:02x}{:02x}", to(r), to(g), to(b))
}
