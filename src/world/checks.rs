//! The checks of a world that need it whole: text fields, the goal and starts on the map, the
//! robot's clearance at every start, and a goal that is reachable.

use super::{Goal, P2, World};
use crate::error::{Error, Result};
use std::path::Path;

/// Refuses text with control characters (an escape sequence would reach the terminal raw when
/// the text is printed). A description may span lines and hold tabs.
pub(super) fn check_text(
    text: &str,
    multi_line: bool,
    path: &Path,
    location: &str,
    what: &str,
) -> Result<()> {
    let bad = text
        .chars()
        .find(|&c| c.is_control() && !(multi_line && matches!(c, '\n' | '\t' | '\r')));
    match bad {
        None => Ok(()),
        Some(c) => Err(Error::invalid(
            path,
            location,
            format!(
                "{text:?} contains the control character U+{:04X}; expected {what} of printable \
                 characters",
                c as u32
            ),
        )),
    }
}

/// The goal must lie on the map: a disc's centre, and every vertex of a polygon, inside the box
/// around the walls.
pub(super) fn check_goal_on_map(world: &World, path: &Path) -> Result<()> {
    let Some((lo, hi)) = world.wall_bounds() else {
        return Ok(());
    };
    let points: Vec<(String, P2)> = match &world.goal {
        Goal::Circle { center, .. } => vec![("goal.center".to_owned(), *center)],
        Goal::Polygon { points } => points
            .iter()
            .enumerate()
            .map(|(i, p)| (format!("goal.polygon[{i}]"), *p))
            .collect(),
    };
    for (location, p) in points {
        if !world.on_map(&p) {
            return Err(Error::invalid(
                path,
                location,
                format!(
                    "the goal point ({}, {}) is off the map; expected it inside the walls' \
                     bounding box x {}..{}, y {}..{}",
                    p.x, p.y, lo.x, hi.x, lo.y, hi.y
                ),
            ));
        }
    }
    Ok(())
}

/// Every start must lie on the map (inside the box around the walls) and outside the goal.
pub(super) fn check_starts_on_map(world: &World, path: &Path) -> Result<()> {
    let Some((lo, hi)) = world.wall_bounds() else {
        return Ok(());
    };
    for (i, s) in world.starts.iter().enumerate() {
        let p = s.position();
        if !world.on_map(&p) {
            return Err(Error::invalid(
                path,
                format!("starts[{i}]"),
                format!(
                    "start ({}, {}) is off the map; expected it inside the walls' bounding box \
                     x {}..{}, y {}..{}",
                    p.x, p.y, lo.x, hi.x, lo.y, hi.y
                ),
            ));
        }
        if world.goal.contains(&p) {
            return Err(Error::invalid(
                path,
                format!("starts[{i}]"),
                format!(
                    "start ({}, {}) is inside the goal; expected a start from which the robot \
                     still has to reach the goal",
                    p.x, p.y
                ),
            ));
        }
    }
    Ok(())
}

/// The checks a world file's world passes beyond its fields: the goal and starts on the map, the
/// robot's clearance at every start, a reachable goal. A world made in code (the angle family)
/// passes them too.
pub fn check_world(world: &World, path: &Path) -> Result<()> {
    check_goal_on_map(world, path)?;
    check_starts_on_map(world, path)?;
    check_clearance(world, world.robot_radius_m, path, "robot_radius_m")?;
    check_goal_reachable(world, path)
}

/// Checks that every start pose is at least `radius_m` from every wall. `what` names where the
/// radius came from, for the message (the world's `robot_radius_m`, or a robot file).
pub fn check_clearance(world: &World, radius_m: f64, path: &Path, what: &str) -> Result<()> {
    for (i, s) in world.starts.iter().enumerate() {
        if let Some((d, w)) = world.nearest_wall(&s.position())
            && d < radius_m
        {
            return Err(Error::invalid(
                path,
                format!("starts[{i}]"),
                format!(
                    "start ({}, {}) is {d:.3} m from walls[{w}]; expected at least the robot radius {radius_m:.3} m ({what})",
                    s.x_m, s.y_m
                ),
            ));
        }
    }
    Ok(())
}

/// A goal whose centre is closer to a wall than the robot radius lies inside (or on) a wall: the
/// robot could never reach it.
pub(super) fn check_goal_reachable(world: &World, path: &Path) -> Result<()> {
    let c = world.goal.center();
    if let Some((d, w)) = world.nearest_wall(&c)
        && d < world.robot_radius_m.max(0.5 * world.wall_thickness_m)
    {
        return Err(Error::invalid(
            path,
            "goal",
            format!(
                "the goal's centre ({:.3}, {:.3}) is {d:.3} m from walls[{w}], inside the wall or closer than the robot radius {:.3} m; expected a goal in free space",
                c.x, c.y, world.robot_radius_m
            ),
        ));
    }
    Ok(())
}

pub(super) fn is_hex_color(c: &str) -> bool {
    c.len() == 7 && c.starts_with('#') && c[1..].chars().all(|ch| ch.is_ascii_hexdigit())
}

/// The largest coordinate or length a world may have, metres: every number in metres must satisfy
/// |v| <= this. The `full` backend simulates in rapier3d's `f32`, whose spacing at 1e4 m is
/// already about a millimetre; far beyond it, positions lose the resolution a drive needs (one
/// wall at 1e6 m moves a 20-step drive's end from (2.19, 0.60) to (1.92, 0.27), because the
/// scene's extent coarsens rapier's broad phase and contact tolerances). A world of 10 km on a
/// side is far larger than any room or building the simulator is meant for.
pub const MAX_COORDINATE_M: f64 = 1e4;

/// A point written as `[x_m, y_m]`: exactly two finite numbers within [`MAX_COORDINATE_M`].
/// (Read as a list, not a `[f64; 2]`: serde would silently drop a third number.)
pub(super) fn point(v: &[f64], path: &Path, location: &str) -> Result<P2> {
    let &[x, y] = v else {
        return Err(Error::invalid(
            path,
            location,
            format!(
                "{v:?} has {} numbers; expected [x_m, y_m], two numbers in metres",
                v.len()
            ),
        ));
    };
    if !(x.is_finite() && y.is_finite()) {
        return Err(Error::invalid(
            path,
            location,
            format!("{v:?} is not a finite point; expected [x_m, y_m] in metres"),
        ));
    }
    if x.abs() > MAX_COORDINATE_M || y.abs() > MAX_COORDINATE_M {
        return Err(Error::invalid(
            path,
            location,
            format!(
                "{v:?} is too far out; expected [x_m, y_m] with both within +-{MAX_COORDINATE_M:e} m \
                 (the full backend's f32 physics loses precision beyond)"
            ),
        ));
    }
    Ok(P2::new(x, y))
}
