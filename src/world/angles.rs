//! Table 2's angle family: `office-transfer` with its corridors meeting at a junction angle theta
//! instead of 90 degrees. The paper gives no angle for its deformed world (Fig. 7, right), so
//! `docs/preregistration.md` makes Table 2 a curve over a family of angles; the worlds are
//! generated, never files: `office-transfer-angle-75` names the world at 75 degrees wherever a
//! bundled world's name is taken ([`crate::bundled::world`]).
//!
//! office-transfer's long corridors run along y and its cross corridors along x, so the shear
//! `x' = x + cot(theta) y` leans every wall along y to theta from the x axis and leaves every wall
//! along x where it was: each wall stays one segment, each wall end still meets its neighbour, and
//! the starts, headings and goal are mapped as [`WorldTransform`] maps them. Corridors along x
//! keep their width; corridors along y narrow to `width sin(theta)`.

use super::{World, transform::WorldTransform};
use crate::error::{Error, Result};
use std::path::Path;

/// The world the family is made from.
pub const BASE: &str = "office-transfer";

/// The family's names: this, then the angle in degrees.
pub const PREFIX: &str = "office-transfer-angle-";

/// The name of the family's world at `theta_deg` (`office-transfer-angle-75`, `...-72.5`).
pub fn name(theta_deg: f64) -> String {
    format!("{PREFIX}{theta_deg}")
}

/// The angle that a family name asks for: `None` when `name` is not of the family, an error when
/// what follows the prefix is not a junction angle.
pub fn parse(name: &str) -> Option<Result<f64>> {
    let text = name.strip_prefix(PREFIX)?;
    Some(match text.parse::<f64>() {
        Ok(theta) => checked(theta, "world", name),
        Err(_) => Err(Error::config(
            "world",
            format!(
                "{name:?}: {text:?} is not a number; expected {PREFIX}DEG with a junction angle \
                 DEG in degrees, above 0 and at most 90 (like {PREFIX}75)"
            ),
        )),
    })
}

/// `theta_deg` if it is a junction angle of the family (above 0, at most 90 degrees); `field`
/// and `what` name where it came from.
pub fn checked(theta_deg: f64, field: &str, what: &str) -> Result<f64> {
    if theta_deg.is_finite() && theta_deg > 0.0 && theta_deg <= 90.0 {
        Ok(theta_deg)
    } else {
        Err(Error::config(
            field,
            format!(
                "{what:?}: the junction angle {theta_deg} degrees is outside the family; expected \
                 an angle above 0 and at most 90 degrees"
            ),
        ))
    }
}

/// The family's transform at `theta_deg`: the shear `x' = x + cot(theta) y`, exactly the
/// identity at 90 degrees (so that the 90-degree world is office-transfer to the bit).
pub fn shear(theta_deg: f64) -> WorldTransform {
    let k = if theta_deg == 90.0 {
        0.0
    } else {
        1.0 / theta_deg.to_radians().tan()
    };
    WorldTransform {
        shear: Some(k),
        ..WorldTransform::default()
    }
}

/// `base` (office-transfer) at junction angle `theta_deg`: sheared, named, described and checked
/// as a world file is (goal and starts on the map, the robot's clearance at every start, the goal
/// reachable).
pub fn sheared(base: &World, theta_deg: f64) -> Result<World> {
    let name = name(theta_deg);
    let theta_deg = checked(theta_deg, "world", &name)?;
    let mut w = shear(theta_deg).apply(base)?;
    w.description = format!(
        "Table 2's angle family (generated): {} sheared by x' = x + cot({theta_deg} deg) y, its \
         corridors along y meeting those along x at {theta_deg} degrees",
        base.name
    );
    w.name = name;
    super::file::check_world(&w, Path::new(&w.name))?;
    Ok(w)
}

/// The narrowest corridor of `world`: the smallest distance between two parallel walls (not on
/// one line) that face each other over a stretch longer than the wall thickness. `None` without
/// such a pair.
pub fn narrowest_corridor_m(world: &World) -> Option<f64> {
    let mut best: Option<f64> = None;
    for (i, a) in world.walls.iter().enumerate() {
        let (a0, a1) = (a.segment.a, a.segment.b);
        let da = a1 - a0;
        let len = da.norm();
        let u = da / len;
        for b in &world.walls[i + 1..] {
            let (b0, b1) = (b.segment.a, b.segment.b);
            let db = b1 - b0;
            // Parallel: the sine of the angle between them below 1e-9.
            if (u.x * db.y - u.y * db.x).abs() > 1e-9 * db.norm() {
                continue;
            }
            let gap = (u.x * (b0 - a0).y - u.y * (b0 - a0).x).abs();
            if gap < 1e-9 {
                continue;
            }
            // Their stretches along a's direction overlap by more than the wall thickness.
            let (s0, s1) = (u.dot(&(b0 - a0)), u.dot(&(b1 - a0)));
            let overlap = s0.max(s1).min(len) - s0.min(s1).max(0.0);
            if overlap > world.wall_thickness_m {
                best = Some(best.map_or(gap, |m| m.min(gap)));
            }
        }
    }
    best
}
