//! `qnav reproduce`: its plan is a pure function of its settings, its statistics are right, and a
//! quick reproduction runs end to end, resumes to the same results and refuses bad input.

use crate::common::{fails, ok, quick_fig8};
use qnav::sim::BackendKind;
use qnav::stats::{mean_ci, wilson};
use qnav::studies::reproduce::plan::{Planner, Which};
use qnav::studies::reproduce::protocol::{Override, Protocol};
use qnav::studies::reproduce::protocol::{leaves, same_value};
use qnav::studies::reproduce::{Part, ReproduceConfig};
use std::collections::BTreeSet;

fn planner(seeds: u64) -> Planner {
    let protocol = Protocol::load("paper", &[]).unwrap();
    Planner {
        seeds: (0..seeds).collect(),
        scale: protocol.scale(false).unwrap(),
        protocol,
    }
}

#[test]
fn wilson_and_t_intervals_match_hand_computed_values() {
    // 0 of 20: [0, z^2 / (n + z^2)] = [0, 0.1611].
    let r = wilson(0, 20);
    assert_eq!(r.lo, 0.0);
    assert!((r.hi - 0.1611).abs() < 1e-4, "{r:?}");
    // 20 of 20 mirrors it.
    let r = wilson(20, 20);
    assert!((r.lo - 0.8389).abs() < 1e-4 && r.hi == 1.0, "{r:?}");
    // 1, 2, 3: mean 2, s = 1, t(2) = 4.303: 2 +- 4.303 / sqrt(3).
    let m = mean_ci(&[1.0, 2.0, 3.0]).unwrap();
    assert!((m.mean - 2.0).abs() < 1e-12);
    assert!((m.hi - 2.0 - 4.303 / 3f64.sqrt()).abs() < 1e-9, "{m:?}");
    assert!(mean_ci(&[]).is_none());
    let one = mean_ci(&[5.0]).unwrap();
    assert_eq!((one.lo, one.hi), (5.0, 5.0));
}

#[test]
fn the_plan_is_canonical_and_shares_runs_between_parts() {
    let all = planner(2).plan(&Part::ALL).unwrap();
    assert_eq!(
        all,
        planner(2).plan(&Part::ALL).unwrap(),
        "a pure function of the settings"
    );
    let keys: BTreeSet<_> = all.trainings.iter().map(|t| &t.key).collect();
    assert_eq!(keys.len(), all.trainings.len(), "every run once");
    let eval_keys: BTreeSet<_> = all.evals.iter().map(|e| &e.key).collect();
    assert_eq!(eval_keys.len(), all.evals.len(), "every evaluation once");
    for e in &all.evals {
        assert!(
            all.training(&e.run).is_some(),
            "{} evaluates a planned run",
            e.key
        );
    }
    // Table 1: 5 representations x 2 seeds of 15,000 episodes in office.
    let t1: Vec<_> = all
        .trainings
        .iter()
        .filter(|t| t.key.starts_with("table1/"))
        .collect();
    assert_eq!(t1.len(), 10);
    assert!(
        t1.iter()
            .all(|t| t.config.episodes == 15_000 && t.config.world == "office")
    );
    // Fig. 8 and 9 evaluate the same corridor runs in two worlds.
    let fig8 = planner(2).plan(&[Part::Fig8]).unwrap();
    let both = planner(2).plan(&[Part::Fig8, Part::Fig9]).unwrap();
    assert_eq!(fig8.trainings, both.trainings);
    assert_eq!(both.evals.len(), 2 * fig8.evals.len());
    // The best test's policy, as the paper ran it, and the last test's beside it (not drawn).
    let policies = |key: &str| {
        (fig8.evals.iter())
            .filter(|e| e.run == key && e.world == "corridors")
            .map(|e| (e.which, e.draw))
            .collect::<Vec<_>>()
    };
    assert_eq!(
        policies("corridors/color-grlpr/seed-1"),
        [
            (Which::Best, true),
            (Which::Best, false),
            (Which::Best, false)
        ]
        .into_iter()
        .chain([(Which::Last, false); 3])
        .collect::<Vec<_>>()
    );
    let run = fig8.training("corridors/color-grlpr/seed-1").unwrap();
    assert_eq!((run.config.episodes, run.config.seed), (40_000, 1));
    assert_eq!(
        fig8.training("corridors-early/color-grlpr/seed-1")
            .unwrap()
            .config
            .episodes,
        200
    );
    // The sweep alone still trains Table 1's set-ups it is compared with.
    let sweep = planner(10).plan(&[Part::Baselines]).unwrap();
    assert!(sweep.training("table1/coordinates/seed-2").is_some());
    assert!(
        sweep.training("table1/coordinates/seed-3").is_none(),
        "3 sweep seeds"
    );
    let random = sweep
        .training("baselines/color-rlpr-random-starts/seed-0")
        .unwrap();
    assert!(random.config.random_starts);
    // The ablation: ten seeds of each of its four set-ups, landmark-free in its own world and in
    // the unknown one; its color-GRLPR runs are Fig. 8's.
    let ablation = planner(12).plan(&[Part::Ablation]).unwrap();
    assert_eq!(ablation.trainings.len(), 40);
    assert!(ablation.training("corridors/near-rlpr/seed-9").is_some());
    assert!(ablation.training("corridors/near-rlpr/seed-10").is_none());
    for world in ["corridors", "unknown"] {
        let n = |kind: &str| {
            (ablation.evals.iter())
                .filter(|e| e.world == world && e.run.contains(kind) && !e.landmarks && !e.goal)
                .count()
        };
        assert_eq!((n("near-grlpr"), n("color-rlpr")), (30, 30), "{world}");
    }
    // Sec. 5.1's long runs: the first five seeds of both set-ups, 250,000 episodes in office.
    let long = planner(12).plan(&[Part::Long]).unwrap();
    let keys: Vec<&str> = long.trainings.iter().map(|t| t.key.as_str()).collect();
    assert_eq!(keys.len(), 10);
    assert_eq!(keys[0], "long/color-rlpr/seed-0");
    assert_eq!(keys[9], "long/color-grlpr/seed-4");
    assert!(long.evals.is_empty());
    assert!(long.trainings.iter().all(|t| t.config.episodes == 250_000
        && t.config.world == "office"
        && t.config.test_every == 100));
    // More seeds only add cells: a reproduction grows without redoing what it has.
    let more = planner(3).plan(&Part::ALL).unwrap();
    assert!(
        all.trainings
            .iter()
            .all(|t| more.training(&t.key) == Some(t))
    );
}

fn read(path: &std::path::Path) -> String {
    std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

#[test]
fn a_quick_reproduction_runs_end_to_end_and_an_interrupted_one_resumes_to_the_same_results() {
    let dir = tempfile::tempdir().unwrap();
    // The landmark-free parts together: their trajectory measures and claim lines.
    let args = |out: &'static str| {
        let mut a = quick_fig8(&["--out", out]);
        a[5] = "fig8,fig9,ablation";
        a
    };
    let out = ok(dir.path(), &args("r"));
    assert!(out.contains("REPORT.md"), "{out}");
    let r = dir.path().join("r");
    let results = read(&r.join("results.json"));
    let v: serde_json::Value = serde_json::from_str(&results).unwrap();
    assert_eq!(v["settings"]["seeds"], serde_json::json!([0]));
    assert_eq!(
        v["block"], "calibration",
        "seed 0 is the calibration block's"
    );
    let sha = v["protocol"]["sha256"].as_str().unwrap();
    assert_eq!(sha.len(), 64);
    assert_eq!(v["fig8"]["trained"]["runs_per_cell"], 20);
    assert!(
        v["table1"].is_null() && v["table2"].is_null(),
        "only what was asked for"
    );
    // Per-seed trajectory figures a reader can recompute the claims from, and the claim lines.
    let seed = &v["fig8"]["paths"]["seeds"][0];
    assert_eq!(seed["seed"], 0);
    assert!(seed["corridor_coverage"].as_f64().is_some(), "{seed}");
    assert_eq!(v["fig8"]["paths"]["corridor_regions"], 7);
    assert_eq!(v["fig9"]["paths"]["corridor_regions"], 10);
    let worlds: Vec<_> = (v["ablation"][0]["landmark_free"].as_array().unwrap().iter())
        .map(|p| p["world"].as_str().unwrap())
        .collect();
    assert_eq!(worlds, ["corridors", "unknown"]);
    let ids: Vec<&str> = (v["claims"].as_array().unwrap().iter())
        .map(|c| c["id"].as_str().unwrap())
        .collect();
    for id in [
        "fig8.explores-corridors",
        "fig8.follows-walls",
        "fig9.explores-corridors",
        "ablation.near-rlpr-fails-without-landmarks",
        "ablation.near-grlpr-fails-without-landmarks",
        "ablation.near-grlpr-fails-without-landmarks-unknown",
        "ablation.near-rlpr-longer-curves",
        "ablation.near-grlpr-longer-curves-unknown",
    ] {
        assert!(ids.contains(&id), "no claim {id}: {ids:?}");
    }
    assert_eq!(
        ids.len(),
        ids.iter().collect::<std::collections::BTreeSet<_>>().len(),
        "claim ids are unique"
    );
    let report = read(&r.join("REPORT.md"));
    assert!(
        report.contains(sha),
        "REPORT.md names the protocol's SHA-256"
    );
    for part in [
        "Fig. 8",
        "How a claim is decided",
        "Quick mode",
        "Training seeds 0..1",
        "calibration block",
        "not evidence",
        "## The protocol",
        "| `params.alpha` | 0.2 | paper |",
        "The robot turns 20.0 degrees",
        // Uniform, as DynamicsProfile draws it: not a standard deviation.
        "each translation scaled by a factor drawn uniformly in 1 +- 0.1",
        "## How the trajectories are measured",
        "corridor regions visited",
        "Follows the wall \"most of the time\"",
        "longer trajectories around curves",
    ] {
        assert!(report.contains(part), "REPORT.md lacks {part}");
    }
    let figure =
        r.join("figures/corridors_color-grlpr_seed-0_corridors-off-nogoal-best-noise0.png");
    assert!(
        read_bytes(&figure).starts_with(b"\x89PNG"),
        "a PNG beside each SVG"
    );
    assert!(report.contains("corridors_color-grlpr_seed-0_corridors-off-nogoal-best-noise0.svg"));
    // Again: nothing is left to do, and the results are the same to the byte.
    ok(dir.path(), &args("r"));
    assert_eq!(read(&r.join("results.json")), results);
    // A record from before the trajectory measures is refused, naming it, not read as zero.
    let record = r.join("evals/corridors/color-grlpr/seed-0/corridors-off-nogoal-best-noise0.json");
    let text = read(&record);
    let mut old: serde_json::Value = serde_json::from_str(&text).unwrap();
    old.as_object_mut().unwrap().remove("measures");
    std::fs::write(&record, old.to_string()).unwrap();
    let err = fails(dir.path(), &args("r"), 1);
    assert!(
        err.contains("corridors-off-nogoal-best-noise0.json") && err.contains("measures"),
        "{err}"
    );
    std::fs::write(&record, text).unwrap();

    // Stopped by Ctrl-C in its first training run, then continued: the same results.
    let child = std::process::Command::new(env!("CARGO_BIN_EXE_qnav"))
        .current_dir(dir.path())
        .args(args("s"))
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let curve = dir
        .path()
        .join("s/runs/corridors/color-grlpr/seed-0/curve.csv");
    crate::common::signal_after_first_test(&curve, child.id(), "INT");
    let status = child.wait_with_output().unwrap().status;
    assert_eq!(status.code(), Some(130), "interrupted");
    assert!(
        !dir.path().join("s/results.json").exists(),
        "no results from an unfinished reproduction"
    );
    ok(dir.path(), &args("s"));
    assert_eq!(read(&dir.path().join("s/results.json")), results);

    // Other settings on the same directory are refused, naming the flag: another scale, or an
    // entry of the protocol replaced.
    for other in [
        vec!["reproduce", "--seeds", "1", "--only", "fig8", "--out", "r"],
        quick_fig8(&["--out", "r", "--set", "spec.actions.turn_deg=10"]),
    ] {
        let err = fails(dir.path(), &other, 2);
        assert!(
            err.contains("--out") && err.contains("other settings"),
            "{err}"
        );
    }
}

/// The learning-curve and value-table measures end to end: Table 1, the ablation and the long
/// runs at tiny episode counts, their claim lines, the long runs' figure and the per-seed curves.
#[test]
fn a_quick_reproduction_measures_curves_and_value_tables_and_writes_every_curve() {
    let dir = tempfile::tempdir().unwrap();
    let args = [
        "reproduce",
        "--quick",
        "--seeds",
        "2",
        "--only",
        "table1,ablation,long",
        "--set",
        "quick.office.episodes=100",
        "--set",
        "quick.corridors.episodes=100",
        "--set",
        "quick.long.episodes=200",
        "--out",
        "l",
    ];
    ok(dir.path(), &args);
    let l = dir.path().join("l");
    let v: serde_json::Value = serde_json::from_str(&read(&l.join("results.json"))).unwrap();
    let tables = v["value_tables"].as_array().unwrap();
    assert_eq!(tables.len(), 2, "one per color-RLPR seed");
    for t in tables {
        let p = &t["pairs"];
        let (states, actions, updated) = (
            p["states"].as_u64().unwrap(),
            p["actions"].as_u64().unwrap(),
            p["updated"].as_u64().unwrap(),
        );
        assert!(updated > 0 && updated <= states * actions, "{t}");
        assert_eq!(t["episodes"], 100);
    }
    assert_eq!(v["long"].as_array().unwrap().len(), 2);
    let ids: Vec<&str> = v["claims"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| c["id"].as_str().unwrap())
        .collect();
    for id in [
        "table1.rlpr-state-action-pairs",
        "table1.coordinates-unstable-or-unsuccessful",
        "table1.color-distance-unstable-or-unsuccessful",
        "ablation.near-rlpr-faster-first-full",
        "ablation.near-rlpr-faster-sustained",
        "ablation.near-grlpr-faster-early",
        "ablation.near-grlpr-learns-faster",
        "long.color-rlpr-actions-decrease",
        "long.color-grlpr-actions-decrease",
    ] {
        assert!(ids.contains(&id), "no claim {id} in {ids:?}");
    }
    let report = read(&l.join("REPORT.md"));
    for part in [
        "stable, but unsuccessful |",
        "| seed | episodes | distinct states |",
        "## Sec. 5.1: 200 episodes in `office`",
        "figures/long-office-basic-actions.svg",
        "## Per-seed learning curves",
        "[`curves/table1.csv`](curves/table1.csv): table1, 10 runs, 10 tests",
    ] {
        assert!(report.contains(part), "REPORT.md lacks {part}");
    }
    assert!(read_bytes(&l.join("figures/long-office-basic-actions.png")).starts_with(b"\x89PNG"));
    // Every run's curve, with its key and seed, in the plan's order.
    let long = read(&l.join("curves/long.csv"));
    let lines: Vec<&str> = long.lines().collect();
    assert_eq!(
        lines[0],
        format!("key,seed,{}", qnav::run::curve::CurveRow::HEADER)
    );
    assert_eq!(lines.len(), 1 + 2 * 2, "two runs of two tests");
    let own = read(&l.join("runs/long/color-grlpr/seed-0/curve.csv"));
    assert_eq!(
        lines[4],
        format!("long/color-grlpr/seed-0,0,{}", own.lines().nth(2).unwrap())
    );
}

/// What a tabular policy file lets one count: its states, and the pairs whose value moved from 0,
/// read here from the file's own rows.
#[test]
fn a_trained_policy_s_state_action_pairs_are_counted_from_its_file() {
    let dir = crate::common::tiny_dir();
    ok(dir.path(), &crate::common::tiny_train("t", "30", &[]));
    let path = dir.path().join("t/policy.qnav");
    let policy = qnav::run::policy_file::PolicyFile::load(&path).unwrap();
    let pairs = qnav::studies::reproduce::learning::PairCount::of(&policy.value).unwrap();
    let v: serde_json::Value = serde_json::from_str(&read(&path)).unwrap();
    let q = v["value"]["q"].as_array().unwrap();
    let nonzero = q
        .iter()
        .flat_map(|row| row.as_array().unwrap())
        .filter(|x| x.as_f64().unwrap() != 0.0)
        .count();
    assert_eq!(pairs.states, q.len());
    assert_eq!(pairs.actions, q[0].as_array().unwrap().len());
    assert_eq!(pairs.updated, nonzero);
    assert!(
        pairs.updated > 0 && pairs.updated < pairs.table(),
        "{pairs:?}"
    );
}

fn read_bytes(path: &std::path::Path) -> Vec<u8> {
    std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

#[test]
fn bad_settings_are_refused_naming_the_flag() {
    let dir = tempfile::tempdir().unwrap();
    let err = fails(
        dir.path(),
        &["reproduce", "--quick", "--seeds", "0", "--out", "r"],
        2,
    );
    assert!(err.contains("--seeds"), "{err}");
    let err = fails(
        dir.path(),
        &["reproduce", "--quick", "--threads", "0", "--out", "r"],
        2,
    );
    assert!(err.contains("--threads"), "{err}");
    let err = fails(
        dir.path(),
        &["reproduce", "--quick", "--only", "table3", "--out", "r"],
        2,
    );
    assert!(err.contains("table3"), "{err}");
    assert!(
        !dir.path().join("r/results.json").exists(),
        "nothing written"
    );
}

#[test]
fn the_settings_say_what_the_paper_gives() {
    let p = Protocol::load("paper", &[]).unwrap();
    let s = p.scale(false).unwrap();
    assert_eq!(
        (
            s.office_episodes,
            s.transfer_episodes,
            s.corridors_episodes,
            s.early_episodes
        ),
        (15_000, 40_000, 40_000, 200)
    );
    let q = p.scale(true).unwrap();
    assert!(q.office_episodes < s.office_episodes && q.early_episodes < q.transfer_episodes);
}

/// The protocol's scopes of a planned run, from its key, most specific first.
fn scopes(key: &str) -> Vec<String> {
    let mut parts = key.split('/');
    match (parts.next(), parts.next()) {
        (Some("table1"), _) => vec!["office".into()],
        (Some("baselines"), Some(v)) => vec![format!("variant.{v}"), "office".into()],
        (Some("table2"), _) => vec!["transfer".into()],
        (Some("corridors"), _) => vec!["corridors".into()],
        (Some("corridors-early"), _) => vec!["corridors-early".into(), "corridors".into()],
        (Some("long"), _) => vec!["long".into(), "office".into()],
        _ => panic!("{key}: no experiment"),
    }
}

#[test]
fn every_field_of_every_planned_run_is_an_entry_of_the_protocol_with_its_value() {
    for quick in [false, true] {
        let config = ReproduceConfig {
            quick,
            ..ReproduceConfig::paper()
        };
        let p = config.protocol().unwrap();
        let scale = p.scale(quick).unwrap();
        let plan = config.plan().unwrap();
        assert!(plan.trainings.len() > 100, "every experiment");
        for t in &plan.trainings {
            let scopes = scopes(&t.key);
            let scopes: Vec<&str> = scopes.iter().map(String::as_str).collect();
            let json = serde_json::to_value(&t.config).unwrap();
            for (leaf, value) in leaves(&json) {
                let want = match leaf.as_str() {
                    // The cell's own: its world and episodes are its experiment's entries, its
                    // seed one of the block's, its representation the experiment's.
                    "world" => p.value(&scopes, "world").unwrap().clone(),
                    "episodes" => {
                        let key = format!("{}.episodes", scopes[0].split('.').next().unwrap());
                        let key = if key.starts_with("variant") {
                            "office.episodes".into()
                        } else {
                            key
                        };
                        let q: &[&str] = if quick { &["quick"] } else { &[] };
                        serde_json::json!(p.count(q, &key).unwrap())
                    }
                    "seed" => {
                        assert!(config.seeds.contains(&t.config.seed), "{}", t.key);
                        continue;
                    }
                    "spec.repr.kind" => {
                        assert!(t.key.contains(value.as_str().unwrap()), "{}", t.key);
                        continue;
                    }
                    _ => match p.lookup(&scopes, &leaf) {
                        Some(e) => e.value.clone(),
                        None => panic!("{}: {leaf} has no protocol entry", t.key),
                    },
                };
                assert!(
                    same_value(&value, &want),
                    "{}: {leaf} is {value}, the protocol says {want}",
                    t.key
                );
            }
        }
        // The reproduction's own settings.
        let q: &[&str] = if quick { &["quick"] } else { &[] };
        for (key, v) in [
            ("table2.noise_seeds", scale.table2_noise_seeds),
            ("wander.noise_seeds", scale.wander_noise_seeds),
            ("wander.max_basic_actions", scale.wander_actions as u64),
            ("sweep.seeds", scale.sweep_seeds),
            ("ablation.seeds", scale.ablation_seeds),
            ("long.seeds", scale.long_seeds),
            ("long.episodes", scale.long_episodes),
            ("test_every", scale.test_every),
        ] {
            assert_eq!(p.count(q, key).unwrap(), v, "{key}");
        }
        for e in plan.evals.iter().filter(|e| !e.goal) {
            assert_eq!(e.max_basic_actions, Some(scale.wander_actions), "{}", e.key);
            assert!(e.noise_seed < scale.wander_noise_seeds, "{}", e.key);
        }
        assert!(
            plan.evals
                .iter()
                .filter(|e| e.goal)
                .all(|e| e.noise_seed < scale.table2_noise_seeds)
        );
    }
}

#[test]
fn a_value_changed_in_the_protocol_or_by_set_changes_the_plan() {
    let (_, text) = qnav::studies::reproduce::protocol::BUNDLED[0];
    let edited = text.replacen(
        "key = \"params.alpha\"\nvalue = 0.2",
        "key = \"params.alpha\"\nvalue = 0.3",
        1,
    );
    assert_ne!(edited, text);
    let path = std::path::Path::new("edited.toml");
    let p = Protocol::parse(edited.as_bytes(), "edited.toml", path, &[]).unwrap();
    let paper = Protocol::load("paper", &[]).unwrap();
    assert_ne!(
        p.record.sha256, paper.record.sha256,
        "another protocol, another hash"
    );
    assert_eq!(paper.record.sha256.len(), 64);
    let plan = Planner {
        protocol: p,
        ..planner(1)
    }
    .plan(&Part::ALL)
    .unwrap();
    assert!(plan.trainings.iter().all(|t| t.config.params.alpha == 0.3));
    // --set: one entry replaced, recorded with the protocol.
    let config = ReproduceConfig {
        overrides: vec![
            Override::parse("spec.actions.turn_deg=10").unwrap(),
            Override::parse("quick.office.episodes=200").unwrap(),
            Override::parse("backend=full").unwrap(),
        ],
        ..ReproduceConfig::quick()
    };
    let plan = config.plan().unwrap();
    assert!(
        plan.trainings.iter().all(
            |t| t.config.spec.actions.turn_deg == 10.0 && t.config.backend == BackendKind::Full
        )
    );
    assert_eq!(
        plan.training("table1/coordinates/seed-1000")
            .unwrap()
            .config
            .episodes,
        200
    );
    assert_eq!(config.protocol().unwrap().record.overrides.len(), 3);
}

#[test]
fn n_set_by_a_block_moves_only_the_grlpr_runs_and_world_means_the_training_worlds_count() {
    let plan = |set: &str| {
        ReproduceConfig {
            overrides: vec![Override::parse(set).unwrap()],
            ..ReproduceConfig::paper()
        }
        .plan()
        .unwrap()
    };
    let n = |p: &qnav::studies::reproduce::plan::Plan, key: &str| {
        p.training(key).unwrap().config.spec.repr.grlpr_colors
    };
    let world = plan("spec.repr.grlpr_colors=world");
    let office = qnav::load_world("office").unwrap();
    let corridors = qnav::load_world("corridors").unwrap();
    assert_eq!(
        n(&world, "table1/color-grlpr/seed-1000"),
        qnav::repr::colors_expected(&office)
    );
    assert_eq!(
        n(&world, "corridors/near-grlpr/seed-1000"),
        qnav::repr::colors_expected(&corridors)
    );
    assert_ne!(n(&world, "corridors/color-grlpr/seed-1000"), 25);
    let fourteen = plan("spec.repr.grlpr_colors=14");
    assert_eq!(n(&fourteen, "table1/color-grlpr/seed-1000"), 14);
    // Representations that never read N keep the paper's 25: their runs are the default's cells.
    let paper = ReproduceConfig::paper().plan().unwrap();
    for block in [&world, &fourteen] {
        for t in block
            .trainings
            .iter()
            .filter(|t| t.config.spec.repr.kind.grlpr_patterns().is_none())
        {
            assert_eq!(t.config.spec.repr.grlpr_colors, 25, "{}", t.key);
            assert_eq!(
                paper.training(&t.key).unwrap().config,
                t.config,
                "{}",
                t.key
            );
        }
    }
}

#[test]
fn bad_protocols_are_refused_naming_the_file_the_entry_and_the_field() {
    let (_, text) = qnav::studies::reproduce::protocol::BUNDLED[0];
    let path = std::path::Path::new("bad.toml");
    let parse = |t: &str, o: &[Override]| {
        Protocol::parse(t.as_bytes(), "bad.toml", path, o)
            .unwrap_err()
            .to_string()
    };
    let alpha = "key = \"params.alpha\"\nvalue = 0.2";
    for (edited, said) in [
        (
            text.replacen(alpha, "key = \"params.alhpa\"\nvalue = 0.2", 1),
            "(params.alhpa).key",
        ),
        (
            text.replacen(alpha, "key = \"params.alpha\"\nvalue = \"high\"", 1),
            "params.alpha.value",
        ),
        (
            text.replacen(alpha, "key = \"params.alpha\"\nvalue = 7.0", 1),
            "params.alpha",
        ),
        (
            text.replacen(alpha, "key = \"params.gamma\"\nvalue = 0.2", 1),
            "given twice",
        ),
        (
            text.replacen("quote = \"A step size", "reason = \"A step size", 1),
            "(params.alpha).quote",
        ),
        (
            text.replacen(alpha, "key = \"rewards.goal\"\nvalue = 2.0", 1),
            "rewards.goal",
        ),
        (
            text.replacen(
                "key = \"spec.env.max_repeats\"",
                "key = \"quick.sweep.seeds\"",
                1,
            ),
            "given twice",
        ),
        (
            text.replacen(
                "[[entry]]\nkey = \"params.trace_min\"",
                "[[entry]]\nkey = \"office.params.trace_min\"",
                1,
            ),
            "params.trace_min",
        ),
        ("name = \"x\"\nentry = 3".to_owned(), "bad.toml"),
    ] {
        assert_ne!(edited, text, "{said}");
        let err = parse(&edited, &[]);
        assert!(
            err.contains("bad.toml") && err.contains(said),
            "{said}: {err}"
        );
    }
    let err = parse(text, &[Override::parse("params.alhpa=0.1").unwrap()]);
    assert!(
        err.contains("params.alhpa") && err.contains("no entry"),
        "{err}"
    );
    let err = parse(text, &[Override::parse("sweep.seeds=many").unwrap()]);
    assert!(
        err.contains("sweep.seeds") && err.contains("a whole number"),
        "{err}"
    );
    let err = parse(
        text,
        &[Override::parse("seeds.confirmation=[1, 2]").unwrap()],
    );
    assert!(
        err.contains("seeds.confirmation") && err.contains("cannot change"),
        "{err}"
    );
    // From the command line, before anything is written.
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("bad.toml"),
        text.replacen(alpha, "key = \"params.alhpa\"\nvalue = 0.2", 1),
    )
    .unwrap();
    // A bad file is the file's error (exit 1), a bad flag a usage error (exit 2).
    for (args, said, code) in [
        (vec!["--protocol", "bad.toml"], "bad.toml: entry", 1),
        (vec!["--protocol", "nothing"], "--protocol", 2),
        (vec!["--set", "turn"], "--set", 2),
        // An override out of range is refused before anything runs (as the entry it replaces).
        (vec!["--set", "spec.actions.turn_deg=500"], "turn_deg", 1),
    ] {
        let mut a = vec!["reproduce", "--quick", "--out", "x"];
        a.extend(args);
        let err = fails(dir.path(), &a, code);
        assert!(err.contains(said), "{a:?}: {err}");
    }
    assert!(!dir.path().join("x").exists(), "nothing written");
}

#[test]
fn the_default_runs_the_confirmation_block_and_any_seed_list_plans_by_number() {
    use qnav::studies::reproduce::blocks::{Block, CONFIRMATION};
    let paper = ReproduceConfig::paper();
    assert_eq!(paper.seeds, (1000..1010).collect::<Vec<_>>());
    assert_eq!(paper.block(), Block::Confirmation);
    let quick = ReproduceConfig::quick();
    assert_eq!(
        quick.seeds,
        [1000, 1001],
        "quick: the confirmation block's first two"
    );
    assert_eq!(quick.block(), Block::Confirmation);
    assert_eq!(Block::of(&[0, 9]), Block::Calibration);
    assert_eq!(Block::of(&[9, 10]), Block::Custom);
    assert_eq!(Block::of(&[999, 1000]), Block::Custom);
    let p = Planner {
        seeds: CONFIRMATION.collect(),
        ..planner(1)
    }
    .plan(&Part::ALL)
    .unwrap();
    let t = p.training("table1/color-rlpr/seed-1004").unwrap();
    assert_eq!(t.config.seed, 1004, "a seed names its run");
    assert!(p.training("table1/color-rlpr/seed-0").is_none());
    // The sweep and the ablation take the block's first seeds; the first two are drawn.
    assert!(
        p.training("baselines/coordinates-tile-1m/seed-1002")
            .is_some()
    );
    assert!(
        p.training("baselines/coordinates-tile-1m/seed-1003")
            .is_none()
    );
    let drawn: BTreeSet<_> = (p.evals.iter())
        .filter(|e| e.draw && e.run.starts_with("corridors/color-grlpr/"))
        .map(|e| e.run.as_str())
        .collect();
    assert_eq!(
        drawn.into_iter().collect::<Vec<_>>(),
        [
            "corridors/color-grlpr/seed-1000",
            "corridors/color-grlpr/seed-1001"
        ]
    );
    // A seed given twice would be one run under two names.
    let twice = ReproduceConfig {
        seeds: vec![1000, 1000],
        ..ReproduceConfig::quick()
    };
    let err = twice.validate().unwrap_err().to_string();
    assert!(
        err.contains("reproduce.seeds") && err.contains("twice"),
        "{err}"
    );
}

#[test]
fn a_calibration_directory_must_be_the_calibration_block_with_the_same_settings() {
    use qnav::studies::reproduce::Calibration;
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    ok(d, &quick_fig8(&["--out", "cal"]));
    // The same settings on the confirmation block's first seed: the calibration run beside it.
    let confirm = ReproduceConfig {
        seeds: vec![1000],
        parts: vec![Part::Fig8],
        ..ReproduceConfig::quick()
    };
    let cal = Calibration::load(&d.join("cal"), &confirm).unwrap();
    assert_eq!(cal.results.settings.seeds, [0]);
    assert!(!cal.results.claims.is_empty(), "its verdicts are recorded");
    // Other settings than the seeds are refused, and so is a directory of another block.
    let other = ReproduceConfig {
        overrides: vec![Override::parse("backend=full").unwrap()],
        ..confirm.clone()
    };
    let err = Calibration::load(&d.join("cal"), &other)
        .unwrap_err()
        .to_string();
    assert!(err.contains("other settings"), "{err}");
    // A calibration block may leave experiments out (their claims read "not measured"), never
    // run one this reproduction does not.
    let more = ReproduceConfig {
        parts: vec![Part::Fig8, Part::Long],
        ..confirm.clone()
    };
    assert!(Calibration::load(&d.join("cal"), &more).is_ok());
    let fewer = ReproduceConfig {
        parts: vec![Part::Fig9],
        ..confirm.clone()
    };
    let err = Calibration::load(&d.join("cal"), &fewer)
        .unwrap_err()
        .to_string();
    assert!(err.contains("ran the experiment fig8"), "{err}");
    let err = fails(
        d,
        &quick_fig8(&["--out", "x", "--calibration", "nowhere"]),
        2,
    );
    assert!(
        err.contains("--calibration") && err.contains("results.json"),
        "{err}"
    );
    // A directory whose seeds are not the calibration block's.
    let mut v: serde_json::Value =
        serde_json::from_str(&read(&d.join("cal/results.json"))).unwrap();
    v["settings"]["seeds"] = serde_json::json!([1000]);
    std::fs::create_dir_all(d.join("c9")).unwrap();
    std::fs::write(d.join("c9/results.json"), v.to_string()).unwrap();
    let err = fails(d, &quick_fig8(&["--out", "x", "--calibration", "c9"]), 2);
    assert!(err.contains("calibration block"), "{err}");
    assert!(!d.join("x").exists(), "nothing written");
    // The confirmation block's run with the calibration block's verdicts beside, labelled.
    let args = [
        "reproduce",
        "--quick",
        "--seeds",
        "1000..1001",
        "--only",
        "fig8",
        "--out",
        "conf",
        "--calibration",
        "cal",
    ];
    // A sensitivity variant: the calibration block with one calibrated parameter set otherwise.
    ok(
        d,
        &quick_fig8(&["--set", "spec.actions.turn_deg=10", "--out", "turn10"]),
    );
    let v = Calibration::load_variant(&d.join("turn10"), &confirm).unwrap();
    assert_eq!(v.variant, ["spec.actions.turn_deg=10"]);
    let err = Calibration::load_variant(&d.join("cal"), &confirm)
        .unwrap_err()
        .to_string();
    assert!(err.contains("not a variant"), "{err}");
    let err = Calibration::load(&d.join("turn10"), &confirm)
        .unwrap_err()
        .to_string();
    assert!(err.contains("other settings"), "{err}");
    let mut with_variant = args.to_vec();
    with_variant.extend(["--sensitivity", "turn10"]);
    ok(d, &with_variant);
    let report = read(&d.join("conf/REPORT.md"));
    for part in [
        "Training seeds 1000..1001",
        "confirmation block",
        "Verdicts by block",
        "(calibration block, not evidence: ",
        "`fig8.collision-free`",
        "## Sensitivity of the calibrated parameters",
        "| claim | this run | calibration block | calibration block, spec.actions.turn_deg=10 |",
    ] {
        assert!(report.contains(part), "REPORT.md lacks {part}:\n{report}");
    }
    let row = report
        .lines()
        .find(|l| l.starts_with("| `fig8.collision-free` |") && l.matches('|').count() == 5)
        .unwrap_or_else(|| panic!("no sensitivity row:\n{report}"));
    assert!(!row.contains("not measured"), "{row}");
    // A block outside the report's directory is named as given; one inside it (its two files
    // are all a block needs, as docs/results/reproduce/blocks keeps them) relative to the report,
    // so that the two can be moved together.
    assert!(report.contains("reproduction in `cal`"), "{report}");
    let inside = d.join("conf/blocks/turn10");
    std::fs::create_dir_all(&inside).unwrap();
    for f in ["results.json", "reproduce.json"] {
        std::fs::copy(d.join("turn10").join(f), inside.join(f)).unwrap();
    }
    let mut with_inside = args.to_vec();
    with_inside.extend(["--sensitivity", "conf/blocks/turn10"]);
    ok(d, &with_inside);
    let report = read(&d.join("conf/REPORT.md"));
    assert!(
        report.contains("- `spec.actions.turn_deg=10`: `blocks/turn10`"),
        "{report}"
    );
}

#[test]
fn t_quantiles_match_the_table_and_the_verdict_rule_is_three_valued() {
    use qnav::stats::{Side, Verdict, t_interval, t_quantile, welch};
    // Student's t at 97.5 %, from the standard table (NIST/SEMATECH e-Handbook of Statistical
    // Methods, 1.3.6.7.2): df 1, 4, 9, 25, 30.
    for (df, t) in [
        (1.0, 12.706),
        (4.0, 2.776),
        (9.0, 2.262),
        (25.0, 2.060),
        (30.0, 2.042),
    ] {
        assert!(
            (t_quantile(0.975, df) - t).abs() < 5e-4,
            "df {df}: {}",
            t_quantile(0.975, df)
        );
    }
    assert!(
        (t_quantile(0.975, 1e9) - 1.960).abs() < 5e-4,
        "the normal limit"
    );
    assert!(t_quantile(0.5, 3.0).abs() < 1e-9);
    // 1, 2, 3: mean 2, s = 1, t(2) = 4.3027: 2 +- 4.3027 / sqrt(3) (worked by hand).
    let i = t_interval(&[1.0, 2.0, 3.0]).unwrap();
    assert!((i.hi - 2.0 - 4.302_653 / 3f64.sqrt()).abs() < 1e-5, "{i:?}");
    assert!(t_interval(&[5.0]).is_none(), "one seed has no interval");
    // Welch's test, example 1 of its Wikipedia article (15 and 15 samples): t = -2.46 and
    // Welch-Satterthwaite df = 24.99; the difference of means is -2.1667.
    let a = [
        27.5, 21.0, 19.0, 23.6, 17.0, 17.9, 16.9, 20.1, 21.9, 22.6, 23.1, 19.6, 19.0, 21.7, 21.4,
    ];
    let b = [
        27.1, 22.0, 20.8, 23.4, 23.4, 23.5, 25.8, 22.0, 24.8, 20.2, 21.9, 22.1, 22.9, 20.5, 24.4,
    ];
    let w = welch(&a, &b, 1.0).unwrap();
    assert!(
        (w.estimate + 2.166_667).abs() < 1e-5 && (w.df - 24.99).abs() < 0.01,
        "{w:?}"
    );
    let se = (w.hi - w.lo) / 2.0 / t_quantile(0.975, w.df);
    assert!(
        (w.estimate / se + 2.46).abs() < 0.005,
        "t = {}",
        w.estimate / se
    );
    // p = 0.021 < 0.05: the interval excludes 0, so "A < B" holds and "A > B" fails.
    assert_eq!(w.against(0.0, Side::Below), Verdict::Holds);
    assert_eq!(w.against(0.0, Side::Above), Verdict::Fails);
    // With k: mean(a) - 0.9 mean(b) = 20.82 - 0.9 * 22.9867 = 0.132 (by hand), straddling 0.
    let k = welch(&a, &b, 0.9).unwrap();
    assert!((k.estimate - 0.132).abs() < 1e-5, "{k:?}");
    assert_eq!(k.against(0.0, Side::Below), Verdict::Inconclusive);
    // Equivalence: inside the margin holds, wholly outside fails, across its edge decides nothing.
    assert_eq!(w.within(-4.0, 4.0), Verdict::Holds);
    assert_eq!(w.within(-0.3, 0.3), Verdict::Fails);
    assert_eq!(w.within(-2.5, 2.5), Verdict::Inconclusive);
    // Constant samples: the difference is known exactly.
    let z = welch(&[0.0, 0.0], &[0.0, 0.0, 0.0], 1.0).unwrap();
    assert_eq!((z.lo, z.hi), (0.0, 0.0));
    assert_eq!(z.against(0.05, Side::Below), Verdict::Holds);
    assert_eq!(
        Verdict::all([Verdict::Holds, Verdict::Inconclusive]),
        Verdict::Inconclusive
    );
    assert_eq!(
        Verdict::all([Verdict::Inconclusive, Verdict::Fails]),
        Verdict::Fails
    );
}

#[test]
fn every_policy_draws_evaluation_noise_of_its_own() {
    use qnav::rng::evaluation_seed;
    let run = "table2/color-rlpr/seed-1000";
    let s = evaluation_seed(run, "best-policy.qnav", "office-transfer", 0);
    assert_eq!(
        s,
        evaluation_seed(run, "best-policy.qnav", "office-transfer", 0),
        "a pure function"
    );
    let others = [
        evaluation_seed(run, "policy.qnav", "office-transfer", 0),
        evaluation_seed(run, "best-policy.qnav", "office-transfer-squeezed", 0),
        evaluation_seed(run, "best-policy.qnav", "office-transfer", 1),
        evaluation_seed(
            "table2/color-grlpr/seed-1000",
            "best-policy.qnav",
            "office-transfer",
            0,
        ),
        evaluation_seed(
            "table2/color-rlpr/seed-1001",
            "best-policy.qnav",
            "office-transfer",
            0,
        ),
    ];
    let mut all: BTreeSet<u64> = others.into_iter().collect();
    all.insert(s);
    assert_eq!(
        all.len(),
        6,
        "no two policies, worlds or noise seeds share a stream"
    );
    // Not a training run's seed: training streams are seeded by the seed's small number.
    assert!(all.iter().all(|s| *s > 1 << 20), "{all:?}");
}

#[test]
fn table2_evaluates_every_policy_in_every_world_of_the_angle_family() {
    let plan = planner(2).plan(&[Part::Table2]).unwrap();
    let angles = [90, 85, 80, 75, 70, 65, 60];
    // 2 representations x 2 seeds x 2 policies x (4 worlds + 7 angles) x 5 noise seeds.
    assert_eq!(plan.evals.len(), 2 * 2 * 2 * 11 * 5);
    assert_eq!(plan.trainings.len(), 4, "no training added");
    for run in ["table2/color-rlpr/seed-0", "table2/color-grlpr/seed-1"] {
        for which in ["best", "last"] {
            for a in angles {
                for noise in 0..5 {
                    let key = format!("{run}/office-transfer-angle-{a}-{which}-noise{noise}");
                    let e = plan
                        .evals
                        .iter()
                        .find(|e| e.key == key)
                        .unwrap_or_else(|| panic!("{key} is not planned"));
                    assert_eq!(e.world, format!("office-transfer-angle-{a}"));
                    assert!(e.landmarks && e.goal && e.noise_seed == noise && e.run == run);
                    // Drawn: the first seed's best policy at the judging angle only.
                    assert_eq!(
                        e.draw,
                        run.ends_with("seed-0") && which == "best" && a == 75 && noise == 0,
                        "{key}"
                    );
                }
            }
        }
    }
    // Canonical order: a policy's existing Table 2 worlds, then the family in the protocol's order.
    let worlds: Vec<&str> = (plan.evals.iter())
        .filter(|e| {
            e.run == "table2/color-rlpr/seed-0" && e.which == Which::Best && e.noise_seed == 0
        })
        .map(|e| e.world.as_str())
        .collect();
    assert_eq!(worlds[..4], qnav::studies::reproduce::plan::TABLE2_WORLDS);
    assert_eq!(worlds[4], "office-transfer-angle-90");
    assert_eq!(worlds[10], "office-transfer-angle-60");
    // A judging angle outside the family, or a bad angle in it, is refused naming the entry.
    for (set, field) in [
        ("verdict.table2_angle_deg=72", "verdict.table2_angle_deg"),
        ("table2.angles_deg=[90.0, 120.0]", "table2.angles_deg"),
        ("table2.angles_deg=[75.0, 75.0]", "table2.angles_deg"),
    ] {
        let protocol = Protocol::load("paper", &[Override::parse(set).unwrap()]).unwrap();
        let p = Planner {
            seeds: vec![0, 1],
            scale: protocol.scale(false).unwrap(),
            protocol,
        };
        let e = p.plan(&[Part::Table2]).unwrap_err().to_string();
        assert!(e.contains(field), "{set}: {e}");
    }
}

#[test]
fn table2_claims_are_judged_at_the_squeezed_world_and_the_pre_registered_angle() {
    use qnav::stats::Verdict::{Fails, Holds, Inconclusive};
    use qnav::studies::reproduce::claims::{Bars, Table2Shares, table2_judged};
    use qnav::studies::reproduce::curve::SeedShares;
    let bars = Bars::of(&Protocol::load("paper", &[]).unwrap()).unwrap();
    let shares = |success: &[f64], colliding: &[f64]| {
        SeedShares::from_seeds(success.to_vec(), colliding.to_vec())
    };
    let judge = |rl: [&SeedShares; 2], gr: [&SeedShares; 2]| {
        let c = table2_judged(
            &Table2Shares {
                squeezed: "office-transfer-squeezed",
                angle_deg: 75.0,
                rlpr: rl,
                grlpr: gr,
            },
            &bars,
        );
        let ids: Vec<&str> = c.iter().map(|c| c.id.as_str()).collect();
        assert_eq!(
            ids,
            [
                "table2.both-succeed",
                "table2.rlpr-collides-up-to-12-percent",
                "table2.grlpr-hardly-crashes"
            ]
        );
        assert!(
            c[0].text
                .contains("at 75 degrees (`office-transfer-angle-75`)"),
            "{}",
            c[0].text
        );
        c.iter().map(|c| c.verdict).collect::<Vec<_>>()
    };
    // Five seeds each. RLPR: 0.90-0.94 succeed, 0.04-0.08 collide; GRLPR: 0.97-1.0, 0-0.01.
    let rl = shares(
        &[0.90, 0.92, 0.94, 0.91, 0.93],
        &[0.06, 0.04, 0.08, 0.05, 0.07],
    );
    let gr = shares(&[0.97, 1.0, 0.99, 0.98, 1.0], &[0.01, 0.0, 0.0, 0.01, 0.0]);
    assert_eq!(judge([&rl, &rl], [&gr, &gr]), [Holds, Holds, Holds]);
    // RLPR fails at 75 degrees alone: below 0.8 every seed, colliding 0.3; GRLPR's collisions
    // are still low, and it succeeds more.
    let bad = shares(
        &[0.5, 0.55, 0.6, 0.52, 0.58],
        &[0.3, 0.28, 0.32, 0.31, 0.29],
    );
    assert_eq!(judge([&rl, &bad], [&gr, &gr]), [Fails, Fails, Holds]);
    // ... but not in the squeezed world alone: the angle decides GRLPR's line, not the squeezed
    // world.
    assert_eq!(judge([&bad, &rl], [&gr, &gr]), [Fails, Fails, Holds]);
    // Seeds that straddle the bars: inconclusive.
    let wide = shares(&[0.5, 1.0, 0.7, 1.0, 0.95], &[0.3, 0.0, 0.01, 0.0, 0.1]);
    assert_eq!(
        judge([&rl, &rl], [&gr, &wide]),
        [Inconclusive, Holds, Inconclusive]
    );
    // GRLPR colliding above 0.02 at 75 degrees every seed: its line fails.
    let crashes = shares(
        &[0.97, 0.96, 0.98, 0.97, 0.96],
        &[0.03, 0.04, 0.03, 0.04, 0.03],
    );
    assert_eq!(judge([&rl, &rl], [&gr, &crashes]), [Holds, Holds, Fails]);
    // One seed: no interval, nothing decided.
    let one = shares(&[1.0], &[0.0]);
    assert_eq!(
        judge([&one, &one], [&one, &one]),
        [Inconclusive, Inconclusive, Inconclusive]
    );
}

#[test]
fn a_quick_table2_writes_the_angle_curve_its_figure_and_the_claims_at_the_judging_angle() {
    let dir = tempfile::tempdir().unwrap();
    // One seed, one noise seed, short runs: every cell of the family through the same code.
    let args = [
        "reproduce",
        "--quick",
        "--seeds",
        "1",
        "--only",
        "table2",
        "--set",
        "quick.table2.noise_seeds=1",
        "--set",
        "spec.env.max_basic_actions=200",
        "--out",
        "t2",
    ];
    ok(dir.path(), &args);
    let r = dir.path().join("t2");
    for f in ["figures/table2-angles.svg", "figures/table2-angles.png"] {
        assert!(r.join(f).is_file(), "{f}");
    }
    let svg = read(&r.join("figures/table2-angles.svg"));
    assert!(svg.contains("paper, angle not given") && svg.contains(">squeezed</text>"));
    let v: serde_json::Value = serde_json::from_str(&read(&r.join("results.json"))).unwrap();
    let curve = &v["table2_angles"];
    assert_eq!(curve["judged_deg"], 75.0);
    assert_eq!(curve["paper_runs"], 50);
    assert_eq!(curve["worlds"].as_array().unwrap().len(), 7);
    assert_eq!(curve["worlds"][6]["world"], "office-transfer-angle-60");
    let narrow = curve["worlds"][6]["narrowest_corridor_m"].as_f64().unwrap();
    assert!((narrow - 60f64.to_radians().sin()).abs() < 1e-9, "{narrow}");
    assert_eq!(
        curve["rows"].as_array().unwrap().len(),
        4,
        "2 representations x 2 policies"
    );
    let point = &curve["rows"][0]["points"][3];
    assert_eq!(point["angle_deg"], 75.0);
    assert_eq!(
        point["seeds"]["success_per_seed"].as_array().unwrap().len(),
        1
    );
    assert_eq!(point["pooled"]["success"]["n"], 18);
    let ids: Vec<&str> = (v["claims"].as_array().unwrap().iter())
        .filter_map(|c| c["id"].as_str())
        .collect();
    assert_eq!(
        ids,
        [
            "table2.both-succeed",
            "table2.rlpr-collides-up-to-12-percent",
            "table2.grlpr-hardly-crashes"
        ]
    );
    let report = read(&r.join("REPORT.md"));
    for part in [
        "### Over the junction angle",
        "figures/table2-angles.svg",
        "judged at **75 degrees**",
        "before any run of the family",
        "| 75 (judged) | 0.900 m |",
        "| 60 | 0.866 m |",
        "\"both succeed in the modified worlds\"",
        "at 75 degrees (`office-transfer-angle-75`)",
        "descriptive rows",
    ] {
        assert!(report.contains(part), "REPORT.md lacks {part}:\n{report}");
    }
    assert!(
        r.join("figures/table2_color-rlpr_seed-0_office-transfer-angle-75-best-noise0.png")
            .is_file()
    );
}
