//! The paper's Sec. 5.1 results, as long checks: run with
//! `cargo test --release --test main learning_long:: -- --ignored --nocapture` (about 2 minutes on two
//! cores). Each trains in the office world with the defaults of `qnav train`.

use crate::common;

use std::path::Path;

fn train(repr: &str, episodes: u64, seed: u64, out: &Path) -> (serde_json::Value, Vec<(u64, u64)>) {
    let (eps, seed, out_s) = (
        episodes.to_string(),
        seed.to_string(),
        out.to_string_lossy(),
    );
    let stdout = common::ok(
        Path::new("."),
        &[
            "train",
            "--quiet",
            "--world",
            "office",
            "--repr",
            repr,
            "--episodes",
            &eps,
            "--seed",
            &seed,
            "--out",
            &out_s,
        ],
    );
    println!("{stdout}");
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let curve = std::fs::read_to_string(out.join("curve.csv")).unwrap();
    let points = curve
        .lines()
        .skip(1)
        .map(|l| {
            let f: Vec<u64> = l.split(',').take(4).map(|x| x.parse().unwrap()).collect();
            (f[0], f[3])
        })
        .collect();
    (s, points)
}

#[test]
#[ignore = "long: 15,000 episodes of color-RLPR and color-GRLPR in the office"]
fn color_rlpr_reaches_and_keeps_20_of_20_and_grlpr_is_earlier_and_safer() {
    let dir = tempfile::tempdir().unwrap();
    let (rlpr, rlpr_curve) = train("color-rlpr", 15_000, 0, &dir.path().join("rlpr"));
    let (grlpr, grlpr_curve) = train("color-grlpr", 15_000, 0, &dir.path().join("grlpr"));
    let first = |c: &[(u64, u64)]| c.iter().find(|p| p.1 == 20).map(|p| p.0);
    let r_first = first(&rlpr_curve).expect("color-RLPR never reached 20/20");
    assert!(r_first <= 15_000);
    // Kept: at least 18/20 in every test of the last 2,000 episodes.
    assert!(
        rlpr_curve
            .iter()
            .filter(|p| p.0 > 13_000)
            .all(|p| p.1 >= 18),
        "{rlpr_curve:?}"
    );
    let g_first = first(&grlpr_curve).expect("color-GRLPR never reached 20/20");
    assert!(
        g_first <= r_first,
        "GRLPR first 20/20 at {g_first}, RLPR at {r_first}"
    );
    assert!(
        grlpr["train_collisions"].as_u64() < rlpr["train_collisions"].as_u64(),
        "GRLPR collided more in training: {} vs {}",
        grlpr["train_collisions"],
        rlpr["train_collisions"]
    );
    assert!(
        grlpr["test_collisions"].as_u64() < rlpr["test_collisions"].as_u64(),
        "GRLPR collided more in tests: {} vs {}",
        grlpr["test_collisions"],
        rlpr["test_collisions"]
    );
}
