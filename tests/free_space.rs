//! Random training starts come from the free space reachable from the world's starts: clear of
//! every wall and never inside a closed block.

use crate::common;

use qnav::geom::{P2, polygon_contains};
use qnav::world::free_space::FreeSpace;

#[test]
fn random_starts_are_clear_and_outside_the_blocks() {
    let world = qnav::bundled::world("office").unwrap();
    let radius = 0.2;
    let free = FreeSpace::new(&world, radius, 0.1);
    // Corridors of about 1 m around two blocks and two dead ends: some tens of square metres.
    assert!(
        free.area_m2() > 20.0 && free.area_m2() < 60.0,
        "{} m^2",
        free.area_m2()
    );
    let blocks = [
        [
            P2::new(1.0, 1.2),
            P2::new(5.0, 1.2),
            P2::new(5.0, 7.0),
            P2::new(1.0, 7.0),
        ],
        [
            P2::new(5.9, 1.2),
            P2::new(11.0, 1.2),
            P2::new(11.0, 7.0),
            P2::new(5.9, 7.0),
        ],
    ];
    let mut rng = qnav::rng::stream(3, qnav::rng::Stream::Starts);
    for _ in 0..2000 {
        let p = free.sample(&world, &mut rng).unwrap();
        let (d, w) = world.nearest_wall(&p.position()).unwrap();
        assert!(d >= radius, "{p:?} is {d} m from walls[{w}]");
        assert!(
            blocks.iter().all(|b| !polygon_contains(b, &p.position())),
            "{p:?} inside a block"
        );
    }
}

#[test]
fn training_from_random_starts_runs() {
    let dir = tempfile::tempdir().unwrap();
    common::ok(
        dir.path(),
        &[
            "train",
            "--quiet",
            "--world",
            "office",
            "--repr",
            "color-rlpr",
            "--episodes",
            "60",
            "--test-every",
            "30",
            "--random-starts",
            "--out",
            "r",
        ],
    );
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("r/summary.json")).unwrap())
            .unwrap();
    assert_eq!(s["episodes"], 60);
    assert_eq!(s["config"]["random_starts"], true);
}
