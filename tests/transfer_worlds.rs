//! `qnav transfer` over many worlds (issue 38): generated worlds by name, a directory of world
//! files, `generated:KIND:K`, and goal-free runs measured by collisions and the share explored,
//! with every world pooled per policy so that intervals are over training seeds.

use crate::common::{self, fails, ok};
use qnav::studies::transfer::expand_worlds;
use qnav::worldgen::generate::{GenerateConfig, Kind, generate};

#[test]
fn a_generated_world_is_named_by_kind_and_seed() {
    for (kind, seed) in [(Kind::Corridors, 3), (Kind::Office, 0), (Kind::Maze, 17)] {
        let name = qnav::worldgen::generate::name(kind, seed);
        assert_eq!(name, format!("generated-{}-{seed}", kind.name()));
        let w = qnav::worldgen::generate::world(&name).unwrap();
        assert_eq!(w, generate(&GenerateConfig::new(kind), seed).unwrap());
    }
    for bad in [
        "generated-blob-3",
        "generated-maze-x",
        "generated-maze",
        "generated-",
    ] {
        let e = qnav::worldgen::generate::world(bad)
            .unwrap_err()
            .to_string();
        assert!(e.contains("generated-KIND-SEED") && e.contains(bad), "{e}");
    }
}

#[test]
fn a_world_list_expands_generated_kinds_and_directories_in_order() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    for f in ["b.toml", "a.toml", "notes.txt"] {
        std::fs::write(d.join(f), "").unwrap();
    }
    std::fs::create_dir(d.join("sub.toml")).unwrap();
    let entries = vec![
        "office".to_owned(),
        "generated:maze:3".to_owned(),
        d.display().to_string(),
    ];
    let got = expand_worlds(&entries).unwrap();
    let file = |f: &str| d.join(f).display().to_string();
    assert_eq!(
        got,
        [
            "office".to_owned(),
            "generated-maze-0".into(),
            "generated-maze-1".into(),
            "generated-maze-2".into(),
            file("a.toml"),
            file("b.toml"),
        ]
    );
    let empty = tempfile::tempdir().unwrap();
    for bad in [
        "generated:maze:0".to_owned(),
        "generated:maze:10001".to_owned(),
        "generated:blob:3".to_owned(),
        "generated:maze".to_owned(),
        empty.path().display().to_string(),
    ] {
        let e = expand_worlds(std::slice::from_ref(&bad))
            .unwrap_err()
            .to_string();
        assert!(e.contains("transfer.worlds") && e.contains(&bad), "{e}");
    }
}

#[test]
fn a_goal_free_study_over_generated_worlds_pools_every_world_per_policy() {
    let dir = common::tiny_dir();
    let d = dir.path();
    for seed in ["0", "1"] {
        let out = format!("g{seed}");
        ok(
            d,
            &common::tiny_train_as(
                "color-grlpr",
                &out,
                "40",
                &["--test-every", "20", "--seed", seed],
            ),
        );
    }
    let args = [
        "transfer",
        "--quiet",
        "--policy",
        "g0/policy.qnav",
        "g1/policy.qnav",
        "--world",
        "generated:corridors:2",
        "--landmarks",
        "off",
        "--no-goal",
        "--max-actions",
        "60",
        "--seeds",
        "1",
        "--out",
        "t",
    ];
    let out = ok(d, &args);
    assert!(
        out.contains("in all 2 worlds") && out.contains("of the world explored"),
        "{out}"
    );
    let csv = std::fs::read_to_string(d.join("t/transfer.csv")).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    assert!(lines[0].ends_with(",explored"), "{}", lines[0]);
    assert_eq!(lines.len(), 1 + 2 * 2, "a row per policy and world");
    assert!(
        lines[1..]
            .iter()
            .all(|l| l.contains(",generated-corridors-"))
    );
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("t/summary.json")).unwrap()).unwrap();
    assert_eq!(summary["config"]["goal"], false);
    assert_eq!(summary["config"]["worlds"][1], "generated-corridors-1");
    assert_eq!(summary["groups"].as_array().unwrap().len(), 2);
    let pooled = summary["over_worlds"].as_array().unwrap();
    assert_eq!(pooled.len(), 1);
    assert_eq!(pooled[0]["policies"], 2);
    assert_eq!(pooled[0]["setting"]["world"], "all 2 worlds");
    // Goal-free: no run reaches a goal; each one collides or runs to the cap.
    assert_eq!(pooled[0]["success"]["k"], 0);
    let explored = pooled[0]["explored_over_policies"]["mean"]
        .as_f64()
        .unwrap();
    assert!(explored > 0.0 && explored <= 1.0, "{explored}");
    // The distributions over the worlds, one figure per goal-free measure, a curve per family.
    for name in ["collide", "explored"] {
        let svg = std::fs::read_to_string(d.join(format!("t/figures/worlds-{name}.svg"))).unwrap();
        assert!(svg.contains("generated-corridors (2)"), "{svg}");
        assert!(d.join(format!("t/figures/worlds-{name}.png")).exists());
    }
    assert!(
        !d.join("t/figures/worlds-success.svg").exists(),
        "no goal, no success"
    );
    // The same command continues the study to the same tables.
    let again = ok(d, &args);
    assert_eq!(again, out);
    assert_eq!(
        std::fs::read_to_string(d.join("t/transfer.csv")).unwrap(),
        csv
    );
    // A bad world list is refused before anything is written.
    let e = fails(
        d,
        &[
            "transfer",
            "--quiet",
            "--policy",
            "g0/policy.qnav",
            "--world",
            "generated:corridors:many",
            "--out",
            "bad",
        ],
        2,
    );
    assert!(
        e.contains("--world") && e.contains("generated:KIND:K"),
        "{e}"
    );
    assert!(!d.join("bad").exists());
}
