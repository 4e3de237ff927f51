//! Shared test fixtures: tiny worlds built in code and a diffbot-sized robot.
#![allow(dead_code)]

use qnav::geom::{P2, Pose2, Segment2};
use qnav::robot::{DiffDrive, Footprint, SensorFrame};
use qnav::world::{Goal, Wall, World};

/// A robot with the diffbot's dimensions, built by hand so that physics tests do not depend on the
/// URDF loader.
pub fn robot() -> DiffDrive {
    DiffDrive {
        name: "test-bot".into(),
        base_link: "base_link".into(),
        left_wheel_joint: "l".into(),
        right_wheel_joint: "r".into(),
        wheel_radius_m: 0.033,
        wheel_separation_m: 0.16,
        axle_height_m: 0.033,
        footprint: Footprint {
            min_x_m: -0.13,
            max_x_m: 0.07,
            min_y_m: -0.1,
            max_y_m: 0.1,
            round: false,
        },
        height_m: 0.15,
        mass_kg: 1.3,
        max_wheel_speed_radps: None,
        sensor: SensorFrame {
            link: "base_scan".into(),
            x_m: -0.03,
            y_m: 0.0,
            z_m: 0.17,
            yaw_rad: 0.0,
        },
        urdf: String::new(),
    }
}

/// A wall as ((ax, ay), (bx, by), landmark).
pub type WallSpec = ((f64, f64), (f64, f64), Option<u32>);

/// Walls from a list of specs.
pub fn walls(list: &[WallSpec]) -> Vec<Wall> {
    list.iter()
        .map(|&((ax, ay), (bx, by), landmark)| Wall {
            segment: Segment2::new(P2::new(ax, ay), P2::new(bx, by)),
            landmark,
            color: None,
        })
        .collect()
}

/// A closed rectangular room [0, w] x [0, h]; walls 0 bottom, 1 right, 2 top, 3 left, landmarks
/// 10, 11, 12, 13. One start in the middle facing +x; goal disc near the right wall.
pub fn room(w: f64, h: f64) -> World {
    World {
        name: "room".into(),
        description: String::new(),
        wall_height_m: 0.5,
        wall_thickness_m: 0.05,
        robot_radius_m: 0.1,
        walls: walls(&[
            ((0.0, 0.0), (w, 0.0), Some(10)),
            ((w, 0.0), (w, h), Some(11)),
            ((w, h), (0.0, h), Some(12)),
            ((0.0, h), (0.0, 0.0), Some(13)),
        ]),
        starts: vec![Pose2::new(w / 2.0, h / 2.0, 0.0)],
        goal: Goal::Circle {
            center: P2::new(w - 0.5, h / 2.0),
            radius_m: 0.3,
        },
    }
}

/// Path of a shipped file, relative to the crate root.
pub fn repo_path(rel: &str) -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(rel)
}

/// An L-shaped corridor: start heading east, the goal is around the left corner. A few hundred
/// episodes of color-RLPR must find it.
pub const TINY_WORLD: &str = r#"
name = "tiny-l"
description = "An L-shaped corridor for quick learning checks."
[goal]
center = [2.5, 2.4]
radius_m = 0.35
[[walls]]
a = [0.0, 0.0]
b = [3.0, 0.0]
landmark = 0
[[walls]]
a = [3.0, 0.0]
b = [3.0, 3.0]
landmark = 1
[[walls]]
a = [3.0, 3.0]
b = [2.0, 3.0]
landmark = 2
[[walls]]
a = [2.0, 3.0]
b = [2.0, 1.0]
landmark = 3
[[walls]]
a = [2.0, 1.0]
b = [0.0, 1.0]
landmark = 4
[[walls]]
a = [0.0, 1.0]
b = [0.0, 0.0]
landmark = 5
[[starts]]
x = 0.5
y = 0.5
heading_deg = 0
[[starts]]
x = 1.0
y = 0.5
heading_deg = 0
"#;

/// The arguments of a quick reproduction of Fig. 8 alone with one seed (two short training runs
/// and their evaluations, the smallest reproduction the CLI tests run end to end), then `extra`.
pub fn quick_fig8<'a>(extra: &[&'a str]) -> Vec<&'a str> {
    let mut a = vec!["reproduce", "--quick", "--seeds", "1", "--only", "fig8"];
    a.extend_from_slice(extra);
    a
}

/// Runs the `qnav` binary in `dir`.
pub fn qnav(dir: &std::path::Path, args: &[&str]) -> std::process::Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_qnav"))
        .current_dir(dir)
        .args(args)
        .output()
        .expect("run qnav")
}

/// Runs `qnav`, requires success, returns stdout.
pub fn ok(dir: &std::path::Path, args: &[&str]) -> String {
    let out = qnav(dir, args);
    assert!(
        out.status.success(),
        "qnav {args:?} failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).into_owned()
}

/// Runs `qnav`, requires exit code `code`, returns stderr.
pub fn fails(dir: &std::path::Path, args: &[&str], code: i32) -> String {
    let out = qnav(dir, args);
    assert_eq!(
        out.status.code(),
        Some(code),
        "qnav {args:?}: expected exit {code}; stdout {} stderr {}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stderr).into_owned()
}

/// A temporary directory holding `tiny.toml` ([`TINY_WORLD`]).
pub fn tiny_dir() -> tempfile::TempDir {
    let dir = tempfile::tempdir().expect("temp dir");
    std::fs::write(dir.path().join("tiny.toml"), TINY_WORLD).expect("write tiny.toml");
    dir
}

/// The arguments of a quiet `qnav train` of color-RLPR in `tiny.toml` ([`tiny_dir`]) for
/// `episodes` episodes into `out`, then `extra`.
pub fn tiny_train<'a>(out: &'a str, episodes: &'a str, extra: &[&'a str]) -> Vec<&'a str> {
    tiny_train_as("color-rlpr", out, episodes, extra)
}

/// [`tiny_train`] of representation `repr`.
pub fn tiny_train_as<'a>(
    repr: &'a str,
    out: &'a str,
    episodes: &'a str,
    extra: &[&'a str],
) -> Vec<&'a str> {
    train_in("tiny.toml", repr, out, episodes, extra)
}

/// The arguments of a quiet `qnav train` of `repr` in `world` for `episodes` episodes into `out`,
/// then `extra`.
pub fn train_in<'a>(
    world: &'a str,
    repr: &'a str,
    out: &'a str,
    episodes: &'a str,
    extra: &[&'a str],
) -> Vec<&'a str> {
    let mut a = vec![
        "train",
        "--quiet",
        "--world",
        world,
        "--repr",
        repr,
        "--episodes",
        episodes,
        "--out",
        out,
    ];
    a.extend_from_slice(extra);
    a
}

/// The names in directory `d`, sorted.
pub fn names(d: &std::path::Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(d)
        .expect("read dir")
        .map(|e| {
            e.expect("dir entry")
                .file_name()
                .to_string_lossy()
                .into_owned()
        })
        .collect();
    v.sort();
    v
}

/// The value function of the policy in run directory `run`, as JSON.
pub fn policy_values(run: &std::path::Path) -> serde_json::Value {
    let text = std::fs::read_to_string(run.join("policy.qnav")).expect("read policy.qnav");
    let p: serde_json::Value = serde_json::from_str(&text).expect("policy JSON");
    p["value"].clone()
}

/// Polls `done` every `poll` until it holds; fails naming `what` after `limit_s` seconds.
pub fn wait_until(
    what: &str,
    limit_s: u64,
    poll: std::time::Duration,
    mut done: impl FnMut() -> bool,
) {
    let t0 = std::time::Instant::now();
    while !done() {
        assert!(t0.elapsed().as_secs() < limit_s, "{what}");
        std::thread::sleep(poll);
    }
}

/// Waits until the run whose learning curve is `curve` has written its first test row, then sends
/// process `pid` the signal `signal` (`INT`, `TERM`, `USR1`).
pub fn signal_after_first_test(curve: &std::path::Path, pid: u32, signal: &str) {
    // Generous: on a loaded machine (a niced test run beside training jobs) the first test row
    // took over 2 minutes; the wait ends as soon as the row is there.
    wait_until(
        "no test was written",
        600,
        std::time::Duration::from_millis(5),
        || {
            std::fs::read_to_string(curve)
                .unwrap_or_default()
                .lines()
                .count()
                >= 2
        },
    );
    let sent = std::process::Command::new("kill")
        .args([format!("-{signal}"), pid.to_string()])
        .status()
        .expect("run kill");
    assert!(sent.success(), "kill -{signal} {pid}");
}
