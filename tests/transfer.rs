//! `qnav transfer` and `train --randomize`: a study is a grid of cells in a fixed order, runs end
//! to end from the command line, resumes to the same tables, and trains under drawn dynamics
//! deterministically.

use crate::common::{self, fails, ok};
use qnav::sim::BackendKind;
use qnav::sim::randomize::{Randomize, draw};
use qnav::studies::transfer::{Sweep, TransferConfig};

#[test]
fn sweeps_parse_and_refuse_what_a_profile_cannot_take() {
    let s = Sweep::parse("wheel_slip_frac=0, 0.1,0.3").unwrap();
    assert_eq!(
        (s.field.as_str(), s.values),
        ("wheel_slip_frac", vec![0.0, 0.1, 0.3])
    );
    assert!(Sweep::parse("sensor.range_sigma_m=0,0.05").is_ok());
    for bad in [
        "wheel_slip_frac",
        "wheel_slip_frac=a",
        "no_such_field=0,1",
        "wheel_slip_frac=0,2",
    ] {
        assert!(Sweep::parse(bad).is_err(), "{bad}");
    }
}

#[test]
fn the_cells_are_a_grid_in_canonical_order() {
    let c = TransferConfig {
        policies: vec!["a.qnav".into(), "b.qnav".into()],
        worlds: vec![],
        profiles: vec!["paper".into()],
        sweeps: vec![
            Sweep::parse("wheel_slip_frac=0,0.1").unwrap(),
            Sweep::parse("translation_noise_frac=0,0.1,0.2").unwrap(),
        ],
        backends: vec![BackendKind::Planar, BackendKind::Full],
        robots: vec![],
        noise_seeds: vec![0, 1],
        landmarks: true,
        goal: true,
        max_basic_actions: None,
        train: None,
    };
    let cells = c.cells();
    assert_eq!(cells.len(), 2 * 2 * 2 * 3 * 2);
    assert_eq!(cells, c.cells());
    let keys: std::collections::BTreeSet<String> = cells.iter().map(|x| x.key(&c)).collect();
    assert_eq!(keys.len(), cells.len(), "every cell has a key of its own");
    // The first field varies slowest, the noise seed fastest.
    assert_eq!(cells[1].values, vec![0.0, 0.0]);
    assert_eq!(cells[1].noise_seed, 1);
    assert_eq!(cells[2].values, vec![0.0, 0.1]);
    assert_eq!(cells[6].values, vec![0.1, 0.0]);
    let d = c.dynamics(&cells[11]).unwrap();
    assert_eq!((d.wheel_slip_frac, d.translation_noise_frac), (0.1, 0.2));
}

#[test]
fn randomized_dynamics_stay_in_their_ranges_and_follow_the_seed() {
    let r = vec![
        Randomize::parse("wheel_slip_frac=0.1..0.3").unwrap(),
        Randomize::parse("physics.mass_scale=0.5..2").unwrap(),
    ];
    assert!(Randomize::parse("wheel_slip_frac=0.3..0.1").is_err());
    assert!(
        Randomize::parse("wheel_slip_frac=0..5").is_err(),
        "beyond the field's range"
    );
    let base = qnav::DynamicsProfile::paper();
    let mut rng = qnav::rng::stream(3, qnav::rng::Stream::Randomize);
    let mut seen = Vec::new();
    for _ in 0..200 {
        let p = draw(&base, &r, &mut rng).unwrap();
        assert!((0.1..=0.3).contains(&p.wheel_slip_frac));
        assert!((0.5..=2.0).contains(&p.physics.mass_scale));
        assert_eq!(
            p.rotation_noise_frac, base.rotation_noise_frac,
            "other fields stay"
        );
        seen.push(p.wheel_slip_frac);
    }
    let mut again = qnav::rng::stream(3, qnav::rng::Stream::Randomize);
    assert_eq!(
        draw(&base, &r, &mut again).unwrap().wheel_slip_frac,
        seen[0]
    );
    assert!(
        seen.iter().any(|x| *x < 0.15) && seen.iter().any(|x| *x > 0.25),
        "spread over the range"
    );
}

#[test]
fn a_whole_number_field_is_randomised_over_its_whole_numbers() {
    // It drew 12.21... and failed at episode 0.
    let r = vec![Randomize::parse("physics.solver_iterations=1..64").unwrap()];
    let base = qnav::DynamicsProfile::paper();
    let mut rng = qnav::rng::stream(5, qnav::rng::Stream::Randomize);
    let mut seen = std::collections::BTreeSet::new();
    for _ in 0..2000 {
        let n = draw(&base, &r, &mut rng).unwrap().physics.solver_iterations;
        assert!((1..=64).contains(&n), "{n}");
        seen.insert(n);
    }
    // Every value, the ends included, each about 2000 / 64 = 31 times.
    assert_eq!(seen.len(), 64);
    assert!(Randomize::parse("physics.solver_iterations=1.5..64").is_err());
    assert!(Randomize::parse("physics.solver_iterations=0..64").is_err());
    assert!(
        Randomize::parse_all(&["wheel_slip_frac=0..0.1", "wheel_slip_frac=0.2..0.3"]).is_err(),
        "a field randomised twice"
    );
}

fn train(d: &std::path::Path, out: &str, extra: &[&str]) {
    let mut args = common::tiny_train(out, "60", &["--test-every", "30"]);
    args.extend_from_slice(extra);
    ok(d, &args);
}

#[test]
fn randomized_training_is_deterministic_and_differs_from_fixed_dynamics() {
    let dir = common::tiny_dir();
    let d = dir.path();
    let rand = ["--randomize", "translation_noise_frac=0..0.4"];
    train(d, "r1", &rand);
    train(d, "r2", &rand);
    train(d, "fixed", &[]);
    assert_eq!(
        common::policy_values(&d.join("r1")),
        common::policy_values(&d.join("r2"))
    );
    assert_ne!(
        common::policy_values(&d.join("r1")),
        common::policy_values(&d.join("fixed"))
    );
    let config = std::fs::read_to_string(d.join("r1/config.json")).unwrap();
    assert!(
        config.contains("translation_noise_frac") && config.contains("\"hi\": 0.4"),
        "{config}"
    );
    let fixed = std::fs::read_to_string(d.join("fixed/config.json")).unwrap();
    assert!(
        !fixed.contains("randomize"),
        "runs without it keep their files as before"
    );
    let err = fails(
        d,
        &[
            "train",
            "--world",
            "tiny.toml",
            "--out",
            "bad",
            "--randomize",
            "wheel_slip_frac=1..0",
        ],
        2,
    );
    assert!(err.contains("--randomize"), "{err}");
}

#[test]
fn a_study_runs_end_to_end_resumes_and_draws_the_matrix() {
    let dir = common::tiny_dir();
    let d = dir.path();
    train(d, "paper", &[]);
    train(d, "noisy", &["--dynamics", "noisy"]);
    let args = [
        "transfer",
        "--quiet",
        "--policy",
        "paper/policy.qnav",
        "noisy/policy.qnav",
        "--dynamics",
        "paper,noisy",
        "--sweep",
        "wheel_slip_frac=0,0.2",
        "--seeds",
        "2",
        "--out",
        "t",
    ];
    let out = ok(d, &args);
    assert!(
        out.contains("trained noisy") && out.contains("transfer.csv"),
        "{out}"
    );
    let csv = std::fs::read_to_string(d.join("t/transfer.csv")).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    assert!(lines[0].starts_with("policy,repr,training_seed,trained_under,world,backend,robot,profile,wheel_slip_frac,noise_seed,runs,successes"));
    assert_eq!(lines.len(), 1 + 2 * 2 * 2 * 2, "a row per cell");
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("t/summary.json")).unwrap()).unwrap();
    let groups = summary["groups"].as_array().unwrap();
    assert_eq!(
        groups.len(),
        2 * 2 * 2,
        "trained under x tested under x slip"
    );
    let starts: u64 = lines[1].split(',').nth(10).unwrap().parse().unwrap();
    for g in groups {
        let (k, n) = (
            g["success"]["k"].as_u64().unwrap(),
            g["success"]["n"].as_u64().unwrap(),
        );
        assert!(
            k <= n && n == 2 * starts,
            "two noise seeds of every start: {g}"
        );
    }
    for f in [
        "success-vs-wheel_slip_frac.png",
        "matrix-color-rlpr.svg",
        "matrix-color-rlpr.png",
    ] {
        assert!(d.join("t/figures").join(f).exists(), "{f}");
    }
    // Again: every cell is kept, the tables are the same.
    ok(d, &args);
    assert_eq!(
        std::fs::read_to_string(d.join("t/transfer.csv")).unwrap(),
        csv
    );
    // Other settings on the same directory are refused.
    let mut other = args.to_vec();
    let seeds = other.len() - 3;
    other[seeds] = "3";
    let err = fails(d, &other, 2);
    assert!(err.contains("--out"), "{err}");
    let err = fails(
        d,
        &[
            "transfer",
            "--policy",
            "paper/policy.qnav",
            "--sweep",
            "nosuch=1",
            "--out",
            "u",
        ],
        2,
    );
    assert!(err.contains("nosuch"), "{err}");
}

#[test]
fn a_matrix_trains_under_each_profile_with_and_without_randomisation() {
    let dir = common::tiny_dir();
    let d = dir.path();
    let args = [
        "transfer",
        "--quiet",
        "--train-profiles",
        "paper,noisy",
        "--train-world",
        "tiny.toml",
        "--train-repr",
        "color-rlpr",
        "--train-seeds",
        "5..6",
        "--train-episodes",
        "60",
        "--train-randomize",
        "wheel_slip_frac=0..0.2",
        "--test-profiles",
        "ideal,paper",
        "--seeds",
        "1",
        "--out",
        "m",
    ];
    let out = ok(d, &args);
    for row in [
        "trained paper ",
        "trained paper~randomized ",
        "trained noisy ",
        "trained noisy~randomized ",
    ] {
        assert!(out.contains(row), "no row {row:?}: {out}");
    }
    let config =
        std::fs::read_to_string(d.join("m/train/noisy~randomized/color-rlpr/seed-5/config.json"))
            .unwrap();
    assert!(config.contains("wheel_slip_frac"), "{config}");
    assert!(d.join("m/figures/matrix-color-rlpr.png").exists());
    let csv = std::fs::read_to_string(d.join("m/transfer.csv")).unwrap();
    assert_eq!(
        csv.lines().count(),
        1 + 4 * 2,
        "4 training rows x 2 test profiles"
    );
    ok(d, &args);
    assert_eq!(
        std::fs::read_to_string(d.join("m/transfer.csv")).unwrap(),
        csv,
        "resumed, nothing retrained"
    );
}

#[test]
fn the_grid_is_counted_before_it_is_built() {
    // Four 100-value sweeps are 1e8 cells: built first, they took gigabytes before the check.
    let values: Vec<f64> = (0..100).map(|i| f64::from(i) / 1000.0).collect();
    let sweep = |field: &str| Sweep {
        field: field.into(),
        values: values.clone(),
    };
    let mut c = TransferConfig::new(vec!["p.qnav".into()]);
    c.sweeps = [
        "wheel_slip_frac",
        "translation_noise_frac",
        "rotation_noise_frac",
        "sensor.dropout_prob",
    ]
    .map(sweep)
    .to_vec();
    assert_eq!(c.cell_count(), 3 * 100u64.pow(4));
    let e = c.validate().unwrap_err().to_string();
    assert!(e.contains("300000000 cells; at most 1,000,000"), "{e}");
    c.sweeps.truncate(1);
    assert_eq!(c.cell_count(), c.cells().len() as u64);
    c.validate().unwrap();
}

#[test]
fn one_setting_given_twice_is_refused_and_two_with_one_stem_get_cells_of_their_own() {
    let dir = common::tiny_dir();
    let d = dir.path();
    train(d, "p", &[]);
    let study = |out: &str, extra: &[&str]| -> Vec<String> {
        let mut a = vec![
            "transfer",
            "--quiet",
            "--policy",
            "p/policy.qnav",
            "--seeds",
            "1",
        ];
        a.extend_from_slice(extra);
        a.extend_from_slice(&["--out", out]);
        a.into_iter().map(str::to_owned).collect()
    };
    let run = |args: &[String], code: i32| {
        let a: Vec<&str> = args.iter().map(String::as_str).collect();
        fails(d, &a, code)
    };
    for (extra, says) in [
        (
            &["--sweep", "wheel_slip_frac=0.1,0.1"][..],
            "wheel_slip_frac=0.1 is given twice",
        ),
        (&["--sweep", "wheel_slip_frac=0,-0"][..], "is given twice"),
        (
            &[
                "--sweep",
                "wheel_slip_frac=0,0.5",
                "--sweep",
                "wheel_slip_frac=1",
            ][..],
            "the swept field \"wheel_slip_frac\" is given twice",
        ),
        (
            &["--dynamics", "ideal,ideal"][..],
            "\"ideal\" is given twice",
        ),
        (&["--world", "tiny.toml,tiny.toml"][..], "is given twice"),
        (
            &[
                "--train-profiles",
                "ideal,ideal",
                "--train-world",
                "tiny.toml",
            ][..],
            "the training profile \"ideal\" is given twice",
        ),
    ] {
        let err = run(&study("dup", extra), 2);
        assert!(err.contains(says) && err.contains("--"), "{extra:?}: {err}");
        assert!(!d.join("dup").exists(), "{extra:?} claimed its --out");
    }
    // The bundled `noisy` and a file noisy.toml without noise: two cells, two rows, each its own.
    std::fs::write(
        d.join("noisy.toml"),
        "translation_noise_frac = 0.0\nrotation_noise_frac = 0.0\nheading_jitter_deg = 0.0\n",
    )
    .unwrap();
    let a = study("s", &["--dynamics", "noisy,./noisy.toml"]);
    ok(d, &a.iter().map(String::as_str).collect::<Vec<_>>());
    let cells = d.join("s/cells/policy0/own/planar/own");
    assert_eq!(common::names(&cells), ["noisy", "noisy.toml"]);
    let csv = std::fs::read_to_string(d.join("s/transfer.csv")).unwrap();
    let profiles: Vec<&str> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(7).unwrap())
        .collect();
    assert_eq!(profiles, ["noisy", "noisy.toml"], "{csv}");
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("s/summary.json")).unwrap()).unwrap();
    assert_eq!(summary["groups"].as_array().unwrap().len(), 2, "{summary}");
}

#[test]
fn a_failed_study_leaves_its_out_free_and_a_foreign_directory_is_refused() {
    let dir = common::tiny_dir();
    let d = dir.path();
    train(d, "p", &[]);
    let base = [
        "transfer",
        "--quiet",
        "--policy",
        "p/policy.qnav",
        "--seeds",
        "1",
    ];
    // A typo fails before the directory is claimed; the corrected command runs there.
    let err = fails(
        d,
        &[&base[..], &["--world", "nope", "--out", "t"]].concat(),
        2,
    );
    assert!(err.contains("nope"), "{err}");
    assert!(
        !d.join("t/transfer.json").exists() && !d.join("t/sweep.json").exists(),
        "the typo claimed t"
    );
    ok(d, &[&base[..], &["--out", "t"]].concat());
    let sweep = std::fs::read_to_string(d.join("t/sweep.json")).unwrap();
    // A reproduction into the transfer study, or into a training run, is refused, and the study
    // is left as it was.
    for (out, says) in [("t", "another kind of sweep"), ("p", "a training run")] {
        let err = fails(d, &common::quick_fig8(&["--out", out]), 2);
        assert!(err.contains(says) && err.contains("--out"), "{err}");
    }
    assert_eq!(
        std::fs::read_to_string(d.join("t/sweep.json")).unwrap(),
        sweep
    );
    ok(d, &["merge", "t"]);
    // The user's own files, too; job files qnav wrote before the sweep are not foreign.
    std::fs::create_dir(d.join("mine")).unwrap();
    std::fs::write(d.join("mine/notes.txt"), "mine").unwrap();
    let err = fails(d, &[&base[..], &["--out", "mine"]].concat(), 2);
    assert!(
        err.contains("files qnav did not write there (notes.txt)"),
        "{err}"
    );
    std::fs::create_dir_all(d.join("jobs/slurm")).unwrap();
    std::fs::write(d.join("jobs/qnav-transfer.sbatch"), "#!/bin/bash\n").unwrap();
    ok(d, &[&base[..], &["--out", "jobs"]].concat());
}

#[test]
fn a_field_randomised_twice_is_refused_by_the_library_too() {
    let mut c = qnav::run::config::TrainConfig::paper("office", qnav::ReprKind::ColorRlpr).unwrap();
    c.randomize = vec![
        Randomize::parse("wheel_slip_frac=0..0.1").unwrap(),
        Randomize::parse("wheel_slip_frac=0.2..0.3").unwrap(),
    ];
    let e = c.validate().unwrap_err().to_string();
    assert!(e.contains("randomised twice"), "{e}");
    let mut t = TransferConfig::new(vec!["p.qnav".into()]);
    t.train = Some(qnav::studies::transfer::train_grid::TrainGrid {
        world: "office".into(),
        reprs: vec![qnav::ReprKind::ColorRlpr],
        profiles: vec!["paper".into()],
        randomize: c.randomize.clone(),
        seeds: vec![0],
        episodes: 10,
        backend: BackendKind::Planar,
    });
    let e = t.validate().unwrap_err().to_string();
    assert!(e.contains("randomised twice"), "{e}");
}

/// The matrix figure's row labels fit left of its cells, however long: "trained
/// noisy~randomized, planar" was cut off at the image's edge.
#[test]
fn heatmap_row_labels_fit_in_the_figure() {
    use qnav::plot::heatmap::render_heatmap;
    let rows: Vec<String> = [
        "trained ideal, planar",
        "trained noisy~randomized, planar on full",
    ]
    .map(String::from)
    .to_vec();
    let cols = vec!["ideal".to_owned(), "paper".to_owned()];
    let values = vec![vec![Some(1.0), Some(0.5)], vec![Some(0.25), None]];
    let svg = render_heatmap(
        &rows,
        &cols,
        &values,
        ("tested under", "trained under"),
        "t",
    );
    for r in &rows {
        // A label is drawn right-aligned at x; at 11 px it is at most 6.7 px a character wide.
        let at = svg.find(&format!(">{r}</text>")).expect("label drawn");
        let tag = &svg[svg[..at].rfind("<text").unwrap()..at];
        let x: f64 = tag
            .split("x=\"")
            .nth(1)
            .unwrap()
            .split('"')
            .next()
            .unwrap()
            .parse()
            .unwrap();
        assert!(
            x - 6.7 * r.chars().count() as f64 >= 0.0,
            "{r} starts left of 0: {tag}"
        );
        assert!(tag.contains("text-anchor=\"end\""), "{tag}");
    }
}
