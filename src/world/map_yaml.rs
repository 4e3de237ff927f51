//! The YAML file of an occupancy-grid map as ROS map_server and nav2's map_saver write it:
//!
//! ```yaml
//! image: map.pgm            # relative to this file's directory, or absolute
//! mode: trinary             # optional: trinary (default), scale or raw
//! resolution: 0.05          # metres per cell
//! origin: [-10.0, -10.0, 0.0]   # pose of the lower-left cell's corner: x_m, y_m, yaw_rad
//! negate: 0                 # 1: white is occupied
//! occupied_thresh: 0.65
//! free_thresh: 0.196
//! ```
//!
//! The fields and their defaults are nav2_map_server's `loadMapYaml` (navigation2,
//! `nav2_map_server/src/map_io.cpp`, commit a3a97043e): `image`, `resolution`, `origin` (three
//! numbers), `free_thresh`, `occupied_thresh` and `negate` (an integer or a boolean) are required,
//! `mode` defaults to trinary and is read without regard to case; other keys are ignored (and
//! listed in the import report). qnav reads the flat `key: value` form those tools write, with
//! plain or quoted scalars, `[a, b, c]` lists and `#` comments, not YAML's every construct.
//! Beyond what nav2 checks, the thresholds must lie in [0, 1] with `free_thresh <
//! occupied_thresh` and the resolution must be positive: otherwise every cell would be free, or
//! occupied, or both.

use crate::error::{Error, Result};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// How the image's pixel values become occupancy (map_server's `mode`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MapMode {
    /// Occupied, free or unknown by the thresholds.
    Trinary,
    /// As trinary, with the values between the thresholds scaled to costs (which a wall tracer
    /// cannot use: they count as unknown) and transparent pixels unknown.
    Scale,
    /// The grey value is the occupancy in percent, 0 to 100; anything else is unknown.
    Raw,
}

impl MapMode {
    /// The name used in the YAML file.
    pub fn name(self) -> &'static str {
        match self {
            MapMode::Trinary => "trinary",
            MapMode::Scale => "scale",
            MapMode::Raw => "raw",
        }
    }
}

/// A map's YAML file, read and checked.
#[derive(Debug, Clone, PartialEq)]
pub struct MapMeta {
    /// The YAML file itself.
    pub yaml: PathBuf,
    /// The image, resolved against the YAML file's directory.
    pub image: PathBuf,
    /// Metres per cell.
    pub resolution_m: f64,
    /// The lower-left cell's corner, metres.
    pub origin_m: [f64; 2],
    /// The map's rotation about the origin, radians counter-clockwise.
    pub origin_yaw_rad: f64,
    /// White is occupied (the thresholds keep their meaning).
    pub negate: bool,
    /// A cell whose occupancy is at least this is occupied.
    pub occupied_thresh: f64,
    /// A cell whose occupancy is at most this is free.
    pub free_thresh: f64,
    /// How pixel values become occupancy.
    pub mode: MapMode,
    /// Keys the file has that map_server does not read, in file order.
    pub ignored_keys: Vec<String>,
}

/// A scalar or a flow list, with the line it was on.
#[derive(Debug, Clone)]
enum Value {
    Scalar(String),
    List(Vec<String>),
}

/// Reads and checks a map's YAML file.
pub fn load(path: &Path) -> Result<MapMeta> {
    let text = crate::error::read_to_string(path)?;
    parse(&text, path)
}

/// Parses and checks a map's YAML text; `path` names the file in messages and is the directory a
/// relative `image` is resolved against.
pub fn parse(text: &str, path: &Path) -> Result<MapMeta> {
    let (entries, order) = entries(text, path)?;
    let get = |key: &str| -> Result<&Value> {
        entries.get(key).ok_or_else(|| {
            Error::invalid(
                path,
                key,
                format!("missing; a map_server map YAML needs {key}"),
            )
        })
    };
    let scalar = |key: &str| -> Result<&str> {
        match get(key)? {
            Value::Scalar(s) => Ok(s.as_str()),
            Value::List(_) => Err(Error::invalid(path, key, "a list; expected a single value")),
        }
    };
    let number = |key: &str, what: &str| -> Result<f64> {
        let s = scalar(key)?;
        parse_number(s).ok_or_else(|| {
            Error::invalid(path, key, format!("{s:?} is not a number; expected {what}"))
        })
    };

    let image = scalar("image")?;
    if image.is_empty() {
        return Err(Error::invalid(
            path,
            "image",
            "empty; expected the image file's name",
        ));
    }
    let image = match path.parent() {
        Some(dir) if Path::new(image).is_relative() => dir.join(image),
        _ => PathBuf::from(image),
    };

    let resolution_m = number("resolution", "metres per cell")?;
    if !(resolution_m.is_finite() && resolution_m > 0.0) {
        return Err(Error::invalid(
            path,
            "resolution",
            format!("{resolution_m} is not a positive size; expected metres per cell, like 0.05"),
        ));
    }

    let origin = match get("origin")? {
        Value::List(items) => items,
        Value::Scalar(s) => {
            return Err(Error::invalid(
                path,
                "origin",
                format!("{s:?}; expected [x_m, y_m, yaw_rad]"),
            ));
        }
    };
    let origin: Vec<f64> = origin
        .iter()
        .map(|s| parse_number(s).filter(|v| v.is_finite()))
        .collect::<Option<_>>()
        .filter(|v: &Vec<f64>| v.len() == 3)
        .ok_or_else(|| {
            Error::invalid(
                path,
                "origin",
                format!(
                    "[{}]; expected three finite numbers [x_m, y_m, yaw_rad]",
                    origin.join(", ")
                ),
            )
        })?;

    let negate = match scalar("negate")? {
        "0" => false,
        "1" => true,
        s => match s.to_ascii_lowercase().as_str() {
            "true" => true,
            "false" => false,
            _ => {
                return Err(Error::invalid(
                    path,
                    "negate",
                    format!("{s:?}; expected 0 or 1 (or false or true)"),
                ));
            }
        },
    };

    let occupied_thresh = number("occupied_thresh", "a probability in [0, 1]")?;
    let free_thresh = number("free_thresh", "a probability in [0, 1]")?;
    for (key, v) in [
        ("occupied_thresh", occupied_thresh),
        ("free_thresh", free_thresh),
    ] {
        if !(0.0..=1.0).contains(&v) {
            return Err(Error::invalid(
                path,
                key,
                format!("{v} is out of [0, 1]; expected a probability, like 0.65 or 0.196"),
            ));
        }
    }
    if occupied_thresh <= free_thresh {
        return Err(Error::invalid(
            path,
            "occupied_thresh",
            format!(
                "{occupied_thresh} is not above free_thresh {free_thresh}; expected occupied_thresh > \
                 free_thresh (a cell cannot be both free and occupied)"
            ),
        ));
    }

    let mode = match entries.get("mode") {
        None => MapMode::Trinary,
        Some(Value::List(_)) => {
            return Err(Error::invalid(
                path,
                "mode",
                "a list; expected trinary, scale or raw",
            ));
        }
        Some(Value::Scalar(s)) => match s.to_ascii_lowercase().as_str() {
            "trinary" => MapMode::Trinary,
            "scale" => MapMode::Scale,
            "raw" => MapMode::Raw,
            _ => {
                return Err(Error::invalid(
                    path,
                    "mode",
                    format!("{s:?} is not a map mode; expected trinary, scale or raw"),
                ));
            }
        },
    };

    const READ: [&str; 7] = [
        "image",
        "resolution",
        "origin",
        "negate",
        "occupied_thresh",
        "free_thresh",
        "mode",
    ];
    Ok(MapMeta {
        yaml: path.to_path_buf(),
        image,
        resolution_m,
        origin_m: [origin[0], origin[1]],
        origin_yaw_rad: origin[2],
        negate,
        occupied_thresh,
        free_thresh,
        mode,
        ignored_keys: order
            .into_iter()
            .filter(|k| !READ.contains(&k.as_str()))
            .collect(),
    })
}

/// A YAML number: decimal, with an optional sign, fraction and exponent (`.inf` and `.nan` are
/// read too, and refused by the callers as not finite).
fn parse_number(s: &str) -> Option<f64> {
    match s.to_ascii_lowercase().as_str() {
        ".inf" | "+.inf" => return Some(f64::INFINITY),
        "-.inf" => return Some(f64::NEG_INFINITY),
        ".nan" => return Some(f64::NAN),
        _ => {}
    }
    let ok = !s.is_empty()
        && s.chars()
            .all(|c| c.is_ascii_digit() || matches!(c, '+' | '-' | '.' | 'e' | 'E'));
    ok.then(|| s.parse().ok()).flatten()
}

/// The file's `key: value` entries and the keys in file order.
fn entries(text: &str, path: &Path) -> Result<(BTreeMap<String, Value>, Vec<String>)> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let mut map = BTreeMap::new();
    let mut order = Vec::new();
    for (i, raw) in text.lines().enumerate() {
        let line_no = i + 1;
        let at = |msg: String| Error::invalid(path, format!("line {line_no}"), msg);
        let line = strip_comment(raw);
        let t = line.trim();
        if t.is_empty() || t == "---" || t == "..." || t.starts_with('%') {
            continue;
        }
        if line.starts_with([' ', '\t']) {
            return Err(at(format!(
                "{t:?} is indented; expected the flat `key: value` lines a map_server YAML has"
            )));
        }
        let Some((key, value)) = t.split_once(':') else {
            return Err(at(format!(
                "{t:?} is not `key: value`; expected the flat `key: value` lines a map_server YAML has"
            )));
        };
        let key = unquote(key.trim()).map_err(&at)?;
        if key.is_empty() {
            return Err(at("an empty key; expected `key: value`".to_owned()));
        }
        let value = value.trim();
        let value = if let Some(inner) = value.strip_prefix('[') {
            let inner = inner.strip_suffix(']').ok_or_else(|| {
                at(format!(
                    "{value:?} opens a list it does not close on this line; expected [a, b, c]"
                ))
            })?;
            let items = if inner.trim().is_empty() {
                Vec::new()
            } else {
                inner
                    .split(',')
                    .map(|s| unquote(s.trim()))
                    .collect::<std::result::Result<Vec<_>, _>>()
                    .map_err(&at)?
            };
            Value::List(items)
        } else if value.starts_with(['{', '|', '>', '&', '*', '!']) {
            return Err(at(format!(
                "{value:?} is a YAML construct map_server files do not use; expected a plain value"
            )));
        } else {
            Value::Scalar(unquote(value).map_err(&at)?)
        };
        if map.insert(key.clone(), value).is_some() {
            return Err(Error::invalid(
                path,
                key,
                format!("given twice (again on line {line_no}); expected each key once"),
            ));
        }
        order.push(key);
    }
    Ok((map, order))
}

/// The line without its comment: a `#` at the start or after a blank, outside quotes.
fn strip_comment(line: &str) -> &str {
    let mut quote: Option<char> = None;
    let mut prev = ' ';
    for (i, c) in line.char_indices() {
        match quote {
            Some(q) if c == q => quote = None,
            Some(_) => {}
            None if c == '"' || c == '\'' => quote = Some(c),
            None if c == '#' && (prev == ' ' || prev == '\t' || i == 0) => return &line[..i],
            None => {}
        }
        prev = c;
    }
    line
}

/// A scalar without its quotes: `"a b"`, `'a b'` or `a b`. Double quotes take the escapes
/// `\"` and `\\`.
fn unquote(s: &str) -> std::result::Result<String, String> {
    for q in ['"', '\''] {
        if let Some(rest) = s.strip_prefix(q) {
            let inner = rest
                .strip_suffix(q)
                .ok_or_else(|| format!("{s:?} opens a quote it does not close"))?;
            return Ok(if q == '"' {
                inner.replace("\\\"", "\"").replace("\\\\", "\\")
            } else {
                inner.replace("''", "'")
            });
        }
    }
    Ok(s.to_owned())
}
