//! `render_mode="rgb_array"`: the world from above (goal, walls in their colours), the lidar's rays
//! and hits, and the robot's footprint with its heading, rasterised in plain Rust.

use crate::errors::value_error;
use crate::settings::Shared;
use pyo3::prelude::*;
use qnav::NavEnv;
use qnav::geom::{P2, Pose2};
use qnav::world::Goal;

/// An RGB image, row-major from the top.
pub struct Image {
    /// Pixels per row.
    pub width: usize,
    /// Rows.
    pub height: usize,
    /// `width * height * 3` bytes.
    pub rgb: Vec<u8>,
}

type Rgb = [u8; 3];

const BACKGROUND: Rgb = [255, 255, 255];
const GOAL: Rgb = [196, 236, 196];
const RAY: Rgb = [250, 190, 190];
const HIT: Rgb = [220, 40, 40];
const ROBOT: Rgb = [60, 60, 60];
const HEADING: Rgb = [255, 210, 0];

/// World metres to pixels.
struct Frame {
    x0_m: f64,
    y1_m: f64,
    px_per_m: f64,
}

impl Frame {
    fn px(&self, p: &P2) -> (f64, f64) {
        (
            (p.x - self.x0_m) * self.px_per_m,
            (self.y1_m - p.y) * self.px_per_m,
        )
    }
}

impl Image {
    fn set(&mut self, x: i64, y: i64, c: Rgb) {
        if x >= 0 && y >= 0 && (x as usize) < self.width && (y as usize) < self.height {
            let i = 3 * (y as usize * self.width + x as usize);
            self.rgb[i..i + 3].copy_from_slice(&c);
        }
    }

    /// A disc of radius `r` pixels.
    fn dot(&mut self, (cx, cy): (f64, f64), r: f64, c: Rgb) {
        let ri = r.ceil() as i64;
        for dy in -ri..=ri {
            for dx in -ri..=ri {
                let (x, y) = (cx.round() as i64 + dx, cy.round() as i64 + dy);
                let (fx, fy) = (x as f64 - cx, y as f64 - cy);
                if fx * fx + fy * fy <= r * r + 0.25 {
                    self.set(x, y, c);
                }
            }
        }
    }

    /// A line `width` pixels wide: discs stamped every half pixel along it.
    fn line(&mut self, a: (f64, f64), b: (f64, f64), width: f64, c: Rgb) {
        let len = (b.0 - a.0).hypot(b.1 - a.1);
        let n = (2.0 * len).ceil().max(1.0) as usize;
        for i in 0..=n {
            let t = i as f64 / n as f64;
            self.dot(
                (a.0 + t * (b.0 - a.0), a.1 + t * (b.1 - a.1)),
                0.5 * width,
                c,
            );
        }
    }

    /// Every pixel whose centre lies inside `inside` (tested within the pixel box given).
    fn fill(&mut self, lo: (f64, f64), hi: (f64, f64), c: Rgb, inside: impl Fn(f64, f64) -> bool) {
        let (x0, x1) = (
            lo.0.floor().max(0.0) as usize,
            hi.0.ceil().max(0.0) as usize,
        );
        let (y0, y1) = (
            lo.1.floor().max(0.0) as usize,
            hi.1.ceil().max(0.0) as usize,
        );
        for y in y0..y1.min(self.height) {
            for x in x0..x1.min(self.width) {
                if inside(x as f64 + 0.5, y as f64 + 0.5) {
                    self.set(x as i64, y as i64, c);
                }
            }
        }
    }
}

/// `#rrggbb` as bytes; anything else grey.
fn parse_color(hex: &str) -> Rgb {
    let h = hex.trim_start_matches('#');
    let byte = |i: usize| h.get(i..i + 2).and_then(|s| u8::from_str_radix(s, 16).ok());
    match (h.len(), byte(0), byte(2), byte(4)) {
        (6, Some(r), Some(g), Some(b)) => [r, g, b],
        _ => [128, 128, 128],
    }
}

/// A polygon's pixel bounding box and containment test, in pixels.
fn fill_polygon(img: &mut Image, frame: &Frame, points: &[P2], c: Rgb) {
    let px: Vec<P2> = points
        .iter()
        .map(|p| {
            let (x, y) = frame.px(p);
            P2::new(x, y)
        })
        .collect();
    let lo = px.iter().fold((f64::INFINITY, f64::INFINITY), |m, p| {
        (m.0.min(p.x), m.1.min(p.y))
    });
    let hi = px
        .iter()
        .fold((f64::NEG_INFINITY, f64::NEG_INFINITY), |m, p| {
            (m.0.max(p.x), m.1.max(p.y))
        });
    img.fill(lo, hi, c, |x, y| {
        qnav::geom::polygon_contains(&px, &P2::new(x, y))
    });
}

/// The image of `env`'s current state, `width_px` wide.
pub fn draw(shared: &Shared, env: &NavEnv, width_px: usize) -> PyResult<Image> {
    if !(16..=8192).contains(&width_px) {
        return Err(value_error(
            "render_width",
            format!("{width_px}; expected 16 to 8192 pixels"),
        ));
    }
    let world = &shared.world;
    let (lo, hi) = world.bounds();
    let margin_m = 0.05 * (hi.x - lo.x).max(hi.y - lo.y) + shared.robot.radius_m();
    let (w_m, h_m) = (hi.x - lo.x + 2.0 * margin_m, hi.y - lo.y + 2.0 * margin_m);
    let px_per_m = width_px as f64 / w_m;
    let height = ((h_m * px_per_m).round() as usize).max(1);
    let frame = Frame {
        x0_m: lo.x - margin_m,
        y1_m: hi.y + margin_m,
        px_per_m,
    };
    let mut img = Image {
        width: width_px,
        height,
        rgb: BACKGROUND.repeat(width_px * height),
    };
    match &world.goal {
        Goal::Circle { center, radius_m } => {
            let c = frame.px(center);
            img.dot(c, radius_m * px_per_m, GOAL);
        }
        Goal::Polygon { points } => fill_polygon(&mut img, &frame, points, GOAL),
    }
    let pose: Pose2 = env.sim().pose();
    let sensors = env.sensors();
    // A step that did not need the scan left it out; draw a fresh one (from a draw of its own, so
    // rendering never moves the episode's random streams).
    let scan = if env.observation().scan.hits.is_empty() {
        let mut rng = qnav::rng::stream(0, qnav::rng::Stream::Sensors);
        sensors.lidar_scan(env.sim().backend(), &pose, &mut rng)
    } else {
        env.observation().scan.clone()
    };
    let origin = frame.px(&sensors.origin_in_world(&pose));
    let line_px = (0.02 * px_per_m).max(1.0);
    let hits: Vec<(f64, f64)> = (0..scan.hits.len())
        .filter_map(|i| scan.point_in_robot(i))
        .map(|p| frame.px(&pose.transform_point(&p)))
        .collect();
    for hit in &hits {
        img.line(origin, *hit, 1.0, RAY);
    }
    for wall in &world.walls {
        let c = parse_color(&wall.display_color());
        img.line(
            frame.px(&wall.segment.a),
            frame.px(&wall.segment.b),
            (0.06 * px_per_m).max(2.0),
            c,
        );
    }
    // Hits on top of the walls they lie on.
    for hit in hits {
        img.dot(hit, line_px, HIT);
    }
    let body = shared.robot.footprint.at(&pose);
    fill_polygon(&mut img, &frame, &body.corners(), ROBOT);
    let nose = pose.position() + pose.forward() * shared.robot.radius_m();
    img.line(
        frame.px(&pose.position()),
        frame.px(&nose),
        2.0 * line_px,
        HEADING,
    );
    Ok(img)
}
