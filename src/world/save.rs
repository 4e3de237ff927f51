//! A world written back as the TOML `file` reads.

use super::file::{parse, parse_annotated};
use super::regions::Region;
use super::{Goal, World};
use crate::error::Result;
use std::fmt::Write as _;
use std::path::Path;

/// Writes a world as TOML in the same hand-writable format it is read from.
pub fn to_toml(world: &World) -> String {
    let f = |v: f64| format!("{v:?}");
    let mut s = String::new();
    let _ = writeln!(s, "name = {}", toml_string(&world.name));
    let _ = writeln!(s, "description = {}", toml_string(&world.description));
    let _ = writeln!(s, "wall_height_m = {}", f(world.wall_height_m));
    let _ = writeln!(s, "wall_thickness_m = {}", f(world.wall_thickness_m));
    let _ = writeln!(s, "robot_radius_m = {}", f(world.robot_radius_m));
    s.push_str("\n[goal]\n");
    match &world.goal {
        Goal::Circle { center, radius_m } => {
            let _ = writeln!(s, "center = [{}, {}]", f(center.x), f(center.y));
            let _ = writeln!(s, "radius_m = {}", f(*radius_m));
        }
        Goal::Polygon { points } => {
            let pts: Vec<String> = points
                .iter()
                .map(|p| format!("[{}, {}]", f(p.x), f(p.y)))
                .collect();
            let _ = writeln!(s, "polygon = [{}]", pts.join(", "));
        }
    }
    for w in &world.walls {
        s.push_str("\n[[walls]]\n");
        let (a, b) = (w.segment.a, w.segment.b);
        let _ = writeln!(s, "a = [{}, {}]", f(a.x), f(a.y));
        let _ = writeln!(s, "b = [{}, {}]", f(b.x), f(b.y));
        if let Some(id) = w.landmark {
            let _ = writeln!(s, "landmark = {id}");
        }
        if let Some(c) = &w.color {
            let _ = writeln!(s, "color = {}", toml_string(c));
        }
    }
    for p in &world.starts {
        s.push_str("\n[[starts]]\n");
        let _ = writeln!(s, "x = {}", f(p.x_m));
        let _ = writeln!(s, "y = {}", f(p.y_m));
        let _ = writeln!(
            s,
            "heading_deg = {}",
            f(round_deg(p.heading_rad.to_degrees()))
        );
    }
    s
}

/// Rounds away the last-bit noise of a radian round trip so that 90 degrees is written as 90.0.
fn round_deg(deg: f64) -> f64 {
    let r = (deg * 1e9).round() / 1e9;
    if r == 0.0 { 0.0 } else { r }
}

fn toml_string(s: &str) -> String {
    let mut out = String::from("\"");
    for ch in s.chars() {
        match ch {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            '\n' => out.push_str("\\n"),
            '\t' => out.push_str("\\t"),
            c if c.is_control() => {
                let _ = write!(out, "\\u{:04X}", c as u32);
            }
            c => out.push(c),
        }
    }
    out.push('"');
    out
}

/// Writes a world atomically to `path` in the TOML format. The world is re-parsed first, so a
/// file is only written if it would load again.
pub fn save(world: &World, path: &Path) -> Result<()> {
    save_with_map(world, None, path)
}

/// [`save`], recording the occupancy-grid map the world was made from (`[map] yaml`, a path
/// relative to the world file's directory or absolute).
pub fn save_with_map(world: &World, map_yaml: Option<&str>, path: &Path) -> Result<()> {
    let text = to_toml_with_map(world, map_yaml);
    parse(&text, path)?;
    crate::error::write_atomic(path, text.as_bytes())
}

/// [`to_toml`] with a `[map]` table naming the map's YAML file, if any.
pub fn to_toml_with_map(world: &World, map_yaml: Option<&str>) -> String {
    to_toml_annotated(world, &[], map_yaml)
}

/// [`to_toml_with_map`] with the world's regions.
pub fn to_toml_annotated(world: &World, regions: &[Region], map_yaml: Option<&str>) -> String {
    let mut s = to_toml(world);
    if let Some(yaml) = map_yaml {
        let _ = writeln!(s, "\n[map]\nyaml = {}", toml_string(yaml));
    }
    for r in regions {
        s.push_str("\n[[regions]]\n");
        let _ = writeln!(s, "name = {}", toml_string(&r.name));
        let _ = writeln!(s, "kind = {}", toml_string(r.kind.name()));
        let pts: Vec<String> = (r.polygon.iter())
            .map(|p| format!("[{:?}, {:?}]", p.x, p.y))
            .collect();
        let _ = writeln!(s, "polygon = [{}]", pts.join(", "));
    }
    s
}

/// [`save`] with the world's regions: the file is re-parsed first, so it is only written if it
/// would load again with the same regions.
pub fn save_annotated(world: &World, regions: &[Region], path: &Path) -> Result<()> {
    let text = to_toml_annotated(world, regions, None);
    parse_annotated(&text, path)?;
    crate::error::write_atomic(path, text.as_bytes())
}
