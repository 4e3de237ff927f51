//! Worlds load, and every kind of bad input gives an error that names the file, the item and the
//! field, and says what was expected.

use crate::common;

use qnav::world::file::{load, parse, to_toml};
use std::path::Path;

const SHIPPED: [&str; 6] = [
    "office",
    "office-transfer",
    "office-transfer-squeezed",
    "office-transfer-skewed",
    "corridors",
    "unknown",
];

#[test]
fn every_shipped_world_loads_and_round_trips() {
    for name in SHIPPED {
        let path = common::repo_path(&format!("worlds/{name}.toml"));
        let w = load(&path).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert!(w.walls.len() >= 4, "{name}: only {} walls", w.walls.len());
        assert!(!w.starts.is_empty(), "{name}: no starts");
        let again = parse(&to_toml(&w), &path).unwrap_or_else(|e| panic!("{name} re-read: {e}"));
        assert_eq!(
            w, again,
            "{name}: writing and reading back changed the world"
        );
    }
}

#[test]
fn office_is_the_papers_world() {
    let w = load(&common::repo_path("worlds/office.toml")).unwrap();
    assert_eq!(w.walls.len(), 22);
    assert_eq!(w.starts.len(), 20);
    assert_eq!(w.landmarks(), (0..22).collect::<Vec<u32>>());
    // Spot checks against the reference coordinates.
    assert_eq!(w.walls[2].segment.a, qnav::geom::P2::new(12.0, 3.5));
    assert_eq!(w.walls[21].segment.b, qnav::geom::P2::new(5.9, 1.2));
    assert!((w.starts[19].heading_rad - (-135f64).to_radians()).abs() < 1e-6);
    assert!(w.goal.contains(&qnav::geom::P2::new(14.4, 4.0)));
}

#[test]
fn unknown_world_has_no_landmarks() {
    let w = load(&common::repo_path("worlds/unknown.toml")).unwrap();
    assert!(w.landmarks().is_empty());
}

const GOOD: &str = r#"
name = "t"
[goal]
center = [1.0, 1.0]
radius_m = 0.3
[[walls]]
a = [0.0, 0.0]
b = [2.0, 0.0]
landmark = 1
[[walls]]
a = [2.0, 0.0]
b = [2.0, 2.0]
landmark = 2
[[walls]]
a = [2.0, 2.0]
b = [0.0, 2.0]
[[walls]]
a = [0.0, 2.0]
b = [0.0, 0.0]
[[starts]]
x = 0.5
y = 0.5
heading_deg = 0
"#;

/// Parses `text` as `bad.toml` and returns the error message, failing if it parsed.
fn error_of(text: &str) -> String {
    match parse(text, Path::new("worlds/bad.toml")) {
        Ok(_) => panic!("expected an error for:\n{text}"),
        Err(e) => e.to_string(),
    }
}

fn assert_mentions(msg: &str, parts: &[&str]) {
    assert!(
        msg.starts_with("worlds/bad.toml: "),
        "no file name in: {msg}"
    );
    for p in parts {
        assert!(msg.contains(p), "{msg:?} does not mention {p:?}");
    }
}

#[test]
fn the_good_case_is_good() {
    let w = parse(GOOD, Path::new("t.toml")).unwrap();
    assert_eq!(w.walls.len(), 4);
    assert_eq!(w.wall_height_m, qnav::world::file::DEFAULT_WALL_HEIGHT_M);
}

#[test]
fn integers_are_accepted_as_metres() {
    let text = GOOD.replace("a = [0.0, 0.0]", "a = [0, 0]");
    assert!(parse(&text, Path::new("t.toml")).is_ok());
}

#[test]
fn invalid_toml() {
    let msg = error_of(&GOOD.replace("radius_m = 0.3", "radius_m = = 0.3"));
    assert_mentions(&msg, &["goal", "line 5"]);
}

#[test]
fn unknown_key_in_a_wall() {
    let text = GOOD.replacen("landmark = 2", "colour = \"#ff0000\"", 1);
    let msg = error_of(&text);
    assert_mentions(&msg, &["walls[1]", "colour", "expected one of"]);
}

#[test]
fn unknown_top_level_key() {
    let msg = error_of(&format!("gravity = 9.8\n{GOOD}"));
    assert_mentions(&msg, &["top level", "gravity"]);
}

#[test]
fn nan_and_infinite_numbers() {
    let msg = error_of(&GOOD.replace("b = [2.0, 2.0]", "b = [nan, 2.0]"));
    assert_mentions(&msg, &["walls[1].b", "finite"]);
    let msg = error_of(&GOOD.replace("heading_deg = 0", "heading_deg = inf"));
    assert_mentions(&msg, &["starts[0].heading_deg", "finite"]);
    let msg = error_of(&GOOD.replace("radius_m = 0.3", "radius_m = -inf"));
    assert_mentions(&msg, &["goal.radius_m"]);
}

#[test]
fn zero_length_wall() {
    let msg = error_of(&GOOD.replace("b = [2.0, 0.0]", "b = [0.0, 0.0]"));
    assert_mentions(&msg, &["walls[0].b", "zero length"]);
}

#[test]
fn duplicate_landmark_ids() {
    let msg = error_of(&GOOD.replace("landmark = 2", "landmark = 1"));
    assert_mentions(&msg, &["walls[1].landmark", "landmark 1", "walls[0]"]);
}

#[test]
fn start_too_close_to_a_wall() {
    let msg = error_of(&GOOD.replace("x = 0.5", "x = 0.05"));
    assert_mentions(&msg, &["starts[0]", "walls[3]", "robot radius"]);
}

#[test]
fn goal_missing_empty_or_in_a_wall() {
    let no_goal = GOOD.replace("[goal]\ncenter = [1.0, 1.0]\nradius_m = 0.3\n", "");
    assert_mentions(&error_of(&no_goal), &["goal", "missing"]);
    let empty = GOOD.replace("center = [1.0, 1.0]\nradius_m = 0.3\n", "");
    assert_mentions(&error_of(&empty), &["goal", "empty"]);
    let zero = GOOD.replace("radius_m = 0.3", "radius_m = 0.0");
    assert_mentions(&error_of(&zero), &["goal.radius_m", "positive"]);
    let flat = GOOD.replace(
        "center = [1.0, 1.0]\nradius_m = 0.3",
        "polygon = [[0.5, 0.5], [1.0, 1.0], [1.5, 1.5]]",
    );
    assert_mentions(&error_of(&flat), &["goal.polygon", "empty"]);
    let in_wall = GOOD.replace("center = [1.0, 1.0]", "center = [2.0, 1.0]");
    assert_mentions(
        &error_of(&in_wall),
        &["goal", "walls[1]", "inside the wall"],
    );
}

#[test]
fn bad_colour_and_missing_parts() {
    let msg = error_of(&GOOD.replacen("landmark = 1", "landmark = 1\ncolor = \"red\"", 1));
    assert_mentions(&msg, &["walls[0].color", "#rrggbb"]);
    let msg = error_of(&GOOD.replacen("b = [2.0, 0.0]\n", "", 1));
    assert_mentions(&msg, &["walls[0]", "missing field `b`"]);
    let no_starts = GOOD.replace("[[starts]]\nx = 0.5\ny = 0.5\nheading_deg = 0\n", "");
    assert_mentions(&error_of(&no_starts), &["starts", "at least one"]);
}

#[test]
fn a_missing_file_names_the_path() {
    let e = load(Path::new("worlds/does-not-exist.toml"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("worlds/does-not-exist.toml"), "{e}");
}

#[test]
fn shipped_starts_leave_room_for_the_bundled_robot() {
    let robot = qnav::bundled::robot("diffbot").unwrap();
    for name in SHIPPED {
        let path = common::repo_path(&format!("worlds/{name}.toml"));
        let w = load(&path).unwrap();
        qnav::world::file::check_clearance(&w, robot.radius_m(), &path, "diffbot")
            .unwrap_or_else(|e| panic!("{e}"));
    }
}

#[test]
fn errors_name_the_item_under_a_commented_header() {
    let text = GOOD.replacen("[[walls]]", "[[walls]]  # the bottom wall", 2);
    let text = text.replacen("landmark = 2", "lanmark = 2", 1);
    let msg = error_of(&text);
    assert_mentions(&msg, &["walls[1]", "lanmark"]);
}

#[test]
fn a_point_with_three_numbers_is_an_error_not_a_dropped_third() {
    let msg = error_of(&GOOD.replace("a = [0.0, 2.0]", "a = [0.0, 2.0, 0.0]"));
    assert_mentions(&msg, &["walls[3].a", "3 numbers", "expected [x_m, y_m]"]);
    let msg = error_of(&GOOD.replace("center = [1.0, 1.0]", "center = [1.0]"));
    assert_mentions(&msg, &["goal.center", "expected [x_m, y_m]"]);
    let poly = GOOD.replace(
        "center = [1.0, 1.0]\nradius_m = 0.3",
        "polygon = [[0.5, 0.5], [1.5, 0.5, 9], [1.5, 1.5]]",
    );
    assert_mentions(
        &error_of(&poly),
        &["goal.polygon[1]", "expected [x_m, y_m]"],
    );
}

#[test]
fn starts_off_the_map_or_in_the_goal_are_errors() {
    let msg = error_of(&GOOD.replace("x = 0.5", "x = 5.0"));
    assert_mentions(&msg, &["starts[0]", "off the map", "bounding box"]);
    let msg = error_of(&GOOD.replace("y = 0.5", "y = -3.0"));
    assert_mentions(&msg, &["starts[0]", "off the map"]);
    let msg = error_of(&GOOD.replace("x = 0.5\ny = 0.5", "x = 1.1\ny = 1.0"));
    assert_mentions(&msg, &["starts[0]", "inside the goal"]);
    // The second start is named by its index.
    let two = format!("{GOOD}[[starts]]\nx = 1.0\ny = 0.9\nheading_deg = 0\n");
    assert_mentions(&error_of(&two), &["starts[1]", "inside the goal"]);
}

#[test]
fn a_goal_off_the_map_is_an_error() {
    let msg = error_of(&GOOD.replace("center = [1.0, 1.0]", "center = [5.0, 1.0]"));
    assert_mentions(&msg, &["goal.center", "off the map", "bounding box"]);
    let poly = GOOD.replace(
        "center = [1.0, 1.0]\nradius_m = 0.3",
        "polygon = [[1.0, 1.0], [1.5, 1.0], [3.0, 1.5]]",
    );
    assert_mentions(&error_of(&poly), &["goal.polygon[2]", "off the map"]);
}

#[test]
fn huge_numbers_are_refused_with_the_precision_limit() {
    let limit = format!("{:e} m", qnav::world::file::MAX_COORDINATE_M);
    let msg = error_of(&GOOD.replace("radius_m = 0.3", "radius_m = 1e308"));
    assert_mentions(&msg, &["goal.radius_m", "1e308", &limit, "f32"]);
    let msg = error_of(&GOOD.replace("b = [2.0, 2.0]", "b = [1e308, 2.0]"));
    assert_mentions(&msg, &["walls[1].b", "1e308", &limit, "f32"]);
    let msg = error_of(&GOOD.replace("a = [0.0, 0.0]", "a = [-2e4, 0.0]"));
    assert_mentions(&msg, &["walls[0].a", &limit]);
    let msg = error_of(&GOOD.replace("y = 0.5", "y = 1e308"));
    assert_mentions(&msg, &["starts[0].y", &limit]);
    let msg = error_of(&GOOD.replace("heading_deg = 0", "heading_deg = 1e308"));
    assert_mentions(&msg, &["starts[0].heading_deg", "360"]);
    for field in ["wall_height_m", "wall_thickness_m", "robot_radius_m"] {
        let msg = error_of(&format!("{field} = 1e308\n{GOOD}"));
        assert_mentions(&msg, &[field, &limit]);
    }
    // A world of up to the limit loads.
    let big = GOOD
        .replace("b = [2.0, 0.0]", "b = [1e4, 0.0]")
        .replace("a = [2.0, 0.0]", "a = [1e4, 0.0]");
    assert!(parse(&big, Path::new("t.toml")).is_ok());
}

#[test]
fn control_characters_in_the_name_or_description_are_errors() {
    let msg = error_of(&GOOD.replace("name = \"t\"", "name = \"t\\u001b[2J\""));
    assert_mentions(&msg, &["name", "control character U+001B"]);
    let msg = error_of(&GOOD.replace(
        "name = \"t\"",
        "name = \"t\"\ndescription = \"bell \\u0007\"",
    ));
    assert_mentions(&msg, &["description", "U+0007"]);
    let msg = error_of(&GOOD.replace("name = \"t\"", "name = \"two\\nlines\""));
    assert_mentions(&msg, &["name", "U+000A"]);
    // A description may span lines.
    let text = GOOD.replace(
        "name = \"t\"",
        "name = \"t\"\ndescription = \"\"\"\nline one\n\tline two\n\"\"\"",
    );
    assert!(parse(&text, Path::new("t.toml")).is_ok());
}
