//! The library as a user's code calls it: several seeds trained through `train_seeds` give the
//! runs the command line gives, a finished run is guarded, and errors name config fields and the
//! files they came from, never a flag.

use crate::common;

use common::{fails, ok};
use qnav::{
    Error, ReprKind, SeedsOptions, TrainConfig, TrainOptions, seed_runs, train, train_seeds,
};

fn tiny_config(dir: &std::path::Path) -> TrainConfig {
    let world = dir.join("tiny.toml").display().to_string();
    TrainConfig {
        episodes: 100,
        test_every: 50,
        ..TrainConfig::paper(&world, ReprKind::ColorRlpr).unwrap()
    }
}

#[test]
fn train_seeds_gives_the_runs_of_the_command_line_and_guards_them() {
    let dir = common::tiny_dir();
    let d = dir.path();
    let base = tiny_config(d);
    let runs = seed_runs(&base, &[3, 4], &d.join("lib"));
    let trained = train_seeds(&runs, &SeedsOptions::default()).unwrap();
    assert_eq!(trained.len(), 2);
    assert_eq!(trained[1].1.config.seed, 4);
    assert_eq!(trained[1].0.dir, d.join("lib/seed-4"));
    ok(
        d,
        &common::tiny_train("cli", "100", &["--test-every", "50", "--seeds", "3..5"]),
    );
    for seed in [3, 4] {
        let read = |root: &str| {
            std::fs::read_to_string(d.join(root).join(format!("seed-{seed}/curve.csv"))).unwrap()
        };
        assert_eq!(read("lib"), read("cli"), "seed {seed}: the same curve");
    }
    // A second start over finished runs is refused before anything is touched.
    let before = std::fs::read(d.join("lib/seed-3/policy.qnav")).unwrap();
    let again = train_seeds(&runs, &SeedsOptions::default());
    assert!(
        matches!(&again, Err(Error::Config { field, .. }) if field == "out"),
        "{again:?}"
    );
    assert_eq!(
        std::fs::read(d.join("lib/seed-3/policy.qnav")).unwrap(),
        before
    );
    // Resumed with more episodes, both continue.
    let longer: Vec<_> = runs
        .iter()
        .map(|r| qnav::SeedRun {
            config: TrainConfig {
                episodes: 150,
                ..r.config.clone()
            },
            dir: r.dir.clone(),
        })
        .collect();
    let resumed = SeedsOptions {
        resume: true,
        threads: Some(1),
        ..SeedsOptions::default()
    };
    let s = train_seeds(&longer, &resumed).unwrap();
    assert!(s.iter().all(|(_, s)| s.episodes == 150));
}

#[test]
fn a_stop_token_stops_its_own_run_and_no_later_one() {
    let dir = common::tiny_dir();
    let d = dir.path();
    let config = tiny_config(d);
    let stop = qnav::StopToken::new();
    stop.request();
    let stopped = TrainOptions {
        stop: stop.clone(),
        ..TrainOptions::default()
    };
    let s = train(&config, &d.join("a"), &stopped).unwrap();
    assert!(s.interrupted && s.episodes == 1, "{s:?}");
    // Another run with its own token is not stopped by the first one's.
    let s = train(&config, &d.join("b"), &TrainOptions::default()).unwrap();
    assert!(!s.interrupted && s.episodes == 100, "{s:?}");
    // And the stopped run, resumed, ends as the one never stopped.
    let resumed = TrainOptions {
        resume: true,
        ..TrainOptions::default()
    };
    train(&config, &d.join("a"), &resumed).unwrap();
    let curve = |run: &str| std::fs::read_to_string(d.join(run).join("curve.csv")).unwrap();
    assert_eq!(curve("a"), curve("b"));
}

#[test]
fn library_errors_name_the_field_and_the_command_line_names_the_flag() {
    let mut repr = qnav::ReprConfig::new(ReprKind::ColorRlpr);
    repr.near_depth_d = 0.0;
    let e = repr.validate().unwrap_err();
    assert!(
        matches!(&e, Error::Config { field, .. } if field == "repr.near_depth_d"),
        "{e:?}"
    );
    let dir = common::tiny_dir();
    let err = fails(
        dir.path(),
        &[
            "train",
            "--world",
            "tiny.toml",
            "--near-depth",
            "0",
            "--out",
            "x",
        ],
        2,
    );
    assert!(err.contains("--near-depth:"), "{err}");
    assert!(!err.contains("repr.near_depth_d"), "{err}");
    assert!(!dir.path().join("x").exists(), "nothing written");
}

/// Trains a tiny tabular policy and returns its file's JSON, without the checksum.
fn tiny_policy(d: &std::path::Path) -> serde_json::Value {
    ok(d, &common::tiny_train("run", "50", &["--test-every", "50"]));
    let mut p: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("run/policy.qnav")).unwrap()).unwrap();
    // Edited on purpose: without its checksum, as the checksum error tells a user to do.
    p.as_object_mut().unwrap().remove("checksum");
    p
}

#[test]
fn a_policy_with_a_bad_spec_is_reported_as_that_file_and_field() {
    let dir = common::tiny_dir();
    let d = dir.path();
    let mut p = tiny_policy(d);
    p["spec"]["repr"]["near_depth_d"] = serde_json::json!(-1.0);
    std::fs::write(d.join("bad.qnav"), p.to_string()).unwrap();
    let err = fails(
        d,
        &["eval", "--policy", "bad.qnav", "--world", "tiny.toml"],
        1,
    );
    assert!(
        err.contains("bad.qnav: spec.repr.near_depth_d:"),
        "names the file and the field: {err}"
    );
    assert!(
        !err.contains("--near-depth"),
        "no flag the user never passed: {err}"
    );
}

#[test]
fn a_policy_whose_values_do_not_fit_its_representation_fails_to_load() {
    let dir = common::tiny_dir();
    let d = dir.path();
    let base = tiny_policy(d);
    let mut p = base.clone();
    // A tabular value function under a tile-coded representation used to score 0/20, exit 0.
    p["spec"]["repr"]["kind"] = serde_json::json!("color-grlpr");
    std::fs::write(d.join("mixed.qnav"), p.to_string()).unwrap();
    let err = fails(
        d,
        &["eval", "--policy", "mixed.qnav", "--world", "tiny.toml"],
        1,
    );
    assert!(
        err.contains("mixed.qnav: value:") && err.contains("tile-coded"),
        "{err}"
    );
    // A value function for 1000 actions where the robot has 3.
    let mut p = base;
    p["value"]["actions"] = serde_json::json!(1000);
    std::fs::write(d.join("wide.qnav"), p.to_string()).unwrap();
    let err = fails(
        d,
        &["eval", "--policy", "wide.qnav", "--world", "tiny.toml"],
        1,
    );
    assert!(err.contains("wide.qnav") && err.contains("1000"), "{err}");
}

#[test]
fn drive_starts_name_what_is_wrong() {
    let world = qnav::bundled::world("office").unwrap();
    let robot = qnav::bundled::robot("diffbot").unwrap();
    let starts = qnav::run::drive::drive_starts(&world, &robot, None, 3).unwrap();
    assert_eq!(starts.len(), world.starts.len());
    assert_eq!(
        starts[0], world.starts[3],
        "from the chosen start on, round"
    );
    assert_eq!(starts[starts.len() - 1], world.starts[2]);
    let e = qnav::run::drive::drive_starts(&world, &robot, None, 99).unwrap_err();
    assert!(
        matches!(&e, Error::Config { field, .. } if field == "drive.start"),
        "{e:?}"
    );
    let wall = qnav::Pose2::new(0.05, 0.6, 0.0);
    let e = qnav::run::drive::drive_starts(&world, &robot, Some(wall), 0).unwrap_err();
    assert!(e.to_string().contains("radius"), "{e}");
}

#[test]
fn values_read_back_from_a_policy_file_are_the_values_written() {
    use rand::{Rng, SeedableRng};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
    let values: Vec<f64> = (0..20_000)
        .map(|i| {
            let x: f64 = rng.random::<f64>() - 0.5;
            // Q-values span many magnitudes after discounting.
            x * 10f64.powi(i % 40 - 30)
        })
        .collect();
    let text = serde_json::to_string(&values).unwrap();
    let back: Vec<f64> = serde_json::from_str(&text).unwrap();
    let via_value: serde_json::Value = serde_json::from_str(&text).unwrap();
    let back2: Vec<f64> = serde_json::from_value(via_value).unwrap();
    for ((a, b), c) in values.iter().zip(&back).zip(&back2) {
        assert_eq!(a.to_bits(), b.to_bits(), "{a:e} read back as {b:e}");
        assert_eq!(
            a.to_bits(),
            c.to_bits(),
            "{a:e} read back as {c:e} through a Value"
        );
    }
}

#[test]
fn a_policy_is_evaluated_from_anywhere_and_refuses_zero_tilings() {
    let dir = common::tiny_dir();
    let d = dir.path();
    ok(
        d,
        &common::tiny_train_as("color-grlpr", "run", "20", &["--test-every", "20"]),
    );
    // From another directory, the policy still finds the world it was trained in.
    let elsewhere = tempfile::tempdir().unwrap();
    let policy = d.join("run/policy.qnav").display().to_string();
    let out = ok(elsewhere.path(), &["eval", "--policy", &policy]);
    assert!(out.contains("tiny"), "{out}");
    let mut p: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&policy).unwrap()).unwrap();
    p["value"]["tilings"] = serde_json::json!(0);
    std::fs::write(d.join("zero.qnav"), p.to_string()).unwrap();
    let err = fails(d, &["eval", "--policy", "zero.qnav"], 1);
    assert!(
        err.contains("zero.qnav") && err.contains("0 tilings"),
        "{err}"
    );
}

#[test]
fn a_damaged_policy_is_refused_by_its_checksum() {
    let dir = common::tiny_dir();
    let d = dir.path();
    tiny_policy(d);
    let path = d.join("run/policy.qnav");
    let text = std::fs::read_to_string(&path).unwrap();
    ok(d, &["eval", "--policy", "run/policy.qnav"]);
    // One digit of one action value changed: still a valid policy, but not the one written.
    let at = text.find("\"q\":[[").unwrap() + 6;
    let digit = text[at..]
        .find(|c: char| c.is_ascii_digit() && c != '0')
        .unwrap()
        + at;
    let mut damaged = text.clone();
    let flipped = if &text[digit..=digit] == "9" {
        "8"
    } else {
        "9"
    };
    damaged.replace_range(digit..=digit, flipped);
    std::fs::write(d.join("damaged.qnav"), damaged).unwrap();
    let err = fails(d, &["eval", "--policy", "damaged.qnav"], 1);
    assert!(
        err.contains("damaged.qnav: checksum:") && err.contains("damaged or edited"),
        "{err}"
    );
}

/// FNV-1a as policy files use it, written out again so that the test does not trust the code.
fn fnv1a(body: &str) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in body.bytes() {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    format!("fnv1a64:{h:016x}")
}

#[test]
fn a_policy_written_before_a_field_was_added_still_passes_its_checksum() {
    let dir = common::tiny_dir();
    let d = dir.path();
    tiny_policy(d);
    let text = std::fs::read_to_string(d.join("run/policy.qnav")).unwrap();
    // The file as a qnav without the sensors' `line_extraction` table wrote it: that table gone,
    // the checksum of what is left, at the end, as `save` puts it.
    let start = text.find(",\"line_extraction\":{").unwrap();
    let end = start + text[start..].find('}').unwrap() + 1;
    let older = format!("{}{}", &text[..start], &text[end..]);
    let cut = older.rfind(",\"checksum\":").unwrap();
    let body = format!("{}}}", &older[..cut]);
    let older = format!("{},\"checksum\":\"{}\"}}", &older[..cut], fnv1a(&body));
    std::fs::write(d.join("older.qnav"), &older).unwrap();
    ok(d, &["eval", "--policy", "older.qnav"]);
    // Damage in such a file is still found.
    let damaged = older.replacen("\"seed\":", "\"seed\":1", 1);
    std::fs::write(d.join("older-damaged.qnav"), damaged).unwrap();
    let err = fails(d, &["eval", "--policy", "older-damaged.qnav"], 1);
    assert!(err.contains("checksum"), "{err}");
}
