//! `qnav world generate`: procedural worlds, deterministic per seed, each connected, with
//! corridors at least the stated width, unique landmarks, valid starts and goal.

use crate::common::{fails, ok};
use qnav::world::World;
use qnav::world::free_space::FreeSpace;
use qnav::world::generate::{GenerateConfig, Kind, MIN_WIDTH_D, generate, generated};

const KINDS: [Kind; 3] = [Kind::Corridors, Kind::Office, Kind::Maze];

/// What every generated world must be: a valid world file; unique landmarks; starts clear of the
/// bundled robot, all reachable from the first and reaching the goal; and no free space between
/// two facing walls closer than the minimum width.
fn check(w: &World, min_width_m: f64) {
    let path = std::path::Path::new(&w.name);
    let text = qnav::world::file::to_toml(w);
    assert_eq!(&qnav::world::file::parse(&text, path).unwrap(), w);
    assert_eq!(w.landmarks().len(), w.walls.len(), "{}", w.name);
    let robot = qnav::bundled::robot("diffbot").unwrap();
    qnav::world::file::check_clearance(w, robot.radius_m(), path, "diffbot").unwrap();
    let mut one = w.clone();
    one.starts.truncate(1);
    let free = FreeSpace::new(&one, robot.radius_m(), 0.1);
    for s in &w.starts {
        assert!(
            free.visited_share([&s.position()]) > 0.0,
            "{}: {s:?} unreachable",
            w.name
        );
    }
    assert!(
        free.visited_share([&w.goal.center()]) > 0.0,
        "{}: goal unreachable",
        w.name
    );
    // Facing walls: axis-parallel pairs that overlap, closer than the minimum width, must have
    // no free space between them.
    let open = FreeSpace::new(&one, 0.02, 0.2);
    for a in &w.walls {
        for b in &w.walls {
            let (sa, sb) = (a.segment, b.segment);
            let vertical = |s: &qnav::geom::Segment2| s.a.x == s.b.x;
            if vertical(&sa) != vertical(&sb) {
                continue;
            }
            let ((xa, ra), (xb, rb)) = (axis(&sa), axis(&sb));
            let gap = (xb - xa).abs();
            let (lo, hi) = (ra.0.max(rb.0), ra.1.min(rb.1));
            if gap < 0.05 || gap >= min_width_m - 1e-9 || hi - lo < 0.3 {
                continue;
            }
            let (m, t) = (0.5 * (xa + xb), 0.5 * (lo + hi));
            let mid = if vertical(&sa) {
                qnav::geom::P2::new(m, t)
            } else {
                qnav::geom::P2::new(t, m)
            };
            assert!(
                open.visited_share([&mid]) == 0.0,
                "{}: free space {gap:.3} m wide between {sa:?} and {sb:?}",
                w.name
            );
        }
    }
}

/// An axis-parallel segment's position across its direction and its extent along it.
fn axis(s: &qnav::geom::Segment2) -> (f64, (f64, f64)) {
    if s.a.x == s.b.x {
        (s.a.x, (s.a.y.min(s.b.y), s.a.y.max(s.b.y)))
    } else {
        (s.a.y, (s.a.x.min(s.b.x), s.a.x.max(s.b.x)))
    }
}

fn fifty(kind: Kind) {
    let config = GenerateConfig::new(kind);
    let worlds = generated(&config, 0, 50).unwrap();
    for w in &worlds {
        check(w, MIN_WIDTH_D * config.robot_size_m);
    }
    // Different seeds give different worlds.
    let distinct: std::collections::BTreeSet<String> = worlds
        .iter()
        .map(qnav::world::file::to_toml)
        .map(|t| t.lines().skip(2).collect())
        .collect();
    assert!(
        distinct.len() >= 45,
        "{kind:?}: only {} distinct",
        distinct.len()
    );
}

#[test]
fn fifty_corridors_worlds_pass_the_checks() {
    fifty(Kind::Corridors);
}

#[test]
fn fifty_office_worlds_pass_the_checks() {
    fifty(Kind::Office);
}

#[test]
fn fifty_maze_worlds_pass_the_checks() {
    fifty(Kind::Maze);
}

/// A seed gives the same world bit for bit, whatever else is generated with it; the CLI's files
/// are the library's text.
#[test]
fn generation_is_deterministic_per_seed() {
    for kind in KINDS {
        let config = GenerateConfig::new(kind);
        let a = qnav::world::file::to_toml(&generate(&config, 7).unwrap());
        let b = qnav::world::file::to_toml(&generated(&config, 5, 3).unwrap()[2]);
        assert_eq!(a, b, "{kind:?}");
    }
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    for out in ["one", "two"] {
        ok(
            d,
            &[
                "world", "generate", "--kind", "office", "--seed", "4", "--count", "3", "-o", out,
            ],
        );
    }
    for seed in 4..7 {
        let name = format!("office-{seed}.toml");
        let one = std::fs::read(d.join("one").join(&name)).unwrap();
        assert_eq!(one, std::fs::read(d.join("two").join(&name)).unwrap());
        let lib = generate(&GenerateConfig::new(Kind::Office), seed).unwrap();
        assert_eq!(
            String::from_utf8(one).unwrap(),
            qnav::world::file::to_toml(&lib)
        );
    }
    assert_eq!(std::fs::read_dir(d.join("one")).unwrap().count(), 3);
}

/// Sizes too small for the kind, and widths no wider than the robot: a clear error naming the
/// flag, and nothing written.
#[test]
fn impossible_worlds_are_errors_and_write_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    for (kind, size) in [("maze", "1.5,8"), ("corridors", "12,3"), ("office", "16,2")] {
        let err = fails(
            d,
            &[
                "world", "generate", "--kind", kind, "--size", size, "-o", "w.toml",
            ],
            2,
        );
        assert!(
            err.contains("--size") && err.contains("too small"),
            "{kind}: {err}"
        );
        let err = fails(
            d,
            &[
                "world", "generate", "--kind", kind, "--size", size, "--count", "4", "-o", "many",
            ],
            2,
        );
        assert!(err.contains("too small"), "{err}");
    }
    let err = fails(
        d,
        &[
            "world",
            "generate",
            "--kind",
            "maze",
            "--min-width",
            "0.9",
            "-o",
            "w.toml",
        ],
        2,
    );
    assert!(
        err.contains("--min-width") && err.contains("wider than the robot"),
        "{err}"
    );
    let err = fails(
        d,
        &[
            "world", "generate", "--kind", "maze", "--size", "8", "-o", "w.toml",
        ],
        2,
    );
    assert!(err.contains("--size"), "{err}");
    assert!(!d.join("w.toml").exists() && !d.join("many").exists());
    assert_eq!(std::fs::read_dir(d).unwrap().count(), 0);
}

/// A generated world trains end to end: a short run, its curve and policy written.
#[test]
fn a_generated_world_trains_end_to_end() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    ok(
        d,
        &[
            "world",
            "generate",
            "--kind",
            "corridors",
            "--seed",
            "2",
            "-o",
            "gen.toml",
        ],
    );
    let check = ok(d, &["world", "check", "gen.toml"]);
    assert!(check.contains("corridors-2: ok"), "{check}");
    ok(
        d,
        &[
            "train",
            "--world",
            "gen.toml",
            "--episodes",
            "300",
            "--test-every",
            "100",
            "--out",
            "run",
        ],
    );
    let curve = std::fs::read_to_string(d.join("run/curve.csv")).unwrap();
    assert!(curve.lines().count() >= 3, "{curve}");
    assert!(d.join("run/summary.json").is_file());
}
