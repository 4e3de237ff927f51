//! Watkins Q(lambda) on known answers: a chain MDP's optimal values, the trace cut after an
//! exploratory action, bootstrapping on truncation but not on termination, and the tile-coded
//! step size; then a quick end-to-end check that the robot learns a tiny world.

use crate::common;

use qnav::learn::{Features, QLambda, QLambdaParams, ValueFunction};
use qnav::repr::{Encoded, ObsKey};

fn key(s: u32) -> Encoded {
    Encoded::Key(ObsKey(vec![s]))
}

/// A deterministic chain 0 - 1 - 2 - 3 - 4 -> goal. Action 0 moves right (from 4 it reaches the
/// goal: reward 1, terminal), action 1 moves left (0 stays), action 2 stays. With discount g the
/// optimal values are Q*(s, right) = g^(4 - s), Q*(s, stay) = g Q*(s, right),
/// Q*(s, left) = g Q*(max(s - 1, 0), right).
#[test]
fn chain_mdp_converges_to_the_optimal_values() {
    let params = QLambdaParams {
        alpha: 0.5,
        gamma: 0.9,
        lambda: 0.8,
        epsilon: 0.3,
        trace_min: 1e-6,
        ..QLambdaParams::default()
    };
    let g = params.gamma;
    let mut v = ValueFunction::tabular(3);
    let mut ql = QLambda::new(params);
    let mut rng = qnav::rng::stream(1, qnav::rng::Stream::Policy);
    for _ in 0..3000 {
        ql.begin_episode();
        let mut s = 0u32;
        let mut f = v.features(&key(s));
        let (mut a, _) = ql.choose(&v, &f, &mut rng);
        for _ in 0..100 {
            let (next, reward, terminal) = match a {
                0 if s == 4 => (s, 1.0, true),
                0 => (s + 1, 0.0, false),
                1 => (s.saturating_sub(1), 0.0, false),
                _ => (s, 0.0, false),
            };
            let nf = v.features(&key(next));
            ql.update(&mut v, &f, a, reward, (!terminal).then_some(&nf));
            if terminal {
                break;
            }
            let (na, greedy) = ql.choose(&v, &nf, &mut rng);
            ql.after_choice(greedy);
            (s, f, a) = (next, nf, na);
        }
    }
    for s in 0..5u32 {
        let f = v.features_readonly(&key(s));
        let right = g.powi(4 - s as i32);
        let want = [right, g * g.powi(4 - s.saturating_sub(1) as i32), g * right];
        for (a, w) in want.iter().enumerate() {
            let q = v.q(&f, a);
            assert!(
                (q - w).abs() < 1e-3,
                "Q({s}, {a}) = {q:.5}, expected {w:.5}"
            );
        }
    }
}

fn one_step(next: Option<f64>) -> (f64, f64) {
    // Q(S, A) = 0.5 before; reward 0.2; Q(S', .) max = next.
    let mut v = ValueFunction::tabular(3);
    let s = v.features(&key(1));
    let n = v.features(&key(2));
    let mut ql = QLambda::new(QLambdaParams {
        alpha: 0.5,
        gamma: 0.9,
        ..QLambdaParams::default()
    });
    // A terminal update with reward 1 at alpha 0.5 sets Q(S, 0) from 0 to 0.5.
    ql.update(&mut v, &s, 0, 1.0, None);
    ql.begin_episode();
    if let Some(q) = next {
        // Q(S', 1) = q: one terminal update with reward 2q from 0 moves it to q.
        ql.update(&mut v, &n, 1, 2.0 * q, None);
        ql.begin_episode();
    }
    let before = v.q(&s, 0);
    ql.update(&mut v, &s, 0, 0.2, next.map(|_| &n));
    (before, v.q(&s, 0))
}

#[test]
fn termination_does_not_bootstrap_and_truncation_does() {
    // Terminal: Q <- 0.5 + 0.5 (0.2 - 0.5) = 0.35.
    let (before, after) = one_step(None);
    assert!((before - 0.5).abs() < 1e-12);
    assert!((after - 0.35).abs() < 1e-12, "terminal: {after}");
    // Truncated (S' passed): Q <- 0.5 + 0.5 (0.2 + 0.9 * 0.8 - 0.5) = 0.71.
    let (_, after) = one_step(Some(0.8));
    assert!((after - 0.71).abs() < 1e-12, "truncated: {after}");
}

#[test]
fn traces_decay_after_greedy_actions_and_are_cut_after_exploration() {
    let mut v = ValueFunction::tabular(3);
    let f: Vec<Features> = (0..3).map(|s| v.features(&key(s))).collect();
    let params = QLambdaParams {
        alpha: 0.1,
        gamma: 0.9,
        lambda: 0.5,
        ..QLambdaParams::default()
    };
    let mut ql = QLambda::new(params);
    ql.update(&mut v, &f[0], 0, 0.0, Some(&f[1]));
    ql.after_choice(true);
    ql.update(&mut v, &f[1], 0, 0.0, Some(&f[2]));
    assert_eq!(
        ql.active_traces(),
        2,
        "greedy: the first trace decayed to 0.45 and stays"
    );
    // A reward now reaches (S0, A0) through its trace 0.45: 0.1 * 1 * 0.45.
    ql.after_choice(true);
    ql.update(&mut v, &f[2], 0, 1.0, None);
    let q0 = v.q(&f[0], 0);
    assert!((q0 - 0.1 * 0.45 * 0.45).abs() < 1e-12, "Q(S0) = {q0}");
    ql.after_choice(false);
    assert_eq!(
        ql.active_traces(),
        0,
        "an exploratory action cuts every trace"
    );
}

#[test]
fn tile_coded_updates_move_q_by_alpha_delta() {
    let mut v = ValueFunction::tile_coded(3, 1024, 8);
    let f = v.features(&Encoded::Tiles((0..8).map(|i| i * 17).collect()));
    assert_eq!(f.0.len(), 8);
    let mut ql = QLambda::new(QLambdaParams {
        alpha: 0.2,
        ..QLambdaParams::default()
    });
    ql.update(&mut v, &f, 2, 1.0, None);
    assert!(
        (v.q(&f, 2) - 0.2).abs() < 1e-12,
        "alpha / n per tile, n tiles: Q moves by alpha delta"
    );
    assert_eq!(v.q(&f, 0), 0.0);
}

/// The action values the learner reads without allocating are those of `q_all`, with few
/// actions (on the stack) and with more than the stack holds; and an encoding copied over one of
/// another kind equals what it copied.
#[test]
fn action_values_and_encoding_copies_agree_with_their_allocating_forms() {
    for actions in [1, 3, 8, 9, 20] {
        let mut v = ValueFunction::tabular(actions);
        let f = v.features(&key(4));
        for a in 0..actions {
            v.add(v.weight_index(f.0[0], a), 0.5 * a as f64 - 1.0);
        }
        let small = v.q_values(&f);
        assert_eq!(&small[..], &v.q_all(&f)[..], "{actions} actions");
        assert_eq!(
            matches!(small, qnav::learn::value::QValues::Stack(..)),
            actions <= qnav::learn::value::QValues::STACK
        );
    }
    let tiles = Encoded::Tiles(vec![3, 5, 8]);
    let mut e = key(1);
    for other in [key(2), tiles.clone(), tiles.clone(), key(7), key(7)] {
        e.copy_from(&other);
        assert_eq!(e, other);
    }
}

#[test]
fn value_functions_round_trip_through_json() {
    let mut v = ValueFunction::tabular(3);
    let f = v.features(&key(7));
    v.add(v.weight_index(f.0[0], 1), 0.25);
    let back: ValueFunction = serde_json::from_str(&serde_json::to_string(&v).unwrap()).unwrap();
    assert_eq!(v, back);
    let mut t = ValueFunction::tile_coded(3, 64, 4);
    let f = t.features(&Encoded::Tiles(vec![u64::MAX, 3, 1 << 40, 9]));
    t.add(t.weight_index(f.0[2], 1), -0.5);
    let back: ValueFunction = serde_json::from_str(&serde_json::to_string(&t).unwrap()).unwrap();
    assert_eq!(t, back);
    assert_eq!(
        back.q(&f, 1),
        -0.5,
        "64-bit tile names survive JSON exactly"
    );
    let bad = r#"{"kind":"tabular","actions":3,"keys":[[1]],"q":[[0.0,0.0]]}"#;
    assert!(serde_json::from_str::<ValueFunction>(bad).is_err());
}

/// A tile that was never trained has no weight, however many others were: its values are exactly
/// 0 (a hashed table would lend it another tile's). The index refuses tiles beyond its capacity and
/// says so; a policy file with the old hashed table is refused by name.
#[test]
fn untrained_tiles_are_exactly_zero_and_capacity_is_enforced() {
    let mut v = ValueFunction::tile_coded(3, 1000, 1);
    for t in 0..1000u64 {
        let f = v.features(&Encoded::Tiles(vec![t.wrapping_mul(0x9e37_79b9_7f4a_7c15)]));
        v.add(v.weight_index(f.0[0], 0), 1.0);
    }
    assert_eq!(v.states(), 1000);
    assert!(!v.overflowed());
    let unseen = Encoded::Tiles(vec![12345]);
    assert!(v.features_readonly(&unseen).0.is_empty());
    assert_eq!(v.q_all(&v.features_readonly(&unseen)), vec![0.0; 3]);
    assert!(v.features(&unseen).0.is_empty(), "the index is full");
    assert!(v.overflowed());
    let legacy =
        r#"{"kind":"tile-coded","actions":3,"table_size":16,"tilings":2,"weights":[[4,0.5]]}"#;
    let err = serde_json::from_str::<ValueFunction>(legacy)
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("older qnav") && err.contains("train the policy again"),
        "{err}"
    );
}

#[test]
fn the_robot_learns_a_tiny_world() {
    let dir = tempfile::tempdir().unwrap();
    let world = dir.path().join("tiny.toml");
    std::fs::write(&world, common::TINY_WORLD).unwrap();
    for repr in ["color-rlpr", "color-grlpr"] {
        let out = dir.path().join(repr);
        let s = qnav_train(&world, repr, &out, 400);
        // Both find the goal from both starts; most training episodes end there.
        assert!(s["first_full_success"].as_u64().is_some(), "{repr}: {s}");
        assert!(s["train_successes"].as_u64().unwrap() >= 200, "{repr}: {s}");
        // The tabular learner keeps what it found; GRLPR's shared tiles may still be unlearning
        // a start at the last test (the instability the paper's Fig. 6 shows), but not both.
        let least = if repr == "color-rlpr" { 2 } else { 1 };
        assert!(
            s["final_test_successes"].as_u64().unwrap() >= least,
            "{repr}: {s}"
        );
    }
}

fn qnav_train(
    world: &std::path::Path,
    repr: &str,
    out: &std::path::Path,
    episodes: u64,
) -> serde_json::Value {
    let (world, out_s, eps) = (
        world.to_string_lossy(),
        out.to_string_lossy(),
        episodes.to_string(),
    );
    common::ok(
        std::path::Path::new("."),
        &[
            "train",
            "--quiet",
            "--world",
            &world,
            "--repr",
            repr,
            "--episodes",
            &eps,
            "--test-every",
            "50",
            "--out",
            &out_s,
        ],
    );
    serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap()
}
