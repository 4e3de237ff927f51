//! Background knowledge (`qnav train --init-from`): the structure a GRLPR table holds, worked out
//! by hand on a table of seven tiles; the first values of a new task; the refusals, each naming
//! the file and field and writing nothing; the CLI end to end, and a resumed run equal to an
//! uninterrupted one.

use crate::common;

use common::{fails, ok};
use qnav::agent::background::Structure;
use qnav::learn::ValueFunction;
use qnav::repr::grlpr::PatternTiles;
use qnav::tiles::{Displacement, Tile, TileCoder};
use qnav::{AgentSpec, Encoded, ReprKind};
use std::path::Path;

/// A color-GRLPR spec of 3 colours (tilings) and the paper's 7 landmark rays.
fn spec3() -> AgentSpec {
    let mut spec = AgentSpec::paper(ReprKind::ColorGrlpr);
    spec.repr.grlpr_colors = 3;
    spec.repr.grlpr_offsets = Displacement::Asymmetric;
    spec
}

/// The tiles of a colour vector (colour indices, 7 rays) with RLPR pattern `p`, as the encoder
/// makes them: colour i at i / 3, the pattern hashed beside.
fn tiles_of(colours: [usize; 7], p: i64) -> Vec<Tile> {
    let floats: Vec<f64> = colours.iter().map(|c| *c as f64 / 3.0).collect();
    TileCoder::new(3, Displacement::Asymmetric).tiles(&floats, &[], &[p])
}

fn table(tiles: &[Tile], q: &[[f64; 3]]) -> ValueFunction {
    serde_json::from_value(serde_json::json!({
        "kind": "tile-index", "actions": 3, "tilings": 3, "capacity": 100,
        "tiles": tiles, "q": q,
    }))
    .unwrap()
}

fn close(a: &[f64], b: &[f64]) -> bool {
    a.len() == b.len() && a.iter().zip(b).all(|(x, y)| (x - y).abs() < 1e-12)
}

/// Pattern 5 seen with two colour vectors: A (no landmark on any ray) and B (landmark 0, colour
/// 1, on ray 0). Ray 0 is dimension 0, displaced by 1/3 of a tile per tiling: colour 0 is in
/// tile floor((0 + t) / 3) and colour 1 in floor((1 + t) / 3), so A and B share tiling 0's tile
/// (both 0) and tiling 1's (both 0) and differ in tiling 2 (0 and 1): four tiles. Pattern 9 seen
/// with A only: three tiles. So by hand
///   S(5) = w(T0) + w(T1) + (w(T2A) + w(T2B)) / 2
///        = (0.3, -0.6, 0) + (0.1, 0.2, 0.3) + ((0.2, 0, -0.4) + (0.6, 0.4, 0)) / 2 = (0.8, -0.2, 0.1)
///   S(9) = (1, 1, 1) + (0, 0, 0) + (-1, 0.5, 0) = (0, 1.5, 1),
/// and a new task of 4 tilings starts every tile of pattern 5 at S(5) / 4: its first Q-values in
/// a state of pattern 5 are S(5), whatever its colours; a pattern never seen starts at 0.
#[test]
fn structure_of_a_hand_made_table_and_the_new_tasks_first_values() {
    let (a, b) = ([0; 7], [1, 0, 0, 0, 0, 0, 0]);
    let (ta, tb, ua) = (tiles_of(a, 5), tiles_of(b, 5), tiles_of(a, 9));
    assert_eq!(
        (ta[0], ta[1]),
        (tb[0], tb[1]),
        "A and B share tilings 0 and 1"
    );
    assert_ne!(ta[2], tb[2], "and differ in tiling 2");
    let tiles = [ta[0], ta[1], ta[2], tb[2], ua[0], ua[1], ua[2]];
    let q = [
        [0.3, -0.6, 0.0],
        [0.1, 0.2, 0.3],
        [0.2, 0.0, -0.4],
        [0.6, 0.4, 0.0],
        [1.0, 1.0, 1.0],
        [0.0, 0.0, 0.0],
        [-1.0, 0.5, 0.0],
    ];
    let source = table(&tiles, &q);
    let s = Structure::of(&spec3(), &source).unwrap();
    assert_eq!(s.tiles, 7);
    assert_eq!(s.values.keys().copied().collect::<Vec<_>>(), vec![5, 9]);
    assert!(
        close(&s.values[&5], &[0.8, -0.2, 0.1]),
        "{:?}",
        s.values[&5]
    );
    assert!(close(&s.values[&9], &[0.0, 1.5, 1.0]), "{:?}", s.values[&9]);

    // The new task: 4 tilings, tiles it has never seen (any colours), pattern 5.
    let mut target = ValueFunction::tile_coded(3, 1000, 4)
        .with_prior(s.prior(4))
        .unwrap();
    let fresh = Encoded::Tiles(vec![11, 12, 13, 14]);
    let first = target.q_all(&target.features_readonly_in(&fresh, Some(5)));
    assert!(
        close(&first, &[0.8, -0.2, 0.1]),
        "read before a touch: {first:?}"
    );
    let f = target.features_in(&fresh, Some(5));
    assert!(
        close(&target.q_all(&f), &[0.8, -0.2, 0.1]),
        "the same once added"
    );
    assert!(
        close(&target.weights()[..3], &[0.2, -0.05, 0.025]),
        "S(5) / 4 a tile"
    );
    let never = Encoded::Tiles(vec![21, 22, 23, 24]);
    assert_eq!(
        target.q_all(&target.features_readonly_in(&never, Some(7))),
        [0.0; 3]
    );
    // A state sharing one trained tile: that tile's value and three new ones at S / 4.
    target.add(target.weight_index(f.0[0], 1), 1.0);
    let mixed = Encoded::Tiles(vec![11, 32, 33, 34]);
    let q = target.q_all(&target.features_readonly_in(&mixed, Some(5)));
    assert!(close(&q, &[0.8, 0.8, 0.1]), "{q:?}");
    // Written and read back, the prior is the same.
    let again: ValueFunction =
        serde_json::from_str(&serde_json::to_string(&target).unwrap()).unwrap();
    assert_eq!(again, target);
    assert_eq!(again.prior(), target.prior());
}

/// A tile that no colour vector of any pattern gives is not a GRLPR tile of the spec: refused.
/// So is a table read with other offsets than it was trained with.
#[test]
fn a_table_that_is_not_its_specs_is_refused() {
    let t = tiles_of([0; 7], 5);
    let foreign = table(&[t[0], t[1], t[2], 0xdead_beef], &[[0.0; 3]; 4]);
    let e = Structure::of(&spec3(), &foreign).unwrap_err();
    assert!(e.contains("1 of its 4 tiles"), "{e}");
    let mut uniform = spec3();
    uniform.repr.grlpr_offsets = Displacement::Uniform;
    let b = tiles_of([2, 1, 0, 2, 1, 0, 2], 5);
    let e = Structure::of(&uniform, &table(&b, &[[0.0; 3]; 3])).unwrap_err();
    assert!(e.contains("no tile of its GRLPR spec"), "{e}");
    let mut rlpr = spec3();
    rlpr.repr.kind = ReprKind::ColorRlpr;
    let e = Structure::of(&rlpr, &table(&t, &[[0.0; 3]; 3])).unwrap_err();
    assert!(e.contains("GRLPR policy"), "{e}");
    // Tiling 0 of a pattern is one tile: every state of the pattern trains it.
    let sets = PatternTiles::new(&spec3().repr, 7).unwrap();
    assert_eq!(sets.tiles(0, 5), vec![t[0]]);
}

/// The L corridor of [`common::TINY_WORLD`] with other landmarks (ids 10 to 15: 18 colours, so
/// 18 tilings against the source's 8) and another goal.
fn other_world(d: &Path) {
    let text = common::TINY_WORLD
        .replace("landmark = ", "landmark = 1")
        .replace("center = [2.5, 2.4]", "center = [2.5, 2.0]");
    std::fs::write(d.join("other.toml"), text).unwrap();
}

fn grlpr_train<'a>(
    world: &'a str,
    out: &'a str,
    episodes: &'a str,
    extra: &[&'a str],
) -> Vec<&'a str> {
    train_as("color-grlpr", world, out, episodes, extra)
}

/// A run of `repr` in `world`, tested every 20 episodes, seed 2.
fn train_as<'a>(
    repr: &'a str,
    world: &'a str,
    out: &'a str,
    episodes: &'a str,
    extra: &[&'a str],
) -> Vec<&'a str> {
    let mut a = common::train_in(
        world,
        repr,
        out,
        episodes,
        &["--test-every", "20", "--seed", "2"],
    );
    a.extend_from_slice(extra);
    a
}

#[test]
fn init_from_end_to_end_records_its_source_and_resumes_exactly() {
    let dir = common::tiny_dir();
    let d = dir.path();
    other_world(d);
    ok(d, &grlpr_train("tiny.toml", "source", "40", &[]));
    let source = d.join("source/policy.qnav");
    let src = source.to_str().unwrap();
    ok(
        d,
        &grlpr_train("other.toml", "whole", "60", &["--init-from", src]),
    );
    // The configuration records the source; the policy holds the prior, S / 18 of the
    // source's structure.
    let config: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("whole/config.json")).unwrap())
            .unwrap();
    let init = &config["init_from"];
    assert_eq!(init["policy"], src);
    assert_eq!(
        init["world"].as_str().unwrap(),
        d.join("tiny.toml").display().to_string()
    );
    assert_eq!(init["episodes"], 40);
    assert!(init["file_hash"].as_str().unwrap().starts_with("fnv1a64:"));
    let summary = std::fs::read_to_string(d.join("whole/summary.json")).unwrap();
    assert!(
        summary.contains("\"init_from\""),
        "the summary's config has it"
    );
    let p = qnav::PolicyFile::load(&source).unwrap();
    let s = Structure::of(&p.spec, &p.value).unwrap();
    assert_eq!(init["patterns"], s.values.len());
    let target = qnav::PolicyFile::load(&d.join("whole/policy.qnav")).unwrap();
    // The paper's 25 tilings in the new task (the source had its own count).
    assert_eq!(target.spec.repr.grlpr_colors, 25);
    assert_eq!(target.value.prior(), &s.prior(25));
    assert!(!s.values.is_empty());
    // 30 episodes, then resumed to 60: the same curve and the same values.
    ok(
        d,
        &grlpr_train("other.toml", "parts", "40", &["--init-from", src]),
    );
    ok(
        d,
        &grlpr_train(
            "other.toml",
            "parts",
            "60",
            &["--init-from", src, "--resume"],
        ),
    );
    let read = |run: &str| std::fs::read_to_string(d.join(run).join("curve.csv")).unwrap();
    assert_eq!(read("whole"), read("parts"));
    assert_eq!(
        common::policy_values(&d.join("whole")),
        common::policy_values(&d.join("parts"))
    );
    // Without background knowledge the run is another one, and its policy has no prior.
    ok(d, &grlpr_train("other.toml", "without", "60", &[]));
    assert!(
        common::policy_values(&d.join("without"))
            .get("prior")
            .is_none()
    );
    assert_ne!(read("whole"), read("without"));
    // The same run with the source changed since is refused on resume.
    let mut edited = std::fs::read_to_string(&source).unwrap();
    edited = edited.replacen("\"seed\":2", "\"seed\":3", 1);
    let cut = edited.rfind(",\"checksum\"").unwrap();
    edited = format!("{}}}", &edited[..cut]);
    std::fs::write(&source, edited).unwrap();
    let e = fails(
        d,
        &grlpr_train(
            "other.toml",
            "whole",
            "80",
            &["--init-from", src, "--resume"],
        ),
        2,
    );
    assert!(e.contains("another configuration"), "{e}");
}

#[test]
fn init_from_refuses_what_would_make_the_weights_meaningless_and_writes_nothing() {
    let dir = common::tiny_dir();
    let d = dir.path();
    other_world(d);
    ok(d, &grlpr_train("tiny.toml", "source", "20", &[]));
    ok(
        d,
        &common::tiny_train("rlpr", "20", &["--test-every", "20"]),
    );
    let refused = |policy: &str, extra: &[&str], wants: &[&str]| {
        // A --repr in `extra` replaces color-grlpr (clap takes it once).
        let repr = match extra {
            ["--repr", r, ..] => *r,
            _ => "color-grlpr",
        };
        let rest = if repr == "color-grlpr" {
            extra
        } else {
            &extra[2..]
        };
        let mut args = train_as(repr, "other.toml", "out", "20", &["--init-from", policy]);
        args.extend_from_slice(rest);
        let e = fails(d, &args, 1);
        for w in wants {
            assert!(e.contains(w), "{extra:?}: {w:?} not in {e}");
        }
        assert!(!d.join("out").exists(), "{extra:?}: nothing written");
    };
    let grlpr = "source/policy.qnav";
    refused(
        "rlpr/policy.qnav",
        &[],
        &["rlpr/policy.qnav", "spec.repr.kind", "color-rlpr", "GRLPR"],
    );
    refused(
        grlpr,
        &["--repr", "near-grlpr"],
        &["spec.repr.kind", "near-grlpr"],
    );
    refused(
        grlpr,
        &["--near-depth", "1.5"],
        &["spec.repr.near_depth_d", "1.5"],
    );
    refused(grlpr, &["--segments", "exact"], &["spec.repr.segments"]);
    std::fs::write(d.join("long.toml"), "forward_d = 0.5\n").unwrap();
    refused(grlpr, &["--actions", "long.toml"], &["spec.actions"]);
    refused("missing.qnav", &[], &["missing.qnav"]);
    // Damaged: a digit changed (the checksum); edited to other offsets (the tiles).
    let text = std::fs::read_to_string(d.join(grlpr)).unwrap();
    std::fs::write(
        d.join("damaged.qnav"),
        text.replacen("\"seed\":2", "\"seed\":7", 1),
    )
    .unwrap();
    refused("damaged.qnav", &[], &["damaged.qnav", "checksum"]);
    let cut = text.rfind(",\"checksum\"").unwrap();
    let uniform = format!("{}}}", &text[..cut]).replacen("\"asymmetric\"", "\"uniform\"", 1);
    std::fs::write(d.join("uniform.qnav"), uniform).unwrap();
    refused(
        "uniform.qnav",
        &[],
        &["uniform.qnav", "value", "no tile of its GRLPR spec"],
    );
    // Allowed: landmarks off, other colours and learning parameters.
    ok(
        d,
        &grlpr_train(
            "other.toml",
            "allowed",
            "20",
            &[
                "--init-from",
                grlpr,
                "--landmarks",
                "off",
                "--grlpr-colors",
                "5",
                "--alpha",
                "0.1",
            ],
        ),
    );
}
