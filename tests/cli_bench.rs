//! `qnav bench` end to end: the JSON a tracker reads, the settings it echoes, and its errors.

use crate::common;

use common::{fails, ok};

fn json(dir: &std::path::Path, args: &[&str]) -> serde_json::Value {
    let out = ok(dir, args);
    serde_json::from_str(&out).unwrap_or_else(|e| panic!("not JSON ({e}):\n{out}"))
}

#[test]
fn json_has_every_backend_with_its_rates_and_ratios() {
    let dir = tempfile::tempdir().unwrap();
    let v = json(
        dir.path(),
        &[
            "bench",
            "--backend",
            "all",
            "--seconds",
            "0.01",
            "--repeats",
            "2",
            "--threads",
            "2",
            "--train-episodes",
            "1",
            "--lidar-rays",
            "36",
            "--json",
        ],
    );
    for name in ["reference", "planar", "full"] {
        let b = &v[name];
        for key in [
            "physics_steps_per_s",
            "control_steps_per_s",
            "rlpr_encodings_per_s",
            "color_rlpr_keys_per_s",
            "train_episodes_per_s",
            "train_basic_actions_per_s",
            "train_grlpr_basic_actions_per_s",
            "parallel_control_steps_per_s",
        ] {
            let x = b[key]
                .as_f64()
                .unwrap_or_else(|| panic!("{name}.{key} missing: {b}"));
            assert!(x > 0.0, "{name}.{key} = {x}");
            let spread = &b["spread"][key];
            let (lo, med, hi) = (
                spread["min"].as_f64().unwrap(),
                spread["median"].as_f64().unwrap(),
                spread["max"].as_f64().unwrap(),
            );
            assert!(lo <= med && med <= hi, "{name}.{key}: {spread}");
            assert_eq!(med, x, "{name}.{key}: the field is the median");
        }
        assert_eq!(b["parallel_threads"], 2);
        let us = b["control_step_us"].as_f64().unwrap();
        let rate = b["control_steps_per_s"].as_f64().unwrap();
        assert!(
            (us * rate - 1e6).abs() < 1.0,
            "{us} us and {rate}/s disagree"
        );
    }
    // Ratios are to the reference backend of the same run, which has none itself.
    let r = v["planar"]["ratio_to_reference"]["control_steps_per_s"]
        .as_f64()
        .unwrap();
    let expect = v["planar"]["control_steps_per_s"].as_f64().unwrap()
        / v["reference"]["control_steps_per_s"].as_f64().unwrap();
    assert!((r - expect).abs() < 1e-9 * expect, "{r} vs {expect}");
    assert!(v["reference"].get("ratio_to_reference").is_none());
    // The settings that shape the cost come back, with what ran on what.
    let s = &v["settings"];
    assert_eq!(s["dt_s"], 0.005);
    assert_eq!(s["substeps"], 10);
    assert_eq!(s["landmark_rays"], 7);
    assert_eq!(s["lidar_rays"], 36);
    assert_eq!(s["range_m"], 4.0);
    assert_eq!(
        s["backends"],
        serde_json::json!(["reference", "planar", "full"])
    );
    assert_eq!(
        v["backend_order"],
        serde_json::json!(["reference", "planar", "full"])
    );
    assert_eq!(v["rapier_version"], qnav::bench::system::RAPIER_VERSION);
    assert!(v["cpu"].as_str().is_some_and(|c| !c.is_empty()));
}

#[test]
fn table_names_each_rate_and_backend() {
    let dir = tempfile::tempdir().unwrap();
    let out = ok(
        dir.path(),
        &[
            "bench",
            "--backend",
            "planar",
            "--seconds",
            "0.01",
            "--repeats",
            "1",
            "--train-episodes",
            "0",
            "--dt",
            "0.01",
            "--substeps",
            "5",
        ],
    );
    for needle in [
        "planar",
        "physics steps/s",
        "control steps/s",
        "RLPR encodings/s",
        "dt 0.01 s x 5 substeps",
    ] {
        assert!(out.contains(needle), "{needle:?} missing:\n{out}");
    }
    // Training was skipped: no row for it.
    assert!(!out.contains("training"), "{out}");
}

#[test]
fn bad_settings_are_usage_errors_naming_the_flag() {
    let dir = tempfile::tempdir().unwrap();
    for (args, flag) in [
        (vec!["--dt", "0"], "--dt"),
        (vec!["--substeps", "0"], "--substeps"),
        (vec!["--lidar-rays", "2"], "--lidar-rays"),
        (vec!["--range=-1"], "--range"),
        (vec!["--backend", "mujoco"], "--backend"),
        (vec!["--repeats", "0"], "--repeats"),
        (vec!["--threads", "0"], "--threads"),
    ] {
        let mut all = vec!["bench"];
        all.extend(args);
        let err = fails(dir.path(), &all, 2);
        assert!(err.contains(flag), "{flag}: {err}");
    }
    let err = fails(dir.path(), &["bench", "--world", "no-such-world"], 2);
    assert!(err.contains("no-such-world"), "{err}");
}

#[test]
fn pinned_rapier_version_is_the_one_reported() {
    let toml = std::fs::read_to_string(common::repo_path("Cargo.toml")).unwrap();
    let v = qnav::bench::system::RAPIER_VERSION;
    for krate in ["rapier2d", "rapier3d", "rapier3d-urdf"] {
        let pin = format!("{krate} = \"={v}\"");
        assert!(toml.contains(&pin), "Cargo.toml does not pin {pin}");
    }
}

#[test]
fn trained_agent_memory_is_reported_from_its_policy_file() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(d.join("tiny.toml"), common::TINY_WORLD).unwrap();
    ok(
        d,
        &[
            "train",
            "--world",
            "tiny.toml",
            "--repr",
            "color-rlpr",
            "--episodes",
            "30",
            "--test-every",
            "30",
            "--out",
            "run",
            "--quiet",
        ],
    );
    let v = json(
        d,
        &[
            "bench",
            "--backend",
            "reference",
            "--seconds",
            "0.01",
            "--repeats",
            "1",
            "--train-episodes",
            "0",
            "--agent",
            "run/policy.qnav",
            "--json",
        ],
    );
    let a = &v["trained_agent"];
    assert_eq!(a["repr"], "color-rlpr", "{v}");
    assert_eq!(a["episodes"], 30);
    let states = a["states"].as_u64().unwrap();
    let heap = a["heap_bytes"].as_u64().unwrap();
    assert!(states > 0, "{a}");
    // At least one f64 per action of every state.
    assert!(heap >= states * 3 * 8, "{a}");
    let err = fails(d, &["bench", "--agent", "missing.qnav"], 1);
    assert!(err.contains("missing.qnav"), "{err}");
}

#[test]
fn whole_run_and_instruction_count_report_a_real_training_run() {
    let dir = tempfile::tempdir().unwrap();
    let v = json(
        dir.path(),
        &[
            "bench",
            "--backend",
            "all",
            "--seconds",
            "0.01",
            "--repeats",
            "2",
            "--train-episodes",
            "0",
            "--whole-run",
            "20",
            "--instructions",
            "2",
            "--json",
        ],
    );
    // The full backend's whole run would take hours: planar and reference only.
    let runs = v["whole_runs"].as_array().expect("whole_runs");
    let backends: Vec<&str> = runs
        .iter()
        .map(|r| r["backend"].as_str().unwrap())
        .collect();
    assert_eq!(backends, ["reference", "planar"]);
    for r in runs {
        assert_eq!(r["episodes"], 20);
        let (secs, eps) = (
            r["seconds"].as_f64().unwrap(),
            r["episodes_per_s"].as_f64().unwrap(),
        );
        assert!(secs > 0.0 && eps > 0.0, "{r}");
        // Medians over the bench's repeats, the median inside its spread.
        assert_eq!(r["repeats"], 2, "{r}");
        let spread = &r["episodes_per_s_spread"];
        let (lo, mid, hi) = (
            spread["min"].as_f64().unwrap(),
            spread["median"].as_f64().unwrap(),
            spread["max"].as_f64().unwrap(),
        );
        assert!(lo <= mid && mid <= hi && mid == eps, "{r}");
        assert!((20.0 / hi..=20.0 / lo).contains(&secs), "{r}");
        assert_eq!(
            r["final_test"][1], 20,
            "a test from each of the office's starts: {r}"
        );
    }
    let valgrind = std::process::Command::new("valgrind")
        .arg("--version")
        .output()
        .is_ok_and(|o| o.status.success());
    if valgrind {
        let c = &v["instructions"];
        let (all, basic) = (
            c["instructions"].as_u64().unwrap(),
            c["basic_actions"].as_u64().unwrap(),
        );
        assert!(basic > 0 && all > basic * 1000, "{c}");
        let per = c["per_basic_action"].as_f64().unwrap();
        assert!((per - all as f64 / basic as f64).abs() < 1e-6 * per, "{c}");
    } else {
        assert!(v.get("instructions").is_none());
    }
}
