//! URDF loading: the shipped robots, published-style robots, urdf-rs 0.9 gotchas and the errors.

use qnav::Error;
use qnav::robot::DiffDrive;
use qnav::robot::urdf::{XacroArgs, load, load_with_args, parse, parse_with_args};
use std::path::{Path, PathBuf};

fn repo(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(rel)
}

fn fixture(name: &str) -> PathBuf {
    repo("tests/fixtures/urdf").join(name)
}

fn load_ok(path: &Path) -> DiffDrive {
    match load(path) {
        Ok(d) => d,
        Err(e) => panic!("{} should load: {e}", path.display()),
    }
}

#[track_caller]
fn near(actual: f64, expected: f64, tol: f64, what: &str) {
    assert!(
        (actual - expected).abs() <= tol,
        "{what}: {actual} is not within {tol} of {expected}"
    );
}

/// Loads a fixture that must fail and returns (location, message), checking that the error is an
/// `Invalid` naming the file.
#[track_caller]
fn invalid(name: &str) -> (String, String) {
    let path = fixture(name);
    match load(&path) {
        Ok(d) => panic!("{name} should not load, got {d:?}"),
        Err(e) => {
            let text = e.to_string();
            assert!(
                text.contains(name),
                "message does not name the file: {text}"
            );
            match e {
                Error::Invalid {
                    path: p,
                    location,
                    message,
                } => {
                    assert_eq!(p, path);
                    (location, message)
                }
                other => panic!("{name}: expected Error::Invalid, got {other:?}"),
            }
        }
    }
}

#[track_caller]
fn contains_all(text: &str, parts: &[&str]) {
    for p in parts {
        assert!(text.contains(p), "`{p}` missing from: {text}");
    }
}

fn print(d: &DiffDrive) {
    println!(
        "{}: r {} sep {} axle {} footprint x [{}, {}] y [{}, {}] size {} height {} mass {} \
         vmax {:?} sensor {} at ({}, {}, {}) yaw {}",
        d.name,
        d.wheel_radius_m,
        d.wheel_separation_m,
        d.axle_height_m,
        d.footprint.min_x_m,
        d.footprint.max_x_m,
        d.footprint.min_y_m,
        d.footprint.max_y_m,
        d.size_m(),
        d.height_m,
        d.mass_kg,
        d.max_wheel_speed_radps,
        d.sensor.link,
        d.sensor.x_m,
        d.sensor.y_m,
        d.sensor.z_m,
        d.sensor.yaw_rad
    );
}

const EXACT: f64 = 1e-9;

#[test]
fn diffbot_has_the_documented_numbers() {
    let d = load_ok(&repo("robots/diffbot.urdf"));
    print(&d);
    assert_eq!(d.name, "diffbot");
    assert_eq!(d.base_link, "base_link");
    assert_eq!(d.left_wheel_joint, "wheel_left_joint");
    assert_eq!(d.right_wheel_joint, "wheel_right_joint");
    near(d.wheel_radius_m, 0.033, EXACT, "wheel radius");
    near(d.wheel_separation_m, 0.16, EXACT, "wheel separation");
    near(d.axle_height_m, 0.033, EXACT, "axle height");
    near(d.footprint.min_x_m, -0.10, EXACT, "min x");
    near(d.footprint.max_x_m, 0.10, EXACT, "max x");
    near(d.footprint.min_y_m, -0.10, EXACT, "min y");
    near(d.footprint.max_y_m, 0.10, EXACT, "max y");
    near(d.size_m(), 0.20, EXACT, "size");
    near(d.height_m, 0.115, EXACT, "height");
    near(d.mass_kg, 1.32, EXACT, "mass");
    near(
        d.max_wheel_speed_radps.unwrap(),
        6.5,
        EXACT,
        "wheel speed limit",
    );
    assert_eq!(d.sensor.link, "base_scan");
    near(d.sensor.x_m, -0.02, EXACT, "sensor x");
    near(d.sensor.y_m, 0.0, EXACT, "sensor y");
    near(d.sensor.z_m, 0.10, EXACT, "sensor z");
    near(d.sensor.yaw_rad, 0.0, EXACT, "sensor yaw");
    assert_eq!(d.footprint.disc_radius_m(), Some(0.1), "round shell");
    near(d.radius_m(), 0.1, EXACT, "turning radius of the outline");
}

#[test]
fn a_robot_is_round_only_when_everything_lies_inside_its_widest_upright_cylinder() {
    let text = std::fs::read_to_string(repo("robots/diffbot.urdf")).unwrap();
    let round = parse(&text, Path::new("diffbot.urdf")).unwrap();
    assert!(round.footprint.round);
    // A bumper reaching the shell's edge at its corners sticks out of the disc: the outline is
    // then the box around everything.
    let bumper = r#"<collision>
      <origin xyz="0.09 0 0.020" rpy="0 0 0"/>
      <geometry>
        <box size="0.02 0.20 0.02"/>
      </geometry>
    </collision>
    <!-- Front bumper strip"#;
    let boxy = parse(
        &text.replace("<!-- Front bumper strip", bumper),
        Path::new("bumper.urdf"),
    )
    .unwrap();
    assert!(!boxy.footprint.round);
    near(boxy.footprint.max_x_m, 0.1, EXACT, "bumper front");
    near(boxy.radius_m(), 0.1f64.hypot(0.1), EXACT, "box corners");
    // A shell lying on its side is no outline either.
    let lying = parse(
        &text.replacen(
            r#"<origin xyz="0 0 0.040" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.1" length="0.07"/>
      </geometry>
    </collision>"#,
            r#"<origin xyz="0 0 0.040" rpy="1.5707963267948966 0 0"/>
      <geometry>
        <cylinder radius="0.1" length="0.07"/>
      </geometry>
    </collision>"#,
            1,
        ),
        Path::new("lying.urdf"),
    )
    .unwrap();
    assert!(!lying.footprint.round, "{:?}", lying.footprint);
    assert!(!load_ok(&repo("robots/widebot.urdf")).footprint.round);
}

#[test]
fn widebot_has_the_documented_numbers() {
    let d = load_ok(&repo("robots/widebot.urdf"));
    print(&d);
    assert_eq!(d.name, "widebot");
    assert_eq!(d.base_link, "base_link");
    assert_eq!(d.left_wheel_joint, "left_wheel_joint");
    assert_eq!(d.right_wheel_joint, "right_wheel_joint");
    near(d.wheel_radius_m, 0.06, EXACT, "wheel radius");
    near(d.wheel_separation_m, 0.36, EXACT, "wheel separation");
    near(d.axle_height_m, 0.06, EXACT, "axle height");
    // The robot frame is under the axle, 0.08 m ahead of base_link (the chassis centre).
    near(d.footprint.min_x_m, -0.28, EXACT, "min x");
    near(d.footprint.max_x_m, 0.12, EXACT, "max x");
    near(d.footprint.min_y_m, -0.20, EXACT, "min y");
    near(d.footprint.max_y_m, 0.20, EXACT, "max y");
    near(d.size_m(), 0.40, EXACT, "size");
    near(d.height_m, 0.25, EXACT, "height");
    near(d.mass_kg, 6.0, EXACT, "mass");
    near(
        d.max_wheel_speed_radps.unwrap(),
        10.0,
        EXACT,
        "wheel speed limit",
    );
    // `laser` beats the `laser_mount` bracket it sits on.
    assert_eq!(d.sensor.link, "laser");
    near(d.sensor.x_m, 0.04, EXACT, "sensor x");
    near(d.sensor.y_m, 0.0, EXACT, "sensor y");
    near(d.sensor.z_m, 0.225, EXACT, "sensor z");
    near(d.sensor.yaw_rad, 0.0, EXACT, "sensor yaw");
}

#[test]
fn turtlebot3_burger_style_file_loads() {
    // rpy="-1.57 0 0" is 0.0008 rad off pi/2: the wheels' y positions shrink by ~5e-8.
    let d = load_ok(&fixture("turtlebot3_burger_like.urdf"));
    print(&d);
    assert_eq!(d.base_link, "base_link");
    assert_eq!(d.left_wheel_joint, "wheel_left_joint");
    assert_eq!(d.right_wheel_joint, "wheel_right_joint");
    near(d.wheel_radius_m, 0.033, EXACT, "wheel radius");
    near(d.wheel_separation_m, 0.16, 1e-3, "wheel separation");
    near(d.axle_height_m, 0.033, 1e-6, "axle height");
    // Chassis box 0.14 m long centred 0.032 m behind the axle.
    near(d.footprint.min_x_m, -0.102, 1e-6, "min x");
    near(d.footprint.max_x_m, 0.038, 1e-6, "max x");
    // Wheels reach y = 0.08 + 0.009.
    near(d.footprint.max_y_m, 0.089, 1e-4, "max y");
    near(d.footprint.min_y_m, -0.089, 1e-4, "min y");
    // Scanner cylinder top: 0.010 + 0.172 - 0.0065 + 0.0315 / 2.
    near(d.height_m, 0.19125, 1e-6, "height");
    near(d.mass_kg, 0.975, EXACT, "mass");
    assert_eq!(
        d.max_wheel_speed_radps, None,
        "no <limit> on the wheel joints"
    );
    assert_eq!(d.sensor.link, "base_scan");
    near(d.sensor.x_m, -0.032, 1e-6, "sensor x");
    near(d.sensor.z_m, 0.182, 1e-6, "sensor z");
    near(d.sensor.yaw_rad, 0.0, EXACT, "sensor yaw");
}

#[test]
fn kobuki_style_file_with_extra_elements_loads() {
    // urdf-rs 0.9 drops unknown elements at the top level and inside links and joints; the
    // <origin> elements after <geometry> are read.
    let d = load_ok(&fixture("kobuki_like.urdf"));
    print(&d);
    near(d.wheel_radius_m, 0.035, EXACT, "wheel radius");
    near(d.wheel_separation_m, 0.23, EXACT, "wheel separation");
    near(d.axle_height_m, 0.035, EXACT, "axle height");
    // The base cylinder (r = 0.175, centred on the axle) is the widest part.
    near(d.footprint.min_x_m, -0.175, EXACT, "min x");
    near(d.footprint.max_x_m, 0.175, EXACT, "max x");
    near(d.footprint.min_y_m, -0.175, EXACT, "min y");
    near(d.footprint.max_y_m, 0.175, EXACT, "max y");
    // Camera box top: ground is 0.0002 below base_footprint (wheel bottom), camera at
    // 0.0102 + 0.287, box half height 0.036.
    near(d.height_m, 0.0102 + 0.287 + 0.036 - 0.0002, 1e-9, "height");
    near(
        d.mass_kg,
        2.4 + 4.0 * 0.01 + 0.001 + 0.0001 + 0.52 + 0.17,
        EXACT,
        "mass",
    );
    // No scan/laser/lidar link (the gazebo sensor called lidar is not a link): default frame.
    assert_eq!(d.sensor.link, "default");
    near(d.sensor.x_m, 0.0, EXACT, "sensor x");
    near(d.sensor.y_m, 0.0, EXACT, "sensor y");
    near(d.sensor.z_m, d.height_m, EXACT, "sensor z");
    near(d.sensor.yaw_rad, 0.0, EXACT, "sensor yaw");
}

/// The body shared by the small fixtures: chassis box 0.2 x 0.16 x 0.08 centred 0.05 m behind the
/// axle, wheels r = 0.04 at y = +-0.1 (0.02 wide), a ball caster r = 0.02 at x = -0.12.
#[track_caller]
fn assert_small_fixture_body(d: &DiffDrive) {
    near(d.wheel_radius_m, 0.04, EXACT, "wheel radius");
    near(d.wheel_separation_m, 0.2, EXACT, "wheel separation");
    near(d.axle_height_m, 0.04, EXACT, "axle height");
    near(d.footprint.min_x_m, -0.15, EXACT, "min x");
    near(d.footprint.max_x_m, 0.05, EXACT, "max x");
    near(d.footprint.min_y_m, -0.11, EXACT, "min y");
    near(d.footprint.max_y_m, 0.11, EXACT, "max y");
    near(d.height_m, 0.13, EXACT, "height");
}

#[test]
fn missing_axis_means_the_urdf_default_x() {
    // urdf-rs 0.9 gives [1,0,0] for a missing <axis>; the joints are yawed so x is lateral.
    let d = load_ok(&fixture("missing_axis.urdf"));
    assert_small_fixture_body(&d);
    near(d.mass_kg, 1.75, EXACT, "mass");
}

#[test]
fn origin_after_geometry_is_used() {
    // If the late <origin> were ignored, the wheel cylinders would stand upright (an error) and
    // the chassis box would sit around base_link's origin.
    let d = load_ok(&fixture("origin_after_geometry.urdf"));
    assert_small_fixture_body(&d);
}

#[test]
fn wheel_with_mesh_collision_takes_its_radius_from_the_visual_cylinder() {
    let d = load_ok(&fixture("mesh_wheels_visual_cylinder.urdf"));
    near(d.wheel_radius_m, 0.05, EXACT, "wheel radius");
    near(d.wheel_separation_m, 0.2, EXACT, "wheel separation");
    // The visual cylinders (0.03 wide) stand in for the mesh in the footprint.
    near(d.footprint.max_y_m, 0.115, EXACT, "max y");
    near(d.footprint.min_y_m, -0.115, EXACT, "min y");
    // lidar_link (yawed 0.5 rad) rather than its frame-only lidar_mount.
    assert_eq!(d.sensor.link, "lidar_link");
    near(d.sensor.x_m, -0.02, EXACT, "sensor x");
    near(d.sensor.y_m, 0.01, EXACT, "sensor y");
    // Axle 0.01 above base_link, so the ground is 0.05 - 0.01 below it; lidar 0.11 above.
    near(d.sensor.z_m, 0.15, EXACT, "sensor z");
    near(d.sensor.yaw_rad, 0.5, EXACT, "sensor yaw");
}

#[test]
fn with_four_lateral_wheels_the_left_right_pair_drives() {
    let d = load_ok(&fixture("four_wheels.urdf"));
    assert_eq!(d.left_wheel_joint, "wheel_left_joint");
    assert_eq!(d.right_wheel_joint, "wheel_right_joint");
    near(d.wheel_separation_m, 0.2, EXACT, "wheel separation");
    // The support wheels still count in the footprint: x down to -0.12 - 0.04.
    near(d.footprint.min_x_m, -0.16, EXACT, "min x");
}

#[test]
fn xacro_macros_are_rejected_with_the_command_to_run() {
    // The <xacro:property> on line 4 is expanded; the <xacro:macro> on line 5 is not.
    let (loc, msg) = invalid("xacro_robot.urdf.xacro");
    assert_eq!(loc, "line 5");
    contains_all(
        &msg,
        &[
            "<xacro:macro> is not supported",
            "qnav expands only <xacro:arg>",
            "xacro xacro_robot.urdf.xacro > xacro_robot.urdf",
        ],
    );
}

const BURGER: &str = "turtlebot3_burger_namespaced.urdf";

fn burger_text() -> String {
    std::fs::read_to_string(fixture(BURGER)).unwrap()
}

/// The burger fixture with `line` inserted as line `at` (1-based), parsed.
fn burger_with_line(at: usize, line: &str) -> qnav::Result<DiffDrive> {
    let text = burger_text();
    let mut lines: Vec<&str> = text.lines().collect();
    lines.insert(at - 1, line);
    parse(&lines.join("\n"), Path::new(BURGER))
}

/// The (location, message) of an error that must be an `Invalid` about the burger fixture.
#[track_caller]
fn burger_invalid(result: qnav::Result<DiffDrive>) -> (String, String) {
    match result {
        Err(Error::Invalid {
            path,
            location,
            message,
        }) => {
            assert_eq!(path, Path::new(BURGER));
            (location, message)
        }
        other => panic!("expected Error::Invalid, got {other:?}"),
    }
}

#[test]
fn turtlebot3_burger_with_xacro_namespace_loads_with_the_default() {
    let d = load_ok(&fixture(BURGER));
    print(&d);
    assert_eq!(d.name, "turtlebot3_burger");
    assert_eq!(d.base_link, "base_link");
    assert_eq!(d.left_wheel_joint, "wheel_left_joint");
    assert_eq!(d.right_wheel_joint, "wheel_right_joint");
    near(d.wheel_radius_m, 0.033, EXACT, "wheel radius");
    // ${wheel_separation/2} and ${-(wheel_separation / 2)}, turned by ${-pi/2}: exact.
    near(d.wheel_separation_m, 0.160, EXACT, "wheel separation");
    near(d.axle_height_m, 0.033, EXACT, "axle height");
    near(d.footprint.min_x_m, -0.102, 1e-6, "min x");
    // Wheels reach y = 0.08 + 0.018 / 2.
    near(d.footprint.max_y_m, 0.089, EXACT, "max y");
    near(d.mass_kg, 1.001_732_92, 1e-9, "mass");
    assert_eq!(d.sensor.link, "base_scan");
    near(d.sensor.z_m, 0.182, 1e-6, "sensor z");
    // The spec's URDF is the expanded text, line for line, for the full backend to read.
    assert_eq!(d.urdf.lines().count(), burger_text().lines().count());
    // Comments stay as they are: the fixture's mention `${namespace}` and `$(find ...)`.
    for left in ["\"${", "$(arg", "<xacro:arg", "<xacro:property"] {
        assert!(!d.urdf.contains(left), "`{left}` left in:\n{}", d.urdf);
    }
    assert!(
        d.urdf
            .contains(r#"<origin xyz="0.0 0.08 0.023" rpy="-1.5707963267948966 0 0"/>"#)
    );
    assert!(d.urdf.contains(r#"<origin xyz="0.0 -0.08 0.023""#));
    assert!(
        d.urdf
            .contains(r#"<cylinder length="0.018" radius="0.033"/>"#)
    );
}

#[test]
fn a_namespace_argument_prefixes_every_link_and_joint() {
    let args = XacroArgs::new().with("namespace", "tb3_");
    let d = load_with_args(&fixture(BURGER), &args).unwrap();
    assert_eq!(d.base_link, "tb3_base_link");
    assert_eq!(d.left_wheel_joint, "tb3_wheel_left_joint");
    assert_eq!(d.right_wheel_joint, "tb3_wheel_right_joint");
    assert_eq!(d.sensor.link, "tb3_base_scan");
    near(d.wheel_radius_m, 0.033, EXACT, "wheel radius");
    near(d.wheel_separation_m, 0.160, EXACT, "wheel separation");
    // In text as well as in attributes.
    assert!(d.urdf.contains("<frame_name>tb3_base_scan</frame_name>"));
    assert!(d.urdf.contains(r#"<gazebo reference="tb3_base_scan">"#));
    // The same through parse_with_args, and through the bundled-or-path loader.
    let text = burger_text();
    assert_eq!(parse_with_args(&text, &fixture(BURGER), &args).unwrap(), d);
    let path = fixture(BURGER).display().to_string();
    assert_eq!(qnav::bundled::robot_with_args(&path, &args).unwrap(), d);
}

#[test]
fn xml_specials_in_an_argument_value_stay_what_they_are() {
    // A value given on the command line is text, not XML: `&` is an ampersand, not an entity.
    let args = XacroArgs::new().with("namespace", "a&b<\"c'_");
    let d = load_with_args(&fixture(BURGER), &args).unwrap();
    assert_eq!(d.base_link, "a&b<\"c'_base_link");
    assert_eq!(d.left_wheel_joint, "a&b<\"c'_wheel_left_joint");
}

/// The diffbot with `levels` xacro properties, each the one before it twice (`p0` is "ab"), and
/// a link named by the last: xacro's billion laughs, 2^(levels + 1) bytes.
fn property_bomb(levels: usize) -> String {
    let text = std::fs::read_to_string(crate::common::repo_path("robots/diffbot.urdf")).unwrap();
    let mut head = String::from(
        "<robot name=\"diffbot\" xmlns:xacro=\"http://www.ros.org/wiki/xacro\">\n\
         <xacro:property name=\"p0\" value=\"ab\"/>\n",
    );
    for i in 0..levels {
        head.push_str(&format!(
            "<xacro:property name=\"p{}\" value=\"${{p{i}}}${{p{i}}}\"/>\n",
            i + 1
        ));
    }
    text.replace("<robot name=\"diffbot\">", &head).replace(
        "<link name=\"base_footprint\"/>",
        &format!("<link name=\"base_footprint\"/><link name=\"${{p{levels}}}\"/>"),
    )
}

#[test]
fn a_xacro_property_bomb_is_refused_before_it_takes_the_memory() {
    let path = Path::new("bomb.urdf");
    // 2^61 bytes asked for; refused at the level that would pass 16 MiB, naming its line.
    let bomb = property_bomb(60);
    let line = 1 + bomb
        .lines()
        .position(|l| l.contains("name=\"p23\""))
        .unwrap();
    match parse_with_args(&bomb, path, &XacroArgs::new()) {
        Err(Error::Invalid {
            location, message, ..
        }) => {
            assert_eq!(location, format!("line {line}"), "{message}");
            contains_all(
                &message,
                &["`${p22}`", "past 16 MiB", "the most qnav expands"],
            );
        }
        other => panic!("expected Error::Invalid, got {other:?}"),
    }
    assert_eq!(qnav::robot::urdf::MAX_EXPANSION_BYTES, 16 << 20);
    // A smaller one expands, and the error about its 131,072-character link name shows the
    // name cut, with its length, instead of the whole expansion.
    let e = parse_with_args(&property_bomb(16), path, &XacroArgs::new())
        .unwrap_err()
        .to_string();
    assert!(e.len() < 1000, "{} bytes: {e}", e.len());
    contains_all(&e, &["[131078 characters]", "separate trees"]);
}

#[test]
fn an_argument_the_file_does_not_declare_is_an_error_naming_it() {
    let args: XacroArgs = [("nmspace", "tb3_")].into_iter().collect();
    match load_with_args(&fixture(BURGER), &args) {
        Err(Error::Config { field, message }) => {
            assert_eq!(field, "xacro_args");
            contains_all(&message, &["`nmspace`", BURGER, "namespace"]);
        }
        other => panic!("expected Error::Config, got {other:?}"),
    }
    match qnav::bundled::robot_with_args("diffbot", &args) {
        Err(Error::Config { field, message }) => {
            assert_eq!(field, "xacro_args");
            contains_all(&message, &["`nmspace`", "declares no <xacro:arg>"]);
        }
        other => panic!("expected Error::Config, got {other:?}"),
    }
}

#[test]
fn each_unsupported_xacro_construct_is_an_error_with_its_line() {
    // Line 15 is the blank line after the commented-out include.
    for element in [
        "xacro:macro",
        "xacro:include",
        "xacro:if",
        "xacro:unless",
        "xacro:call",
        "xacro:element",
        "xacro:insert_block",
    ] {
        let (loc, msg) =
            burger_invalid(burger_with_line(15, &format!("  <{element} name=\"m\"/>")));
        assert_eq!(loc, "line 15", "{element}");
        contains_all(
            &msg,
            &[
                &format!("<{element}> is not supported"),
                "xacro turtlebot3_burger_namespaced.urdf > turtlebot3_burger_namespaced.expanded.urdf",
            ],
        );
    }
    let (loc, msg) = burger_invalid(burger_with_line(15, "  <xacro:wheel side=\"left\"/>"));
    assert_eq!(loc, "line 15");
    contains_all(&msg, &["<xacro:wheel> is not a xacro element qnav knows"]);
}

#[test]
fn expressions_outside_the_arithmetic_are_errors_with_their_line() {
    let deep = format!("{}1{}", "(".repeat(100), ")".repeat(100));
    for (value, parts) in [
        (
            "${radians(90)}",
            &["`${radians(90)}`", "calls a function"][..],
        ),
        ("${namespace + 'x'}", &["string literals"][..]),
        ("${wheel_radius ** 2}", &["`**` is not supported"][..]),
        (
            "${wheel_diameter / 2}",
            &["undefined property `wheel_diameter`"][..],
        ),
        (
            "${wheel_diameter}",
            &["undefined property `wheel_diameter`"][..],
        ),
        (
            "0 ${wheel_radius",
            &["`${wheel_radius` has no closing `}`"][..],
        ),
        (
            "$(arg robot_name)",
            &["`$(arg robot_name)`", "no <xacro:arg name=\"robot_name\">"][..],
        ),
        (
            &*format!("${{{deep}}}"),
            &["parentheses nest deeper than 64 levels"][..],
        ),
    ] {
        let line = format!("  <xacro:property name=\"p\" value=\"{value}\"/>");
        let (loc, msg) = burger_invalid(burger_with_line(15, &line));
        assert_eq!(loc, "line 15", "{value}: {msg}");
        contains_all(&msg, parts);
    }
}

#[test]
fn errors_after_the_expansion_point_at_the_line_in_the_file() {
    let text = burger_text();
    let target = r#"<cylinder length="${wheel_width}" radius="${wheel_radius}"/>"#;
    let line = 1 + text.lines().position(|l| l.contains(target)).unwrap();
    let bad = text.replacen(
        target,
        r#"<cylinder length="${wheel_width}" radius="${wheel_radius} 1"/>"#,
        1,
    );
    let (loc, msg) = burger_invalid(parse(&bad, Path::new(BURGER)));
    assert_eq!(
        loc,
        "link[wheel_left_link].collision[0].geometry.cylinder.radius"
    );
    contains_all(
        &msg,
        &["\"0.033 1\"", &format!("(line {line})"), "found 2 numbers"],
    );
}

#[test]
fn robot_without_wheels_is_rejected() {
    let (loc, msg) = invalid("no_wheels.urdf");
    assert_eq!(loc, "joints");
    // The spinning lidar is a continuous joint but not a wheel; the message lists it.
    contains_all(
        &msg,
        &["no drive wheels", "lidar_spin_joint (axis [0,0,1])"],
    );
}

#[test]
fn robot_with_one_wheel_is_rejected() {
    let (loc, msg) = invalid("one_wheel.urdf");
    assert_eq!(loc, "joint[wheel_left_joint]");
    contains_all(&msg, &["only one drive wheel", "expected two"]);
}

#[test]
fn wheels_on_one_side_are_rejected() {
    let (loc, msg) = invalid("wheels_same_side.urdf");
    assert_eq!(loc, "joint[wheel_a_joint]");
    contains_all(&msg, &["wheel_a_joint, wheel_b_joint", "left (+y) side"]);
}

#[test]
fn non_parallel_wheel_axes_are_rejected() {
    let (loc, msg) = invalid("non_parallel_axes.urdf");
    assert_eq!(loc, "joint[wheel_left_joint].axis");
    contains_all(
        &msg,
        &[
            "wheel axes are not parallel (left [0,0,1], right [1,0,0]",
            "expected parallel axes",
        ],
    );
}

#[test]
fn mesh_only_chassis_collision_is_rejected() {
    let (loc, msg) = invalid("mesh_only_chassis.urdf");
    assert_eq!(loc, "link[base_link].collision[0].geometry");
    contains_all(
        &msg,
        &[
            "mesh collisions are not supported",
            "chassis.stl",
            "base_link",
        ],
    );
}

#[test]
fn zero_total_mass_is_rejected() {
    let (loc, msg) = invalid("zero_mass.urdf");
    assert_eq!(loc, "link[*].inertial.mass");
    contains_all(&msg, &["sum to 0 kg"]);
}

#[test]
fn malformed_xml_is_rejected_with_the_line() {
    let (loc, msg) = invalid("malformed.urdf");
    assert_eq!(loc, "line 13");
    contains_all(
        &msg,
        &["malformed XML", "</robot> closes <link> opened on line 5"],
    );
}

#[test]
fn unexpanded_substitution_is_rejected() {
    let (loc, msg) = invalid("unexpanded_optenv.urdf");
    assert_eq!(loc, "joint[imu_joint].origin.rpy");
    contains_all(
        &msg,
        &[
            "unexpanded substitution `$(optenv ROBOT_IMU_RPY 0 0 0)`",
            "xacro",
        ],
    );
}

#[test]
fn missing_file_is_an_io_error_naming_it() {
    let path = fixture("does_not_exist.urdf");
    match load(&path) {
        Err(Error::Io { path: p, .. }) => assert_eq!(p, path),
        other => panic!("expected Error::Io, got {other:?}"),
    }
}

#[test]
fn parse_uses_the_path_only_for_messages() {
    let text = std::fs::read_to_string(repo("robots/diffbot.urdf")).unwrap();
    let a = parse(&text, Path::new("somewhere/else.urdf")).unwrap();
    let b = load_ok(&repo("robots/diffbot.urdf"));
    assert_eq!(a, b);
    let e = parse(
        "<robot name='x'><link name='a'></robot>",
        Path::new("inline.urdf"),
    )
    .unwrap_err()
    .to_string();
    assert!(e.starts_with("inline.urdf: line 1:"), "{e}");
}

#[test]
fn lenient_urdf_rs_numbers_are_caught() {
    // urdf-rs 0.9 would read "0 0.08 O.023" as [0, 0.08] plus an error, and "0 0.08 x 0.023" as
    // [0, 0.08, 0.023]: a stray token would silently vanish.
    let text = std::fs::read_to_string(repo("robots/diffbot.urdf"))
        .unwrap()
        .replace(r#"xyz="0 0.08 0.023""#, r#"xyz="0 0.08 x 0.023""#);
    let e = parse(&text, Path::new("typo.urdf"))
        .unwrap_err()
        .to_string();
    contains_all(
        &e,
        &[
            "typo.urdf: joint[wheel_left_joint].origin.xyz:",
            "`x` is not a finite number",
        ],
    );
    let text = std::fs::read_to_string(repo("robots/diffbot.urdf"))
        .unwrap()
        .replace(r#"<mass value="1.0"/>"#, r#"<mass value="nan"/>"#);
    let e = parse(&text, Path::new("nan.urdf")).unwrap_err().to_string();
    contains_all(&e, &["link[base_link].inertial.mass.value"]);
}

#[test]
fn truncated_or_garbled_files_give_errors_not_panics() {
    let text = std::fs::read_to_string(repo("robots/widebot.urdf")).unwrap();
    let path = Path::new("cut.urdf");
    for (i, _) in text.char_indices() {
        let cut = &text[..i];
        if let Err(e) = parse(cut, path) {
            assert!(e.to_string().starts_with("cut.urdf: "), "{e}");
        }
        // Drop one character instead of the tail (every 5th position keeps the test quick).
        if i % 5 != 0 {
            continue;
        }
        let mut holed = String::with_capacity(text.len());
        holed.push_str(cut);
        holed.extend(text[i..].chars().skip(1));
        let _ = parse(&holed, path);
    }
    for junk in [
        "",
        "\u{feff}",
        "<",
        "<<>>",
        "</robot>",
        "<robot",
        "<robot name='x'/>",
        "\0\u{1}",
    ] {
        assert!(parse(junk, path).is_err(), "{junk:?}");
    }
}

fn on_path(program: &str) -> bool {
    std::env::var_os("PATH")
        .is_some_and(|paths| std::env::split_paths(&paths).any(|dir| dir.join(program).is_file()))
}

#[test]
fn shipped_robots_and_loadable_fixtures_pass_check_urdf() {
    if !on_path("check_urdf") {
        if std::env::var_os("CI").is_some() {
            panic!(
                "check_urdf is not on PATH but CI is set: install it (Debian: apt-get install \
                 liburdfdom-tools)"
            );
        }
        eprintln!(
            "note: check_urdf not on PATH (Debian: apt-get install liburdfdom-tools); skipping \
             the urdfdom check of the shipped robots"
        );
        return;
    }
    let files = [
        repo("robots/diffbot.urdf"),
        repo("robots/widebot.urdf"),
        fixture("turtlebot3_burger_like.urdf"),
        fixture("kobuki_like.urdf"),
        fixture("missing_axis.urdf"),
        fixture("origin_after_geometry.urdf"),
        fixture("mesh_wheels_visual_cylinder.urdf"),
        fixture("four_wheels.urdf"),
    ];
    for file in files {
        let out = std::process::Command::new("check_urdf")
            .arg(&file)
            .output()
            .expect("run check_urdf");
        let stdout = String::from_utf8_lossy(&out.stdout);
        assert!(
            out.status.success() && stdout.contains("Successfully Parsed XML"),
            "check_urdf {} failed:\n{stdout}\n{}",
            file.display(),
            String::from_utf8_lossy(&out.stderr)
        );
    }
}

/// `n` nested `<gazebo>` elements, one tag a line; vendor blocks are where real files nest deepest.
fn nested_gazebo(n: usize) -> String {
    let mut block = String::new();
    for _ in 0..n {
        block.push_str("<gazebo>\n");
    }
    for _ in 0..n {
        block.push_str("</gazebo>\n");
    }
    block
}

#[test]
fn a_urdf_nested_40000_deep_is_rejected_naming_the_limit_and_the_file() {
    // One element a line under <robot> on line 1, so the 257th level opens on line 257. urdf-rs
    // reads recursively and would overflow the stack on this; the pre-scan must stop it first.
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("deep.urdf");
    let text = format!(
        "<robot name=\"deep\">\n{}</robot>\n",
        nested_gazebo(40_000 - 1)
    );
    std::fs::write(&path, text).unwrap();
    let e = load(&path).unwrap_err();
    let message = e.to_string();
    contains_all(&message, &["deep.urdf", "nesting limit of 256", "257"]);
    match e {
        Error::Invalid {
            path: p, location, ..
        } => {
            assert_eq!(p, path);
            assert_eq!(location, "line 257");
        }
        other => panic!("expected Error::Invalid, got {other:?}"),
    }
}

#[test]
fn nesting_up_to_the_limit_still_loads_and_one_more_level_does_not() {
    // <robot> is level 1, so 255 levels inside it reach the limit of 256. This also checks that
    // urdf-rs's recursive reading copes with the deepest document the pre-scan lets through, on a
    // test thread's small stack.
    let text = std::fs::read_to_string(repo("robots/diffbot.urdf")).unwrap();
    let plain = parse(&text, Path::new("diffbot.urdf")).unwrap();
    let at_limit = text.replace("</robot>", &format!("{}</robot>", nested_gazebo(255)));
    let deep = parse(&at_limit, Path::new("deep.urdf")).unwrap();
    assert_eq!(
        (deep.wheel_radius_m, deep.footprint, deep.mass_kg),
        (plain.wheel_radius_m, plain.footprint, plain.mass_kg)
    );
    let beyond = text.replace("</robot>", &format!("{}</robot>", nested_gazebo(256)));
    let e = parse(&beyond, Path::new("deeper.urdf"))
        .unwrap_err()
        .to_string();
    contains_all(
        &e,
        &[
            "deeper.urdf: line ",
            "<gazebo> is nested 257 elements deep",
            "nesting limit of 256",
        ],
    );
}

#[test]
fn a_stray_quote_is_reported_in_its_own_tag() {
    // The XML reader only notices at the end of the file that the quotes never pair up again;
    // the message names the tag and line where the stray quote is.
    let text = std::fs::read_to_string(repo("robots/diffbot.urdf"))
        .unwrap()
        .replacen(
            r#"<child link="base_link"/>"#,
            r#"<child "link="base_link"/>"#,
            1,
        );
    let line = 1 + text[..text.find(r#"<child "link"#).unwrap()]
        .matches('\n')
        .count();
    let e = parse(&text, Path::new("quote.urdf"))
        .unwrap_err()
        .to_string();
    contains_all(
        &e,
        &[
            &format!("quote.urdf: line {line}: malformed XML: in <child>: stray `\"`"),
            "expected attributes like name=\"value\"",
        ],
    );
}

#[test]
fn a_byte_order_mark_does_not_shift_lines() {
    let e = parse(
        "\u{feff}<robot name='r'>\n<link name='a'>\n</robot>",
        Path::new("bom.urdf"),
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.starts_with("bom.urdf: line 3: malformed XML: </robot> closes <link> opened on line 2"),
        "{e}"
    );
}

/// The diffbot's URDF text with `edit` applied, parsed as `edited.urdf`; must fail with an
/// `Invalid` naming that file. Returns (location, message).
#[track_caller]
fn diffbot_invalid(edit: impl Fn(String) -> String) -> (String, String) {
    let text = edit(std::fs::read_to_string(repo("robots/diffbot.urdf")).unwrap());
    match parse(&text, Path::new("edited.urdf")) {
        Ok(d) => panic!("the edited diffbot should not load, got {d:?}"),
        Err(Error::Invalid {
            path,
            location,
            message,
        }) => {
            assert_eq!(path, Path::new("edited.urdf"));
            (location, message)
        }
        Err(other) => panic!("expected Error::Invalid, got {other:?}"),
    }
}

#[test]
fn a_huge_wheel_radius_is_an_error_naming_the_link() {
    let (loc, msg) = diffbot_invalid(|t| t.replace("radius=\"0.033\"", "radius=\"1e308\""));
    assert!(loc.starts_with("link[wheel_"), "{loc}");
    contains_all(&msg, &["wheel radius 1e308 m", "(0, 10] m"]);
    assert!(!msg.contains("inf"), "{msg}");
    let (loc, msg) = diffbot_invalid(|t| t.replace("radius=\"0.033\"", "radius=\"12\""));
    assert!(loc.starts_with("link[wheel_"), "{loc}");
    contains_all(&msg, &["wheel radius 12 m", "(0, 10] m"]);
}

#[test]
fn a_negative_wheel_velocity_limit_is_an_error_not_no_limit() {
    let (loc, msg) = diffbot_invalid(|t| t.replacen("velocity=\"6.5\"", "velocity=\"-3\"", 1));
    assert_eq!(loc, "joint[wheel_left_joint].limit.velocity");
    contains_all(&msg, &["-3 rad/s", "negative", "> 0 rad/s"]);
}

#[test]
fn a_robot_without_any_collision_is_an_error() {
    let strip = |mut t: String| {
        while let Some(a) = t.find("<collision>") {
            let b = t[a..].find("</collision>").unwrap() + a + "</collision>".len();
            t.replace_range(a..b, "");
        }
        t
    };
    let (loc, msg) = diffbot_invalid(strip);
    assert_eq!(loc, "link[*].collision");
    contains_all(&msg, &["no <collision>", "full backend"]);
}

/// The diffbot's URDF with `from` replaced by `to` once, parsed.
fn diffbot_with(from: &str, to: &str) -> qnav::Result<DiffDrive> {
    let text = std::fs::read_to_string(crate::common::repo_path("robots/diffbot.urdf")).unwrap();
    assert!(text.contains(from), "{from}");
    parse(&text.replacen(from, to, 1), Path::new("d.urdf"))
}

#[test]
fn a_drive_wheel_whose_effort_limit_is_zero_or_negative_is_refused() {
    let limit = r#"<limit effort="1.0" velocity="6.5"/>"#;
    for (effort, why) in [("0", "can give no torque"), ("-1", "is negative")] {
        match diffbot_with(
            limit,
            &format!(r#"<limit effort="{effort}" velocity="6.5"/>"#),
        ) {
            Err(Error::Invalid {
                location, message, ..
            }) => {
                assert_eq!(location, "joint[wheel_left_joint].limit.effort");
                contains_all(&message, &[&format!("effort limit {effort} N m"), why]);
            }
            other => panic!("effort {effort}: expected Error::Invalid, got {other:?}"),
        }
    }
    // No <limit> at all is no limit, as before.
    let d = diffbot_with(limit, "").unwrap();
    assert_eq!(d.left_wheel_joint, "wheel_left_joint");
}

#[test]
fn an_origin_too_far_to_keep_its_precision_is_refused() {
    // At 1e20 m the sensor at x = -0.02 m came out at 0.000 without a word.
    for (from, to, location) in [
        (
            r#"<origin xyz="0 0 0.010" rpy="0 0 0"/>"#,
            r#"<origin xyz="1e20 0 0.010" rpy="0 0 0"/>"#,
            "joint[base_joint].origin.xyz",
        ),
        (
            r#"<origin xyz="-0.02 0 0.09" rpy="0 0 0"/>"#,
            r#"<origin xyz="-0.02 0 101" rpy="0 0 0"/>"#,
            "joint[scan_joint].origin.xyz",
        ),
    ] {
        match diffbot_with(from, to) {
            Err(Error::Invalid {
                location: l,
                message,
                ..
            }) => {
                assert_eq!(l, location, "{message}");
                contains_all(&message, &["at most 100 m"]);
                assert!(message.len() < 200, "{message}");
            }
            other => panic!("{to}: expected Error::Invalid, got {other:?}"),
        }
    }
    let d = diffbot_with(
        r#"<origin xyz="-0.02 0 0.09" rpy="0 0 0"/>"#,
        r#"<origin xyz="-0.02 0 0.09" rpy="0 0 0"/>"#,
    )
    .unwrap();
    assert!((d.sensor.x_m - -0.02).abs() < 1e-9, "{}", d.sensor.x_m);
}
