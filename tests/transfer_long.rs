//! The paper's Sec. 5.2 results, as long checks: run with
//! `cargo test --release --test main transfer_long:: -- --ignored --nocapture` (about 20 minutes on two
//! cores). Each trains 40,000 episodes with the defaults of `qnav train` (three seeds in parallel)
//! and evaluates greedily, as the README's results section does.

use crate::common;

use std::path::Path;

/// Trains `repr` in `world` for `episodes` episodes with seeds 0..3 into `out/seed-K`, plus `extra`.
fn train_seeds(world: &str, repr: &str, episodes: u64, out: &Path, extra: &[&str]) {
    let (out_s, episodes) = (out.to_string_lossy(), episodes.to_string());
    let mut args = common::train_in(world, repr, &out_s, &episodes, &["--seeds", "0..3"]);
    args.extend_from_slice(extra);
    println!("{}", common::ok(Path::new("."), &args));
}

/// (successes, collisions) of the greedy runs of `policy` in `world` under noise seed `noise`.
fn eval_once(policy: &Path, world: &str, noise: u64, extra: &[&str]) -> (u64, u64) {
    let (policy, noise) = (policy.to_string_lossy(), noise.to_string());
    let mut args = vec![
        "eval", "--policy", &policy, "--world", world, "--seed", &noise, "--json",
    ];
    args.extend_from_slice(extra);
    let v: serde_json::Value = serde_json::from_str(&common::ok(Path::new("."), &args)).unwrap();
    (
        v["successes"].as_u64().unwrap(),
        v["collisions"].as_u64().unwrap(),
    )
}

/// (successes, collisions) summed over noise seeds 0..noise.
fn eval(policy: &Path, world: &str, noise: u64, extra: &[&str]) -> (u64, u64) {
    (0..noise)
        .map(|n| eval_once(policy, world, n, extra))
        .fold((0, 0), |(s, c), (a, b)| (s + a, c + b))
}

/// Table 2: trained in `office-transfer`, the best test's policy (as the paper's Sec. 5.2 runs)
/// greedy in the modified worlds, 3 training seeds x 5 noise seeds x 18 starts = 270 runs per
/// cell. The paper: RLPR 94 % / 88 %, GRLPR 100 % / 98 %. Measured with the defaults: RLPR 99.6 %,
/// 94.4 %, 69.6 % (squeezed, 76-80 degrees, 63-71 degrees), GRLPR 100 %, 100 %, 99.6 %.
#[test]
#[ignore = "long: 6 runs of 40,000 episodes (about 8 minutes on two cores)"]
fn table2_policies_transfer_to_other_dimensions_and_angles() {
    let dir = tempfile::tempdir().unwrap();
    let mut rates = Vec::new();
    for repr in ["color-rlpr", "color-grlpr"] {
        let out = dir.path().join(repr);
        train_seeds("office-transfer", repr, 40_000, &out, &[]);
        for world in [
            "office-transfer-squeezed",
            "office-transfer-skewed-mild",
            "office-transfer-skewed",
        ] {
            let mut successes = 0;
            for seed in 0..3 {
                let policy = out.join(format!("seed-{seed}/best-policy.qnav"));
                successes += eval(&policy, world, 5, &[]).0;
            }
            let rate = successes as f64 / 270.0;
            println!("{repr} in {world}: {successes}/270 = {:.1} %", 100.0 * rate);
            rates.push(((repr, world), rate));
        }
    }
    let rate = |r: &str, w: &str| {
        rates
            .iter()
            .find(|((a, b), _)| *a == r && *b == w)
            .map(|(_, x)| *x)
            .unwrap()
    };
    // GRLPR at or above the paper everywhere.
    for w in [
        "office-transfer-squeezed",
        "office-transfer-skewed-mild",
        "office-transfer-skewed",
    ] {
        assert!(rate("color-grlpr", w) >= 0.98, "GRLPR in {w}: {rates:?}");
    }
    // RLPR: at the paper's figure where the goal is the training goal's image and the angles are
    // mild; below it at 63-71 degree junctions, where a quarter of its decisions meet
    // observations it never saw (with 10-degree turns it reached 60 % there).
    assert!(
        rate("color-rlpr", "office-transfer-squeezed") >= 0.94,
        "{rates:?}"
    );
    assert!(
        rate("color-rlpr", "office-transfer-skewed-mild") >= 0.88,
        "{rates:?}"
    );
    assert!(
        rate("color-rlpr", "office-transfer-skewed") >= 0.65,
        "{rates:?}"
    );
}

/// Fig. 8/9: GRLPR trained in `corridors`, its best test's policy run with landmarks off and no
/// goal from 20 starts in `corridors` and in the never-seen `unknown`, over 3 noise seeds. The
/// paper shows one training run without collisions, and collisions from 2 of 20 starts after only
/// 200 episodes. Measured over seeds 0-2 with the defaults (turns of 20 degrees): 0 of 180 runs
/// collide in `corridors` and 3 in `unknown`, every evaluation (training seed x noise seed) from
/// at most 1 of 20 starts; after 200 episodes (the last test's policy) 23 of 180 in `corridors`.
/// With turns of 10 degrees (0.05 d forward, as before) 5 and 11 of 180 collided, 4 of the 18
/// evaluations from 2-4 starts. With qnav's GRLPR as it was before that (uniform offsets, forward
/// winning ties, N = 25, turns of 10 degrees with 0.1 d forward) every run collided.
#[test]
#[ignore = "long: 6 runs of 40,000 episodes and 3 of 200 (about 13 minutes on two cores)"]
fn fig8_fig9_landmark_free_runs_follow_the_walls() {
    let dir = tempfile::tempdir().unwrap();
    let before_actions = dir.path().join("before-actions.toml");
    std::fs::write(&before_actions, "turn_deg = 10.0\nturn_forward_d = 0.1\n").unwrap();
    let before_actions = before_actions.to_string_lossy().into_owned();
    let off = ["--landmarks", "off", "--no-goal", "--max-actions", "1500"];
    let mut collided = Vec::new();
    let before = vec![
        "--grlpr-offsets",
        "uniform",
        "--ties",
        "lowest",
        "--grlpr-colors",
        "25",
        "--actions",
        &before_actions,
    ];
    // (name, episodes, the policy evaluated, training options)
    let runs = [
        ("now", 40_000, "best-policy.qnav", vec![]),
        ("early", 200, "policy.qnav", vec![]),
        ("before", 40_000, "best-policy.qnav", before),
    ];
    for (name, episodes, file, extra) in runs {
        let out = dir.path().join(name);
        train_seeds("corridors", "color-grlpr", episodes, &out, &extra);
        for world in ["corridors", "unknown"] {
            for seed in 0..3 {
                let policy = out.join(format!("seed-{seed}/{file}"));
                let per_noise: Vec<u64> = (0..3)
                    .map(|n| eval_once(&policy, world, n, &off).1)
                    .collect();
                println!("{name} seed {seed} in {world}: {per_noise:?} of 20 collide");
                collided.push(((name, world, seed), per_noise));
            }
        }
    }
    // Collisions of each noise seed's 20 runs, over the training seeds of `name` in `world`.
    let cells = |name: &'static str, world: &'static str| {
        collided
            .iter()
            .filter(move |((n, w, _), _)| *n == name && *w == world)
            .flat_map(|(_, c)| c.iter().copied())
    };
    let total = |name, world| cells(name, world).sum::<u64>();
    // The bar of the issue: at most 1 of 20 starts collides in every evaluation.
    for world in ["corridors", "unknown"] {
        let unsafe_cells = cells("now", world).filter(|c| *c > 1).count();
        assert_eq!(unsafe_cells, 0, "{world}: {collided:?}");
        assert!(total("before", world) >= 170, "{collided:?}");
    }
    assert!(total("now", "corridors") <= 4, "{collided:?}");
    assert!(total("now", "unknown") <= 8, "{collided:?}");
    // The paper's 2 of 20 after 200 episodes, within 2 starts: at most 4 of 20 on average.
    assert!(total("early", "corridors") <= 36, "{collided:?}");
}
