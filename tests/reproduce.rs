//! `qnav reproduce`: its plan is a pure function of its settings, its statistics are right, and a
//! quick reproduction runs end to end, resumes to the same results and refuses bad input.

use crate::common::{fails, ok, quick_fig8};
use qnav::sim::BackendKind;
use qnav::stats::{mean_ci, wilson};
use qnav::studies::reproduce::plan::{Planner, Which};
use qnav::studies::reproduce::{Part, ReproduceConfig, Scale};
use std::collections::BTreeSet;

fn planner(seeds: u64) -> Planner {
    Planner {
        seeds,
        scale: Scale::paper(),
        backend: BackendKind::Planar,
        segments: qnav::SegmentSource::Lidar,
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
    let args = |out: &'static str| quick_fig8(&["--out", out]);
    let out = ok(dir.path(), &args("r"));
    assert!(out.contains("REPORT.md"), "{out}");
    let r = dir.path().join("r");
    let results = read(&r.join("results.json"));
    let v: serde_json::Value = serde_json::from_str(&results).unwrap();
    assert_eq!(v["settings"]["seeds"], 1);
    assert_eq!(v["fig8"]["trained"]["runs_per_cell"], 20);
    assert!(
        v["table1"].is_null() && v["ablation"].is_null(),
        "only what was asked for"
    );
    let report = read(&r.join("REPORT.md"));
    for part in ["Fig. 8", "qnav's choices", "Quick mode"] {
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

    // Other settings on the same directory are refused, naming the flag.
    let err = fails(
        dir.path(),
        &["reproduce", "--seeds", "1", "--only", "fig8", "--out", "r"],
        2,
    );
    assert!(
        err.contains("--out") && err.contains("other settings"),
        "{err}"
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
    let c = ReproduceConfig {
        seeds: 10,
        parts: Part::ALL.to_vec(),
        quick: false,
        backend: BackendKind::Planar,
        segments: qnav::SegmentSource::Lidar,
    };
    let s = c.scale();
    assert_eq!(
        (s.office_episodes, s.transfer_episodes, s.early_episodes),
        (15_000, 40_000, 200)
    );
    let q = ReproduceConfig { quick: true, ..c }.scale();
    assert!(q.office_episodes < s.office_episodes && q.early_episodes < q.transfer_episodes);
}
