//! `qnav train`, `eval` and `plot` end to end in temporary directories: the files a run writes,
//! determinism, resuming, evaluation with landmarks off and without a goal, and bad input.

use crate::common;

use common::{fails, ok, qnav};

use std::path::Path;

fn train(dir: &Path, out: &str, episodes: &str, extra: &[&str]) -> String {
    let mut args = common::tiny_train(out, episodes, &["--test-every", "50", "--seed", "3"]);
    args.extend_from_slice(extra);
    ok(dir, &args)
}

#[test]
fn a_run_writes_curve_summary_and_policy_and_is_deterministic() {
    let dir = common::tiny_dir();
    let d = dir.path();
    let stdout = train(d, "a", "150", &[]);
    assert!(
        stdout.contains("tiny_color-rlpr_seed3: 150 episodes"),
        "{stdout}"
    );
    train(d, "b", "150", &[]);
    let curve = std::fs::read_to_string(d.join("a/curve.csv")).unwrap();
    assert_eq!(
        curve.lines().count(),
        4,
        "header + tests at 50, 100, 150:\n{curve}"
    );
    assert!(
        curve.starts_with("episode,train_collisions,train_successes,test_successes,test_starts")
    );
    assert_eq!(
        curve,
        std::fs::read_to_string(d.join("b/curve.csv")).unwrap(),
        "same seed, same curve"
    );
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("a/summary.json")).unwrap()).unwrap();
    for k in [
        "episodes",
        "final_test_successes",
        "test_starts",
        "train_collisions",
        "test_collisions",
        "basic_actions",
        "state_action_pairs_this_session",
    ] {
        assert!(s.get(k).is_some(), "summary.json lacks {k}: {s}");
    }
    assert_eq!(s["episodes"], 150);
    assert_eq!(s["test_starts"], 2);
    // The trajectory figure draws the last test the summary counts, not another run of the policy.
    let svg = std::fs::read_to_string(d.join("a/trajectories.svg")).unwrap();
    let counted = format!(
        "after 150 episodes, its last test: {}/2 reach the goal",
        s["final_test_successes"]
    );
    assert!(
        svg.contains(&counted),
        "{counted} not in the figure:\n{svg}"
    );
    assert_eq!(
        svg,
        std::fs::read_to_string(d.join("b/trajectories.svg")).unwrap(),
        "same seed, same figure"
    );
    // Every file but the clock's is the same byte for byte: the time is kept in timing.json.
    for file in [
        "policy.qnav",
        "best-policy.qnav",
        "summary.json",
        "config.json",
    ] {
        assert!(
            std::fs::read(d.join("a").join(file)).unwrap()
                == std::fs::read(d.join("b").join(file)).unwrap(),
            "same seed, same {file}"
        );
    }
    assert!(
        s.get("wall_time_s").is_none(),
        "the clock in summary.json: {s}"
    );
    let timing: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("a/timing.json")).unwrap()).unwrap();
    assert_eq!(timing["episodes"], 150);
    assert!(timing["wall_time_s"].as_f64().unwrap() > 0.0, "{timing}");
    assert!(timing["episodes_per_s"].as_f64().unwrap() > 0.0, "{timing}");
    let policy: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("a/policy.qnav")).unwrap()).unwrap();
    assert_eq!(policy["format"], "qnav-policy");
    assert!(policy["counters"].get("wall_time_s").is_none(), "{policy}");
    // Training again into a finished run without --resume is refused.
    let out = qnav(d, &common::tiny_train_as("color-grlpr", "a", "10", &[]));
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--resume"));
}

#[test]
fn resume_continues_exactly_where_the_run_stopped() {
    let dir = common::tiny_dir();
    let d = dir.path();
    train(d, "whole", "200", &[]);
    train(d, "parts", "100", &[]);
    let seconds = |run: &str| -> f64 {
        let t: serde_json::Value =
            serde_json::from_slice(&std::fs::read(d.join(run).join("timing.json")).unwrap())
                .unwrap();
        t["wall_time_s"].as_f64().unwrap()
    };
    let first_s = seconds("parts");
    // A killed run may have appended a row past its last policy; resume must drop it.
    let curve = d.join("parts/curve.csv");
    let mut text = std::fs::read_to_string(&curve).unwrap();
    text.push_str("150,0,0,0,2,0,0,0,0\n");
    std::fs::write(&curve, text).unwrap();
    train(d, "parts", "200", &["--resume"]);
    assert_eq!(
        std::fs::read_to_string(d.join("whole/curve.csv")).unwrap(),
        std::fs::read_to_string(&curve).unwrap(),
        "100 + 100 resumed episodes must equal 200 in one go"
    );
    for file in ["policy.qnav", "best-policy.qnav"] {
        assert!(
            std::fs::read(d.join("whole").join(file)).unwrap()
                == std::fs::read(d.join("parts").join(file)).unwrap(),
            "resumed, the same {file} byte for byte"
        );
    }
    // The clock goes on from where the first process left it.
    assert!(
        seconds("parts") > first_s,
        "{} after {first_s}",
        seconds("parts")
    );
    // Resuming with another configuration is refused.
    let out = qnav(
        d,
        &common::tiny_train_as(
            "color-only",
            "parts",
            "300",
            &["--test-every", "50", "--seed", "3", "--resume"],
        ),
    );
    assert_eq!(
        out.status.code(),
        Some(2),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

#[test]
fn eval_reports_runs_and_draws_them() {
    let dir = common::tiny_dir();
    let d = dir.path();
    train(d, "r", "300", &[]);
    let v: serde_json::Value = serde_json::from_str(&ok(
        d,
        &[
            "eval",
            "--policy",
            "r/policy.qnav",
            "--json",
            "--svg",
            "e.svg",
        ],
    ))
    .unwrap();
    for k in ["runs", "successes", "collisions", "truncations", "per_run"] {
        assert!(v.get(k).is_some(), "eval JSON lacks {k}");
    }
    assert_eq!(v["runs"], 2);
    assert_eq!(v["per_run"].as_array().unwrap().len(), 2);
    let outcome = v["per_run"][0]["outcome"].as_str().unwrap();
    assert!(
        ["goal", "collision", "truncated"].contains(&outcome),
        "{outcome}"
    );
    assert!(
        std::fs::read_to_string(d.join("e.svg"))
            .unwrap()
            .contains("<polyline")
    );
    // Without a goal and landmarks a run ends only by collision or the cap.
    let v: serde_json::Value = serde_json::from_str(&ok(
        d,
        &[
            "eval",
            "--policy",
            "r/policy.qnav",
            "--json",
            "--no-goal",
            "--landmarks",
            "off",
            "--max-actions",
            "200",
        ],
    ))
    .unwrap();
    assert_eq!(v["successes"], 0);
    assert_eq!(v["landmarks"], false);
    let n = v["collisions"].as_u64().unwrap() + v["truncations"].as_u64().unwrap();
    assert_eq!(n, 2);
    // And on the reference backend, in the world's file given again.
    ok(
        d,
        &[
            "eval",
            "--policy",
            "r/policy.qnav",
            "--world",
            "tiny.toml",
            "--backend",
            "reference",
        ],
    );
}

#[test]
fn plot_draws_one_curve_per_run() {
    let dir = common::tiny_dir();
    let d = dir.path();
    ok(
        d,
        &common::tiny_train_as(
            "color-grlpr",
            "g",
            "100",
            &["--test-every", "50", "--seeds", "0..2"],
        ),
    );
    assert!(d.join("g/seed-0/curve.csv").is_file() && d.join("g/seed-1/curve.csv").is_file());
    ok(d, &["plot", "g", "-o", "c.svg"]);
    let svg = std::fs::read_to_string(d.join("c.svg")).unwrap();
    assert_eq!(svg.matches("<polyline").count(), 2);
    assert!(svg.contains("g/seed-1"));
    ok(d, &["plot", "g", "--mean", "-o", "m.svg"]);
    let svg = std::fs::read_to_string(d.join("m.svg")).unwrap();
    assert_eq!(svg.matches("<polyline").count(), 1, "one mean curve");
    assert!(svg.contains("g (mean of 2)"));
}

#[test]
fn bad_training_input_is_refused_clearly() {
    let dir = common::tiny_dir();
    let d = dir.path();
    for (args, needle) in [
        (vec!["--repr", "colour-rlpr"], "color-grlpr"),
        (vec!["--seeds", "3..1"], "--seeds"),
        (vec!["--alpha", "2"], "--alpha"),
        (vec!["--landmarks", "maybe"], "--landmarks"),
        (vec!["--test-every", "0"], "--test-every"),
    ] {
        let mut a = vec![
            "train",
            "--quiet",
            "--world",
            "tiny.toml",
            "--episodes",
            "10",
            "--out",
            "x",
        ];
        a.extend(args);
        let out = qnav(d, &a);
        assert_eq!(out.status.code(), Some(2), "{a:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(needle), "{a:?}: {err}");
    }
    std::fs::write(d.join("p.qnav"), "{\"format\": \"something\"}").unwrap();
    let out = qnav(d, &["eval", "--policy", "p.qnav"]);
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("p.qnav: format"));
    // A version written as a string is that string, not "missing".
    for (version, shown) in [("\"1\"", "\"1\", a string"), ("2", "2;"), ("null", "null;")] {
        let text = format!("{{\"format\": \"qnav-policy\", \"version\": {version}}}");
        std::fs::write(d.join("v.qnav"), text).unwrap();
        let out = qnav(d, &["eval", "--policy", "v.qnav"]);
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(
            err.contains(&format!("v.qnav: version: {shown}")) && err.contains("reads version"),
            "{version}: {err}"
        );
    }
}

#[test]
fn an_action_spec_file_sets_the_basic_actions() {
    let dir = common::tiny_dir();
    let d = dir.path();
    std::fs::write(d.join("a.toml"), "physics_dt_s = 0.05\nturn_deg = 15.0\n").unwrap();
    train(d, "a", "50", &["--actions", "a.toml"]);
    let c: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("a/config.json")).unwrap()).unwrap();
    assert_eq!(c["spec"]["actions"]["physics_dt_s"], 0.05);
    assert_eq!(c["spec"]["actions"]["turn_deg"], 15.0);
    std::fs::write(d.join("bad.toml"), "physics_dt_s = 1.0\n").unwrap();
    let out = qnav(d, &["sim", "--actions", "bad.toml"]);
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("bad.toml: physics_dt_s"), "{err}");
    std::fs::write(d.join("typo.toml"), "turn_degrees = 5\n").unwrap();
    let out = qnav(
        d,
        &common::tiny_train_as("color-grlpr", "t", "5", &["--actions", "typo.toml"]),
    );
    assert!(String::from_utf8_lossy(&out.stderr).contains("turn_degrees"));
}

#[test]
fn a_sensor_file_sets_the_scan_and_the_policy_keeps_it() {
    let dir = common::tiny_dir();
    let d = dir.path();
    std::fs::write(
        d.join("s.toml"),
        "lidar_rays = 36\n[line_extraction]\nmax_gap_d = 8.0\n",
    )
    .unwrap();
    train(d, "s", "50", &["--sensors", "s.toml"]);
    train(d, "plain", "50", &[]);
    let config = |run: &str| -> serde_json::Value {
        let text = std::fs::read_to_string(d.join(run).join("config.json")).unwrap();
        serde_json::from_str(&text).unwrap()
    };
    let (s, plain) = (config("s"), config("plain"));
    assert_eq!(s["spec"]["sensors"]["lidar_rays"], 36);
    assert_eq!(s["spec"]["sensors"]["line_extraction"]["max_gap_d"], 8.0);
    // Fields the file leaves out keep their defaults.
    assert_eq!(plain["spec"]["sensors"]["lidar_rays"], 72);
    assert_eq!(
        s["spec"]["sensors"]["landmark_angles_deg"],
        plain["spec"]["sensors"]["landmark_angles_deg"]
    );
    // Another scan, another run: the sensors reach the learner, not only the file.
    let curve = |run: &str| std::fs::read_to_string(d.join(run).join("curve.csv")).unwrap();
    assert_ne!(curve("s"), curve("plain"));
    // The policy carries its sensors: eval reads the way training did.
    ok(d, &["eval", "--policy", "s/policy.qnav"]);

    for (file, text, field) in [
        ("zero.toml", "lidar_rays = 0\n", "lidar_rays"),
        ("typo.toml", "lidar_ray = 36\n", "lidar_ray"),
        (
            "gap.toml",
            "[line_extraction]\nmax_gap_d = -1.0\n",
            "max_gap_d",
        ),
    ] {
        std::fs::write(d.join(file), text).unwrap();
        let out = qnav(
            d,
            &common::tiny_train_as("color-rlpr", "bad", "5", &["--sensors", file]),
        );
        assert_eq!(out.status.code(), Some(1), "{file}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(file) && err.contains(field), "{file}: {err}");
        assert!(!d.join("bad").exists(), "{file}: nothing written");
    }
    let err = fails(
        d,
        &common::tiny_train_as("color-rlpr", "bad", "5", &["--sensors", "missing.toml"]),
        1,
    );
    assert!(err.contains("missing.toml"), "{err}");
}

#[test]
fn action_specs_that_no_backend_can_run_are_refused_naming_the_field() {
    use qnav::sim::ActionSpec;
    let spec = |toml: &str| -> ActionSpec { toml::from_str(toml).unwrap() };
    let refused = |toml: &str, field: &str, parts: &[&str]| match spec(toml).validate("a.toml") {
        Err(qnav::Error::Invalid {
            location, message, ..
        }) => {
            assert_eq!(location, field, "{toml}: {message}");
            for p in parts {
                assert!(message.contains(p), "{toml}: `{p}` missing from: {message}");
            }
        }
        other => panic!("{toml}: expected Error::Invalid, got {other:?}"),
    };
    // Magnitudes that gave NaN poses or drove 8,000 km through the walls.
    refused(
        "forward_d = 1e308",
        "forward_d",
        &["1e308", "0 to 4 robot sizes"],
    );
    refused("forward_d = 1e6", "forward_d", &["1000000"]);
    refused("turn_forward_d = 5", "turn_forward_d", &["0 to 4"]);
    // Periods where the backends disagreed (1e-9) or an action never ended (1e12 substeps).
    refused(
        "control_period_s = 1e-9\nphysics_dt_s = 1e-9",
        "control_period_s",
        &["1e-9", "0.01 to 10"],
    );
    refused(
        "control_period_s = 1e6\nphysics_dt_s = 1e-6",
        "control_period_s",
        &["1000000"],
    );
    refused(
        "control_period_s = 10\nphysics_dt_s = 1e-4",
        "physics_dt_s",
        &["100000 physics substeps", "at most 10000"],
    );
    refused(
        "physics_dt_s = 1e-5",
        "physics_dt_s",
        &["0.0001 to control_period_s"],
    );
    // Actions that change nothing: a forward that does not move (the robot only moves while
    // turning), turns that do not turn.
    refused(
        "forward_d = 0\nturn_forward_d = 0\nturn_deg = 0",
        "forward_d",
        &["would not move the robot", "> 0"],
    );
    refused(
        "forward_d = 0\nturn_forward_d = 0.05",
        "forward_d",
        &["would not move the robot"],
    );
    refused("turn_deg = 0", "turn_deg", &["would not turn"]);
    // A substep so long that a backend could step over a wall.
    refused(
        "forward_d = 1.0",
        "forward_d",
        &["1 physics substep is 1 per substep", "at most 0.5"],
    );
    refused(
        "turn_deg = 90",
        "turn_deg",
        &["at most 45 degrees per substep"],
    );
    // What the paper and the tests use, and the bounds themselves, pass.
    for ok in [
        "",
        "forward_d = 1.0\nphysics_dt_s = 0.05",
        "turn_forward_d = 0",
        "turn_deg = 180\nphysics_dt_s = 0.0625",
        "forward_d = 4\ncontrol_period_s = 10\nphysics_dt_s = 0.001",
    ] {
        spec(ok).validate("a.toml").unwrap();
    }
}

#[test]
fn tile_coding_sizes_have_an_upper_bound_named_by_flag() {
    let dir = common::tiny_dir();
    let d = dir.path();
    // Each used to ask for gigabytes at once.
    for (args, flag) in [
        (&["--grlpr-colors", "1000000000"][..], "--grlpr-colors"),
        (
            &["--repr", "coordinates", "--coord-tilings", "1000000000"],
            "--coord-tilings",
        ),
        (
            &[
                "--repr",
                "color-distance",
                "--distance-tilings",
                "1000000000",
            ],
            "--distance-tilings",
        ),
        (
            &["--repr", "color-distance", "--distance-rays", "100000"],
            "--distance-rays",
        ),
    ] {
        let mut a = vec![
            "train",
            "--world",
            "tiny.toml",
            "--episodes",
            "1",
            "--out",
            "g",
        ];
        a.extend_from_slice(args);
        let err = fails(d, &a, 2);
        assert!(err.contains(&format!("{flag}: ")), "{err}");
        assert!(err.contains("4096") || err.contains("360"), "{err}");
        assert!(!d.join("g").exists(), "{err}");
    }
}

/// The best test's policy is kept beside the last one, and `--checkpoint-every` keeps the policy
/// of every K-th episode: each file is the policy as it was at that test.
#[test]
fn best_policy_and_checkpoints_are_kept() {
    let dir = common::tiny_dir();
    let d = dir.path();
    train(d, "r", "300", &["--checkpoint-every", "100"]);
    let read = |p: &str| -> serde_json::Value {
        serde_json::from_str(&std::fs::read_to_string(d.join(p)).unwrap()).unwrap()
    };
    for e in [100, 200, 300] {
        let ck = read(&format!("r/checkpoints/policy-{e:07}.qnav"));
        assert_eq!(ck["counters"]["episodes"], e);
    }
    assert!(!d.join("r/checkpoints/policy-0000050.qnav").exists());
    // The best test: the most successes, then the fewest basic actions, the earliest among equals.
    let curve = std::fs::read_to_string(d.join("r/curve.csv")).unwrap();
    let rows: Vec<(u64, u64, f64)> = curve
        .lines()
        .skip(1)
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            (
                f[0].parse().unwrap(),
                f[3].parse().unwrap(),
                f[8].parse().unwrap(),
            )
        })
        .collect();
    let mut best = rows[0];
    for r in &rows[1..] {
        if r.1 > best.1 || (r.1 == best.1 && r.2 < best.2) {
            best = *r;
        }
    }
    let s = read("r/summary.json");
    assert_eq!(s["best_test"]["episode"], best.0, "{curve}");
    assert_eq!(s["best_test"]["successes"], best.1);
    let b = read("r/best-policy.qnav");
    assert_eq!(b["counters"]["episodes"], best.0);
    assert_eq!(b["format"], "qnav-policy");
    ok(d, &["eval", "--policy", "r/best-policy.qnav"]);
    // Checkpoints only at tests.
    let out = qnav(
        d,
        &common::tiny_train_as(
            "color-grlpr",
            "bad",
            "100",
            &["--test-every", "50", "--checkpoint-every", "70"],
        ),
    );
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--checkpoint-every"));
}

/// With landmarks off, GRLPR's decisions rest on the tilings that group the unknown colour with
/// trained colours. `qnav inspect` shows them: with N = 25 and uniform offsets the upper tilings
/// (19..24 for the tiny world's six landmarks) join tiling 0; with Sutton's offsets, only tiling 0,
/// the one that holds every colour in one tile. N is the paper's 25 by default (Sec. 4.3).
#[test]
fn inspect_shows_which_tilings_decide_with_landmarks_off() {
    let dir = common::tiny_dir();
    let d = dir.path();
    let trained = |offsets: &str| -> Vec<usize> {
        let out = format!("g-{offsets}");
        ok(
            d,
            &common::tiny_train_as(
                "color-grlpr",
                &out,
                "200",
                &[
                    "--test-every",
                    "100",
                    "--grlpr-offsets",
                    offsets,
                    "--grlpr-colors",
                    "25",
                ],
            ),
        );
        let policy = format!("{out}/policy.qnav");
        let v: serde_json::Value = serde_json::from_str(&ok(
            d,
            &[
                "inspect",
                "--policy",
                &policy,
                "--landmarks",
                "off",
                "--no-goal",
                "--max-actions",
                "300",
                "--json",
            ],
        ))
        .unwrap();
        assert_eq!(v["runs"], 2);
        assert!(v["decisions"].as_u64().unwrap() > 0);
        v["tilings"]
            .as_array()
            .unwrap()
            .iter()
            .filter(|t| t["trained"].as_f64().unwrap() > 0.0)
            .map(|t| t["tiling"].as_u64().unwrap() as usize)
            .collect()
    };
    let uniform = trained("uniform");
    assert!(uniform.contains(&0), "{uniform:?}");
    assert!(uniform.iter().all(|t| *t == 0 || *t >= 19), "{uniform:?}");
    assert!(uniform.iter().any(|t| *t >= 19), "{uniform:?}");
    assert_eq!(trained("asymmetric"), vec![0]);
    let config = |run: &str| -> serde_json::Value {
        serde_json::from_str(&std::fs::read_to_string(d.join(run).join("config.json")).unwrap())
            .unwrap()
    };
    assert_eq!(config("g-uniform")["spec"]["repr"]["grlpr_colors"], 25);
    ok(d, &common::tiny_train_as("color-grlpr", "auto", "10", &[]));
    // The paper's 25 by default (Sec. 4.3); the world's count only when asked for.
    assert_eq!(config("auto")["spec"]["repr"]["grlpr_colors"], 25);
    ok(
        d,
        &common::tiny_train_as("color-grlpr", "world", "10", &["--grlpr-colors", "world"]),
    );
    assert_eq!(
        config("world")["spec"]["repr"]["grlpr_colors"],
        8,
        "none, six landmark colours and the unknown colour"
    );
    // A tabular policy reports the observations it never saw.
    train(d, "r", "50", &[]);
    let v: serde_json::Value = serde_json::from_str(&ok(
        d,
        &[
            "inspect",
            "--policy",
            "r/policy.qnav",
            "--landmarks",
            "off",
            "--no-goal",
            "--max-actions",
            "100",
            "--json",
        ],
    ))
    .unwrap();
    assert_eq!(v["unseen"], 1.0, "every landmark-off key is new to it: {v}");
    assert_eq!(v["tilings"].as_array().unwrap().len(), 0);
}
