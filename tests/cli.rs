//! The `qnav` binary end to end, in temporary directories: files, exit codes, messages.

use crate::common;

use common::{fails, ok};

#[test]
fn sim_writes_csv_and_svg_and_is_deterministic() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let args = |csv: &'static str, seed: &'static str| {
        vec![
            "sim", "--steps", "120", "--seed", seed, "--csv", csv, "--svg", "run.svg",
        ]
    };
    let stdout = ok(d, &args("a.csv", "5"));
    assert!(stdout.contains("120 actions"), "{stdout}");
    ok(d, &args("b.csv", "5"));
    ok(d, &args("c.csv", "6"));
    let a = std::fs::read(d.join("a.csv")).unwrap();
    let b = std::fs::read(d.join("b.csv")).unwrap();
    let c = std::fs::read(d.join("c.csv")).unwrap();
    assert_eq!(a, b, "same seed, different CSV");
    assert_ne!(a, c, "different seeds, same CSV");
    let text = String::from_utf8(a).unwrap();
    let mut lines = text.lines();
    assert_eq!(
        lines.next().unwrap(),
        "step,episode,time_s,action,x_m,y_m,heading_deg,contact,landmark_0,landmark_1,landmark_2,landmark_3,landmark_4,landmark_5,landmark_6"
    );
    let rows = text.lines().count() - 1;
    let restarts = text
        .lines()
        .skip(1)
        .filter(|l| l.split(',').nth(3) == Some("-"))
        .count()
        - 1;
    assert_eq!(
        rows,
        1 + 120 + restarts,
        "start + 120 actions + a row per restart"
    );
    // Office start 0 at (1.5, 0.6) facing +x.
    assert!(
        lines
            .next()
            .unwrap()
            .starts_with("0,0,0.000,-,1.500000,0.600000,0.0000,0,")
    );
    let svg = std::fs::read_to_string(d.join("run.svg")).unwrap();
    assert!(
        svg.starts_with("<svg") && svg.contains("<polyline"),
        "not a trajectory SVG"
    );
}

#[test]
fn sim_on_the_reference_backend_drives_forward_into_a_wall() {
    let dir = tempfile::tempdir().unwrap();
    // Office start 0 faces +x along the bottom corridor with 10.4 m free ahead: 100 forward
    // actions (5 m) meet no wall, 300 (15 m) must, and --on-contact stop ends the drive there.
    let free = ok(
        dir.path(),
        &[
            "sim",
            "--backend",
            "reference",
            "--dynamics",
            "ideal",
            "--policy",
            "forward",
            "--steps",
            "100",
        ],
    );
    assert!(free.contains(" 0 contacts"), "{free}");
    let blocked = ok(
        dir.path(),
        &[
            "sim",
            "--backend",
            "reference",
            "--dynamics",
            "ideal",
            "--policy",
            "forward",
            "--steps",
            "300",
            "--on-contact",
            "stop",
            "--pose",
            "1.52,0.6,0",
        ],
    );
    assert!(blocked.contains(" 1 contacts"), "{blocked}");
    // From x = 1.52 the nose (0.1 m ahead) has (12 - 0.1 - 1.52) / 0.05 = 207.6 actions of free
    // travel: contact comes during the 208th, which ends the drive.
    assert!(blocked.contains("208 actions in 1 episodes"), "{blocked}");
}

#[test]
fn world_check_prints_a_summary() {
    let dir = tempfile::tempdir().unwrap();
    let text = ok(dir.path(), &["world", "check", "office"]);
    assert!(text.contains("walls 22, landmarks 22, starts 20"), "{text}");
    let json: serde_json::Value =
        serde_json::from_str(&ok(dir.path(), &["world", "check", "office", "--json"])).unwrap();
    assert_eq!(json["walls"], 22);
    assert_eq!(json["starts"], 20);
    assert_eq!(json["goal"]["kind"], "circle");
    assert_eq!(json["bounds"]["max"][0], 15.0);
}

#[test]
fn world_transform_writes_a_valid_world() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    ok(
        d,
        &[
            "world",
            "transform",
            "office",
            "-o",
            "rot.toml",
            "--rotate-deg",
            "90",
            "--strip-landmarks",
        ],
    );
    let json: serde_json::Value =
        serde_json::from_str(&ok(d, &["world", "check", "rot.toml", "--json"])).unwrap();
    assert_eq!(json["walls"], 22);
    assert_eq!(json["landmarks"].as_array().unwrap().len(), 0);
    assert_eq!(json["bounds"]["min"][0], -8.0);
    // Four quarter turns through files give the original walls back.
    let mut prev = "office".to_owned();
    for i in 0..4 {
        let out = format!("r{i}.toml");
        ok(
            d,
            &[
                "world",
                "transform",
                &prev,
                "-o",
                &out,
                "--rotate-deg",
                "90",
            ],
        );
        prev = out;
    }
    let a = qnav::world::file::load(&d.join("r3.toml")).unwrap();
    let b = qnav::bundled::world("office").unwrap();
    assert_eq!(a.walls, b.walls);
}

#[test]
fn world_render_draws_the_robot_and_its_rays() {
    let dir = tempfile::tempdir().unwrap();
    ok(dir.path(), &["world", "render", "office", "-o", "w.svg"]);
    ok(
        dir.path(),
        &[
            "world",
            "render",
            "office",
            "-o",
            "p.svg",
            "--pose",
            "1.5,0.6,0",
        ],
    );
    let plain = std::fs::read_to_string(dir.path().join("w.svg")).unwrap();
    let posed = std::fs::read_to_string(dir.path().join("p.svg")).unwrap();
    assert_eq!(
        plain.matches("<line").count(),
        22 + 20,
        "22 walls and 20 start marks"
    );
    assert!(posed.contains("<polygon"), "no robot footprint");
    assert!(
        posed.contains("landmarks ["),
        "no landmark readings in the caption"
    );
}

#[test]
fn robot_check_reads_the_bundled_robot() {
    let dir = tempfile::tempdir().unwrap();
    let json: serde_json::Value =
        serde_json::from_str(&ok(dir.path(), &["robot", "check", "diffbot", "--json"])).unwrap();
    assert!((json["wheel_radius_m"].as_f64().unwrap() - 0.033).abs() < 1e-12);
    assert!((json["wheel_separation_m"].as_f64().unwrap() - 0.16).abs() < 1e-12);
    assert!((json["size_m"].as_f64().unwrap() - 0.2).abs() < 0.02);
}

#[test]
fn xacro_args_reach_the_robot_on_the_command_line() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let burger = common::repo_path("tests/fixtures/urdf/turtlebot3_burger_namespaced.urdf");
    let burger = burger.to_str().unwrap();
    let out = ok(
        d,
        &["robot", "check", burger, "--xacro-arg", "namespace=tb3_"],
    );
    assert!(out.contains("base link tb3_base_link"), "{out}");
    assert!(
        out.contains("tb3_wheel_left_joint (left), tb3_wheel_right_joint (right); radius 0.0330 m, separation 0.1600 m"),
        "{out}"
    );
    // The default, and a later value replacing an earlier one.
    let out = ok(d, &["robot", "check", burger]);
    assert!(out.contains("base link base_link"), "{out}");
    let out = ok(
        d,
        &[
            "robot",
            "check",
            burger,
            "--xacro-arg",
            "namespace=a_",
            "--xacro-arg",
            "namespace=b_",
        ],
    );
    assert!(out.contains("base link b_base_link"), "{out}");
    // Through a simulation, which loads the robot in the library.
    let out = ok(
        d,
        &[
            "sim",
            "--robot",
            burger,
            "--xacro-arg",
            "namespace=tb3_",
            "--steps",
            "5",
        ],
    );
    assert!(out.contains("5 actions"), "{out}");
    let err = fails(
        d,
        &["robot", "check", burger, "--xacro-arg", "namespace"],
        2,
    );
    assert!(
        err.contains("--xacro-arg: \"namespace\"; expected NAME=VALUE"),
        "{err}"
    );
    let err = fails(
        d,
        &["sim", "--robot", burger, "--xacro-arg", "nmspace=tb3_"],
        2,
    );
    assert!(
        err.contains("--xacro-arg: `nmspace` is not an argument of") && err.contains("namespace"),
        "{err}"
    );
    let err = fails(
        d,
        &["observe", "--pose", "1.5,0.6,0", "--xacro-arg", "x=1"],
        2,
    );
    assert!(
        err.contains("--xacro-arg: `x`") && err.contains("declares no"),
        "{err}"
    );
}

#[test]
fn bad_input_is_a_clear_error_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(
        d.join("bad.toml"),
        "name = \"x\"\n[[walls]]\na = [0, 0]\nb = [0, 0]\n",
    )
    .unwrap();
    let err = fails(d, &["world", "check", "bad.toml"], 1);
    assert!(
        err.contains("bad.toml: walls[0].b: wall has zero length"),
        "{err}"
    );
    let err = fails(
        d,
        &[
            "world",
            "transform",
            "bad.toml",
            "-o",
            "out.toml",
            "--mirror",
        ],
        1,
    );
    assert!(err.contains("bad.toml"), "{err}");
    assert!(
        !d.join("out.toml").exists(),
        "a failed transform wrote a file"
    );
    let err = fails(d, &["sim", "--world", "nowhere"], 2);
    assert!(err.contains("--world") && err.contains("office"), "{err}");
    let err = fails(d, &["sim", "--pose", "1,2", "--svg", "x.svg"], 2);
    assert!(
        err.contains("--pose") && err.contains("x_m,y_m,heading_deg"),
        "{err}"
    );
    let err = fails(d, &["sim", "--pose", "0.05,0.6,0", "--svg", "x.svg"], 2);
    assert!(err.contains("walls[13]") && err.contains("radius"), "{err}");
    assert!(!d.join("x.svg").exists());
    // The library names the config field (`dynamics`); the command line names its flag.
    let err = fails(d, &["sim", "--dynamics", "bumpy"], 2);
    assert!(
        err.contains("--dynamics: ")
            && err.contains("heavy, ideal, noisy, paper, slippery, worn-motors"),
        "{err}"
    );
    let err = fails(d, &["sim", "--start", "99"], 2);
    assert!(err.contains("starts 0..19"), "{err}");
    std::fs::write(d.join("dyn.toml"), "translation_noise_frac = 2.0\n").unwrap();
    let err = fails(d, &["sim", "--dynamics", "dyn.toml"], 1);
    assert!(err.contains("dyn.toml: translation_noise_frac"), "{err}");
}

#[test]
fn observe_reports_landmarks_and_rlpr_bits() {
    let dir = tempfile::tempdir().unwrap();
    let out = ok(
        dir.path(),
        &[
            "observe",
            "--world",
            "office",
            "--pose",
            "1.5,0.6,0",
            "--json",
        ],
    );
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let landmarks: Vec<serde_json::Value> = v["landmarks"].as_array().unwrap().clone();
    assert_eq!(landmarks.len(), 7);
    assert_eq!(landmarks[0], 0);
    assert!(landmarks[3].is_null(), "nothing within 4 m straight ahead");
    assert_eq!(landmarks[6], 17);
    let rlpr: Vec<u64> = v["rlpr"]
        .as_array()
        .unwrap()
        .iter()
        .map(|b| b.as_u64().unwrap())
        .collect();
    assert_eq!(rlpr, vec![1, 1, 0, 0, 1, 1, 0, 0, 0, 0, 0]);
    let text = ok(
        dir.path(),
        &["observe", "--pose", "13,4,0", "--segments", "exact"],
    );
    assert!(text.contains("rlpr       111111 00000"), "{text}");
    assert!(text.contains("tau'(R4)  front"), "{text}");
    let err = fails(dir.path(), &["observe", "--pose", "13,4"], 2);
    assert!(err.contains("--pose"), "{err}");
}

#[test]
fn render_with_a_pose_shades_the_rlpr_regions() {
    let dir = tempfile::tempdir().unwrap();
    ok(
        dir.path(),
        &[
            "world",
            "render",
            "office",
            "-o",
            "r.svg",
            "--pose",
            "13,4,0",
            "--segments",
            "exact",
        ],
    );
    let svg = std::fs::read_to_string(dir.path().join("r.svg")).unwrap();
    // 13 regions; in the dead end all six tau' bits are set: six shaded far regions.
    assert!(svg.contains("rlpr 111111 00000 (exact)"), "caption");
    assert_eq!(
        svg.matches("fill=\"#ff7f0e\" fill-opacity=\"0.28\"")
            .count(),
        6
    );
}

#[test]
fn observe_and_render_refuse_poses_in_walls_or_off_the_map_as_sim_does() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    // 0.05 m from the office's left wall: inside the robot's radius.
    for cmd in [
        vec!["observe", "--pose", "0.05,0.6,0"],
        vec![
            "world",
            "render",
            "office",
            "-o",
            "r.svg",
            "--pose",
            "0.05,0.6,0",
        ],
        vec!["sim", "--pose", "0.05,0.6,0"],
    ] {
        let err = fails(d, &cmd, 2);
        assert!(
            err.contains("--pose") && err.contains("walls[13]") && err.contains("radius"),
            "{cmd:?}: {err}"
        );
    }
    for cmd in [
        vec!["observe", "--pose", "100,100,0"],
        vec!["observe", "--pose", "-3,0.6,0", "--json"],
        vec![
            "world",
            "render",
            "office",
            "-o",
            "r.svg",
            "--pose",
            "100,100,0",
        ],
        vec!["sim", "--pose", "100,100,0"],
    ] {
        let err = fails(d, &cmd, 2);
        assert!(
            err.contains("--pose") && err.contains("off the map"),
            "{cmd:?}: {err}"
        );
    }
    assert!(!d.join("r.svg").exists());
    // The library names the config field.
    let world = qnav::bundled::world("office").unwrap();
    let robot = qnav::bundled::robot("diffbot").unwrap();
    let e = qnav::observe_at(
        &world,
        &robot,
        qnav::geom::Pose2::new(100.0, 100.0, 0.0),
        &qnav::ObserveConfig::default(),
    )
    .err()
    .unwrap();
    assert!(e.to_string().starts_with("observe.pose: "), "{e}");
}

#[test]
fn absurd_numbers_are_refused_in_a_few_characters_and_negative_values_are_values() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    // 1e308 and 1e300 used to be written out as their 309 and 301 digits.
    for (args, flag, shown) in [
        (&["observe", "--pose", "1e308,0.6,0"][..], "--pose", "1e308"),
        (
            &["sim", "--steps", "1", "--pose", "1e308,1,1"],
            "--pose",
            "1e308",
        ),
        (&["bench", "--dt", "1e300"], "--dt", "1e300"),
        // 1e308 m in robot sizes was inf, and the error named landmark_range_d.
        (&["bench", "--range", "1e308"], "--range", "1e308"),
        // A heading of 1e308 degrees was taken, wrapped to noise.
        (&["observe", "--pose", "1.5,0.6,1e308"], "--pose", "1e308"),
        // `--dt -1` was "unexpected argument '-1'".
        (&["bench", "--dt", "-1"], "--dt", "-1"),
        (
            &["train", "--alpha", "-0.5", "--out", "r"],
            "--alpha",
            "-0.5",
        ),
    ] {
        let err = fails(d, args, 2);
        assert!(
            err.starts_with(&format!("qnav: error: {flag}")),
            "{args:?}: {err}"
        );
        assert!(err.contains(shown), "{args:?}: {err}");
        assert!(err.len() < 300, "{args:?}: {err}");
        assert!(
            !err.contains("inf") && !err.contains("unexpected argument"),
            "{err}"
        );
    }
}
