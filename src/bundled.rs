//! The worlds and robots that ship with qnav, compiled into the binary so that `--world office`
//! and `--robot diffbot` work from any directory. A path to an existing file always wins over a
//! bundled name.

use crate::error::{Error, Result};
use crate::robot::DiffDrive;
use crate::robot::urdf::XacroArgs;
use crate::world::World;
use crate::world::regions::Region;
use std::path::Path;

/// Bundled worlds: (name, path in the repository, TOML text).
pub const WORLDS: [(&str, &str, &str); 7] = [
    (
        "office",
        "worlds/office.toml",
        include_str!("../worlds/office.toml"),
    ),
    (
        "office-transfer",
        "worlds/office-transfer.toml",
        include_str!("../worlds/office-transfer.toml"),
    ),
    (
        "office-transfer-squeezed",
        "worlds/office-transfer-squeezed.toml",
        include_str!("../worlds/office-transfer-squeezed.toml"),
    ),
    (
        "office-transfer-skewed",
        "worlds/office-transfer-skewed.toml",
        include_str!("../worlds/office-transfer-skewed.toml"),
    ),
    (
        "office-transfer-skewed-mild",
        "worlds/office-transfer-skewed-mild.toml",
        include_str!("../worlds/office-transfer-skewed-mild.toml"),
    ),
    (
        "corridors",
        "worlds/corridors.toml",
        include_str!("../worlds/corridors.toml"),
    ),
    (
        "unknown",
        "worlds/unknown.toml",
        include_str!("../worlds/unknown.toml"),
    ),
];

/// Bundled robots: (name, path in the repository, URDF text).
pub const ROBOTS: [(&str, &str, &str); 2] = [
    (
        "diffbot",
        "robots/diffbot.urdf",
        include_str!("../robots/diffbot.urdf"),
    ),
    (
        "widebot",
        "robots/widebot.urdf",
        include_str!("../robots/widebot.urdf"),
    ),
];

/// Loads a world from a file path, or a bundled world by name (`office`, `worlds/office.toml`),
/// or a world of Table 2's angle family by name (`office-transfer-angle-75`: generated from
/// `office-transfer`, [`crate::world::angles`]).
pub fn world(name_or_path: &str) -> Result<World> {
    Ok(world_annotated(name_or_path)?.0)
}

/// [`world`] with the regions its file names (none for a world without `[[regions]]`).
pub fn world_annotated(name_or_path: &str) -> Result<(World, Vec<Region>)> {
    let path = Path::new(name_or_path);
    if path.is_file() {
        return crate::world::file::load_annotated(path);
    }
    if let Some(theta_deg) = crate::world::angles::parse(name_or_path) {
        let theta_deg = theta_deg?;
        return Ok((
            crate::world::angles::sheared(&world(crate::world::angles::BASE)?, theta_deg)?,
            Vec::new(),
        ));
    }
    match WORLDS
        .iter()
        .find(|(name, p, _)| *name == name_or_path || *p == name_or_path)
    {
        Some((_, p, text)) => crate::world::file::parse_annotated(text, Path::new(p)),
        None => {
            let family = format!("{}DEG (DEG in (0, 90])", crate::world::angles::PREFIX);
            let mut names = WORLDS.map(|w| w.0).to_vec();
            names.push(&family);
            Err(not_found("world", name_or_path, &names))
        }
    }
}

/// Loads a robot from a URDF path, or a bundled robot by name (`diffbot`, `robots/diffbot.urdf`).
pub fn robot(name_or_path: &str) -> Result<DiffDrive> {
    robot_with_args(name_or_path, &XacroArgs::new())
}

/// [`robot`] with values for the description's `<xacro:arg>`s (the bundled robots declare none).
pub fn robot_with_args(name_or_path: &str, args: &XacroArgs) -> Result<DiffDrive> {
    let path = Path::new(name_or_path);
    if path.is_file() {
        return crate::robot::urdf::load_with_args(path, args);
    }
    match ROBOTS
        .iter()
        .find(|(name, p, _)| *name == name_or_path || *p == name_or_path)
    {
        Some((_, p, text)) => crate::robot::urdf::parse_with_args(text, Path::new(p), args),
        None => Err(not_found(
            "robot",
            name_or_path,
            ROBOTS.map(|r| r.0).as_slice(),
        )),
    }
}

fn not_found(field: &str, given: &str, names: &[&str]) -> Error {
    Error::config(
        field,
        format!(
            "{given:?} is neither a file nor a bundled name; expected a path or one of {}",
            names.join(", ")
        ),
    )
}
