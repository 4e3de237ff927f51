//! Table 2's angle family (`office-transfer-angle-DEG`): generated from office-transfer by a
//! shear, its junction angles measured from its walls are the angle asked for, every world of
//! the protocol passes the world checks, and a bad angle is refused by name.

use crate::common::{fails, ok};
use qnav::studies::reproduce::protocol::Protocol;
use qnav::world::World;
use qnav::world::angles::narrowest_corridor_m;

fn load(name: &str) -> World {
    qnav::bundled::world(name).unwrap_or_else(|e| panic!("{name}: {e}"))
}

/// The protocol's angles (`table2.angles_deg`) and two more.
fn angles() -> Vec<f64> {
    let p = Protocol::load("paper", &[]).unwrap();
    let mut a = p.numbers(&[], "table2.angles_deg").unwrap();
    assert_eq!(a, [90.0, 85.0, 80.0, 75.0, 70.0, 65.0, 60.0]);
    a.extend([72.5, 30.0]);
    a
}

#[test]
fn junction_angles_measured_from_the_walls_are_the_angle_asked_for() {
    let base = load("office-transfer");
    // office-transfer's walls along y (the long corridors) and along x (the cross corridors).
    let along = |axis: usize| -> Vec<usize> {
        (base.walls.iter().enumerate())
            .filter(|(_, w)| (w.segment.b - w.segment.a)[1 - axis].abs() < 1e-12)
            .map(|(i, _)| i)
            .collect()
    };
    let (xs, ys) = (along(0), along(1));
    assert_eq!(
        xs.len() + ys.len(),
        base.walls.len(),
        "every wall is axis-aligned"
    );
    for theta in angles() {
        let w = load(&format!("office-transfer-angle-{theta}"));
        assert_eq!(w.name, format!("office-transfer-angle-{theta}"));
        assert_eq!(w.walls.len(), base.walls.len());
        let dir = |i: usize| {
            let d = w.walls[i].segment.b - w.walls[i].segment.a;
            d / d.norm()
        };
        for &i in &ys {
            for &j in &xs {
                // The acute angle between the two walls' lines.
                let angle = dir(i).dot(&dir(j)).abs().acos().to_degrees();
                assert!(
                    (angle - theta).abs() < 1e-9,
                    "{theta}: walls {i} and {j} meet at {angle}"
                );
            }
        }
        // Walls along x stay where they were; landmarks stay on their walls.
        for &j in &xs {
            assert_eq!(w.walls[j].segment.a.y, base.walls[j].segment.a.y);
        }
        for (a, b) in w.walls.iter().zip(&base.walls) {
            assert_eq!(a.landmark, b.landmark);
        }
        // A start heading along a corridor along y (office-transfer's heading 90) heads along
        // its leaning walls.
        for (s, b) in w.starts.iter().zip(&base.starts) {
            if (b.heading_rad - std::f64::consts::FRAC_PI_2).abs() < 1e-12 {
                assert!((s.heading_rad.to_degrees() - theta).abs() < 1e-9, "{s:?}");
            }
        }
    }
    // 90 degrees is office-transfer itself, bit for bit.
    let right = load("office-transfer-angle-90");
    assert_eq!(right.walls, base.walls);
    assert_eq!(right.starts, base.starts);
}

#[test]
fn the_narrowest_corridor_is_worked_out_by_hand() {
    // office-transfer: 0.9 m between the blocks (a corridor along x, which the shear keeps); the
    // corridors along y are 1.0 m (left, dead end) and 1.2 m (right), narrowed to w sin(theta).
    assert!((narrowest_corridor_m(&load("office-transfer")).unwrap() - 0.9).abs() < 1e-12);
    for theta in angles() {
        let w = load(&format!("office-transfer-angle-{theta}"));
        let want = 0.9f64.min(theta.to_radians().sin());
        let got = narrowest_corridor_m(&w).unwrap();
        assert!((got - want).abs() < 1e-9, "{theta}: {got} != {want}");
    }
    // The squeezed world: 0.9 x 0.7.
    let squeezed = narrowest_corridor_m(&load("office-transfer-squeezed")).unwrap();
    assert!((squeezed - 0.63).abs() < 1e-9, "{squeezed}");
}

#[test]
fn every_world_of_the_family_passes_the_checks_and_bad_angles_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    for theta in angles() {
        let name = format!("office-transfer-angle-{theta}");
        let out = ok(d, &["world", "check", &name]);
        assert!(out.contains(&format!("{name}: ok")), "{out}");
    }
    ok(
        d,
        &[
            "world",
            "render",
            "office-transfer-angle-60",
            "-o",
            "a60.svg",
        ],
    );
    assert!(
        std::fs::read(d.join("a60.png"))
            .unwrap()
            .starts_with(b"\x89PNG")
    );
    for (bad, why) in [
        ("office-transfer-angle-95", "outside the family"),
        ("office-transfer-angle-0", "outside the family"),
        ("office-transfer-angle--30", "outside the family"),
        ("office-transfer-angle-nan", "outside the family"),
        ("office-transfer-angle-inf", "outside the family"),
        ("office-transfer-angle-x", "not a number"),
        ("office-transfer-angle-", "not a number"),
    ] {
        let e = qnav::bundled::world(bad).unwrap_err().to_string();
        assert!(e.contains(why) && e.contains("90"), "{bad}: {e}");
        let err = fails(d, &["world", "check", bad], 2);
        assert!(err.contains(why), "{bad}: {err}");
    }
    // Unknown names list the family beside the bundled worlds.
    let e = qnav::bundled::world("office-transfer-angles").unwrap_err();
    assert!(e.to_string().contains("office-transfer-angle-DEG"), "{e}");
}
