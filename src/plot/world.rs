//! Worlds as SVG pictures: walls in their landmark colours with their ids, starts, the goal, and
//! overlays (robots, rays, trajectories, regions) that the other plot modules compute.

use super::map::Backdrop;
use crate::geom::P2;
use crate::world::{Goal, World};
use std::fmt::Write as _;

/// Pixels per metre at the default picture size: a 15 m world becomes about 1000 px wide.
const TARGET_WIDTH_PX: f64 = 1000.0;
/// Margin around the world, metres.
const MARGIN_M: f64 = 0.6;

/// Something drawn on top of the world, in world coordinates.
#[derive(Debug, Clone, PartialEq)]
pub enum Shape {
    /// An open polyline.
    Polyline {
        /// Vertices, metres.
        points: Vec<P2>,
        /// Stroke colour.
        color: String,
        /// Stroke width, metres.
        width_m: f64,
        /// Opacity in [0, 1].
        opacity: f64,
    },
    /// A closed, filled polygon.
    Polygon {
        /// Vertices, metres.
        points: Vec<P2>,
        /// Fill colour.
        fill: String,
        /// Fill opacity in [0, 1].
        fill_opacity: f64,
        /// Outline colour.
        stroke: String,
    },
    /// A filled dot.
    Dot {
        /// Centre, metres.
        center: P2,
        /// Radius, metres.
        radius_m: f64,
        /// Fill colour.
        fill: String,
    },
    /// A label.
    Label {
        /// Anchor, metres.
        at: P2,
        /// Text.
        text: String,
        /// Colour.
        color: String,
    },
}

struct Canvas {
    min: P2,
    max: P2,
    px_per_m: f64,
}

impl Canvas {
    fn x(&self, x: f64) -> f64 {
        (x - self.min.x + MARGIN_M) * self.px_per_m
    }
    fn y(&self, y: f64) -> f64 {
        (self.max.y - y + MARGIN_M) * self.px_per_m
    }
    fn pt(&self, p: &P2) -> String {
        format!("{:.1},{:.1}", self.x(p.x), self.y(p.y))
    }
    fn len(&self, m: f64) -> f64 {
        m * self.px_per_m
    }
}

/// What lies under the world's drawing.
enum Under<'a> {
    /// White.
    Plain,
    /// A map, embedded as a PNG image, on white.
    Map(&'a Backdrop),
    /// Nothing: the PNG renderer draws the map first.
    Clear,
}

fn canvas(world: &World) -> Canvas {
    let (min, max) = world.bounds();
    let span = (max.x - min.x).max(max.y - min.y).max(1.0);
    Canvas {
        min,
        max,
        px_per_m: (TARGET_WIDTH_PX / span).clamp(20.0, 200.0),
    }
}

/// Where a map's raster goes on the canvas: its top-left corner, size, and the rotation (degrees,
/// clockwise on the canvas) about its lower-left corner.
fn placement(c: &Canvas, map: &Backdrop) -> ([f64; 4], f64, [f64; 2]) {
    let pivot = [c.x(map.corner.x), c.y(map.corner.y)];
    let (w, h) = (c.len(map.width_m), c.len(map.height_m));
    (
        [pivot[0], pivot[1] - h, w, h],
        -map.yaw_rad.to_degrees(),
        pivot,
    )
}

/// Renders a world and overlays as a standalone SVG document.
pub fn render_svg(world: &World, overlays: &[Shape], caption: &str) -> String {
    render_doc(world, &Under::Plain, overlays, caption)
}

/// [`render_svg`] over an occupancy-grid map, embedded in the document as a PNG image.
pub fn render_svg_over_map(
    world: &World,
    map: &Backdrop,
    overlays: &[Shape],
    caption: &str,
) -> String {
    render_doc(world, &Under::Map(map), overlays, caption)
}

/// The picture of [`render_svg_over_map`] as PNG bytes (the SVG renderer here draws no embedded
/// images, so the map is drawn first and the world over it).
pub fn render_png_over_map(
    world: &World,
    map: &Backdrop,
    overlays: &[Shape],
    caption: &str,
) -> Result<Vec<u8>, String> {
    use resvg::tiny_skia::Transform;
    let svg = render_doc(world, &Under::Clear, overlays, caption);
    let ([x, y, w, h], deg, [px, py]) = placement(&canvas(world), map);
    let pixmap = map
        .pixmap()
        .ok_or_else(|| format!("no map image of {} x {}", map.width_px, map.height_px))?;
    let t = Transform::from_scale(
        (w / map.width_px as f64) as f32,
        (h / map.height_px as f64) as f32,
    )
    .post_translate(x as f32, y as f32)
    .post_rotate_at(deg as f32, px as f32, py as f32);
    super::png::render_over(&svg, &pixmap, t)
}

fn render_doc(world: &World, under: &Under, overlays: &[Shape], caption: &str) -> String {
    let c = canvas(world);
    let (min, max) = (c.min, c.max);
    let w_px = c.len(max.x - min.x + 2.0 * MARGIN_M);
    let h_px = c.len(max.y - min.y + 2.0 * MARGIN_M) + 28.0;
    let mut s = String::new();
    let _ = writeln!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w_px:.0}" height="{h_px:.0}" viewBox="0 0 {w_px:.0} {h_px:.0}" font-family="DejaVu Sans, Arial, sans-serif">"#
    );
    if !matches!(under, Under::Clear) {
        let _ = writeln!(
            s,
            r##"<rect x="0" y="0" width="{w_px:.0}" height="{h_px:.0}" fill="#ffffff"/>"##
        );
    }
    if let Under::Map(map) = under {
        use base64::Engine as _;
        let ([x, y, w, h], deg, [px, py]) = placement(&c, map);
        // A map that cannot be encoded is left out rather than failing the whole picture.
        if let Ok(png) = map.png() {
            let data = base64::engine::general_purpose::STANDARD.encode(png);
            let _ = writeln!(
                s,
                r#"<image x="{x:.2}" y="{y:.2}" width="{w:.2}" height="{h:.2}" preserveAspectRatio="none" image-rendering="optimizeSpeed" style="image-rendering:pixelated" transform="rotate({deg:.4} {px:.2} {py:.2})" href="data:image/png;base64,{data}"/>"#
            );
        }
    }

    // Goal first so that walls and robots are drawn over it.
    let goal_style = r##"fill="#2ca02c" fill-opacity="0.25" stroke="#2ca02c" stroke-width="2""##;
    match &world.goal {
        Goal::Circle { center, radius_m } => {
            let _ = writeln!(
                s,
                r#"<circle cx="{:.1}" cy="{:.1}" r="{:.1}" {goal_style}/>"#,
                c.x(center.x),
                c.y(center.y),
                c.len(*radius_m)
            );
        }
        Goal::Polygon { points } => {
            let pts: Vec<String> = points.iter().map(|p| c.pt(p)).collect();
            let _ = writeln!(s, r#"<polygon points="{}" {goal_style}/>"#, pts.join(" "));
        }
    }
    let g = world.goal.center();
    let _ = writeln!(
        s,
        r##"<text x="{:.1}" y="{:.1}" font-size="12" fill="#1b5e20" text-anchor="middle">goal</text>"##,
        c.x(g.x),
        c.y(g.y) + 4.0
    );

    let wall_px = c.len(world.wall_thickness_m).max(3.0);
    for (i, w) in world.walls.iter().enumerate() {
        let (a, b) = (w.segment.a, w.segment.b);
        let _ = writeln!(
            s,
            r#"<line x1="{:.1}" y1="{:.1}" x2="{:.1}" y2="{:.1}" stroke="{}" stroke-width="{wall_px:.1}" stroke-linecap="square"><title>walls[{i}]{}</title></line>"#,
            c.x(a.x),
            c.y(a.y),
            c.x(b.x),
            c.y(b.y),
            w.display_color(),
            w.landmark
                .map(|l| format!(" landmark {l}"))
                .unwrap_or_default()
        );
        if let Some(id) = w.landmark {
            // Label just off the wall's midpoint, on its left side (a to b).
            let m = w.segment.at(0.5);
            let d = (b - a).normalize();
            let n = crate::geom::V2::new(-d.y, d.x) * (14.0 / c.px_per_m);
            let _ = writeln!(
                s,
                r#"<text x="{:.1}" y="{:.1}" font-size="11" fill="{}" text-anchor="middle" dominant-baseline="middle">{id}</text>"#,
                c.x(m.x + n.x),
                c.y(m.y + n.y),
                w.display_color()
            );
        }
    }

    for (i, p) in world.starts.iter().enumerate() {
        let tip = p.transform_point(&P2::new(0.25, 0.0));
        let _ = writeln!(
            s,
            r##"<line x1="{:.1}" y1="{:.1}" x2="{:.1}" y2="{:.1}" stroke="#555555" stroke-width="1.5"/><circle cx="{:.1}" cy="{:.1}" r="3" fill="#555555"><title>starts[{i}]</title></circle>"##,
            c.x(p.x_m),
            c.y(p.y_m),
            c.x(tip.x),
            c.y(tip.y),
            c.x(p.x_m),
            c.y(p.y_m)
        );
    }

    for shape in overlays {
        draw_shape(&mut s, &c, shape);
    }
    let _ = writeln!(
        s,
        r##"<text x="8" y="{:.0}" font-size="14" fill="#222222">{}</text>"##,
        h_px - 9.0,
        xml_escape(caption)
    );
    s.push_str("</svg>\n");
    s
}

fn draw_shape(s: &mut String, c: &Canvas, shape: &Shape) {
    match shape {
        Shape::Polyline {
            points,
            color,
            width_m,
            opacity,
        } => {
            let pts: Vec<String> = points.iter().map(|p| c.pt(p)).collect();
            let _ = writeln!(
                s,
                r#"<polyline points="{}" fill="none" stroke="{color}" stroke-width="{:.2}" stroke-opacity="{opacity:.2}" stroke-linejoin="round"/>"#,
                pts.join(" "),
                c.len(*width_m).max(0.8)
            );
        }
        Shape::Polygon {
            points,
            fill,
            fill_opacity,
            stroke,
        } => {
            let pts: Vec<String> = points.iter().map(|p| c.pt(p)).collect();
            let _ = writeln!(
                s,
                r#"<polygon points="{}" fill="{fill}" fill-opacity="{fill_opacity:.2}" stroke="{stroke}" stroke-width="1"/>"#,
                pts.join(" ")
            );
        }
        Shape::Dot {
            center,
            radius_m,
            fill,
        } => {
            let _ = writeln!(
                s,
                r#"<circle cx="{:.1}" cy="{:.1}" r="{:.1}" fill="{fill}"/>"#,
                c.x(center.x),
                c.y(center.y),
                c.len(*radius_m).max(1.5)
            );
        }
        Shape::Label { at, text, color } => {
            let _ = writeln!(
                s,
                r#"<text x="{:.1}" y="{:.1}" font-size="11" fill="{color}">{}</text>"#,
                c.x(at.x),
                c.y(at.y),
                xml_escape(text)
            );
        }
    }
}

fn xml_escape(t: &str) -> String {
    t.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// A world's regions as light fills with their names, to draw under the other overlays.
pub fn region_shapes(regions: &[crate::world::regions::Region]) -> Vec<Shape> {
    let mut shapes = Vec::with_capacity(2 * regions.len());
    for r in regions {
        shapes.push(Shape::Polygon {
            points: r.polygon.clone(),
            fill: r.kind.fill().to_owned(),
            fill_opacity: 0.3,
            stroke: r.kind.fill().to_owned(),
        });
        shapes.push(Shape::Label {
            at: crate::world::polygon_centroid(&r.polygon),
            text: r.name.clone(),
            color: "#444444".to_owned(),
        });
    }
    shapes
}
