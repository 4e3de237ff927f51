//! Transforms are consistent: four quarter turns and two mirrors give the original world back,
//! starts and goal move with the walls, and the output is a valid world.

use crate::common;

use qnav::geom::P2;
use qnav::world::transform::WorldTransform;
use qnav::world::{Goal, World};

fn office() -> World {
    qnav::world::file::load(&common::repo_path("worlds/office.toml")).unwrap()
}

fn rotate(deg: f64) -> WorldTransform {
    WorldTransform {
        rotate_rad: Some(deg.to_radians()),
        ..Default::default()
    }
}

fn assert_same(a: &World, b: &World, what: &str) {
    assert_eq!(a.walls.len(), b.walls.len());
    for (i, (wa, wb)) in a.walls.iter().zip(&b.walls).enumerate() {
        assert!(
            (wa.segment.a - wb.segment.a).norm() < 1e-9
                && (wa.segment.b - wb.segment.b).norm() < 1e-9,
            "{what}: walls[{i}] {:?} != {:?}",
            wa.segment,
            wb.segment
        );
        assert_eq!(wa.landmark, wb.landmark, "{what}: walls[{i}].landmark");
    }
    for (i, (sa, sb)) in a.starts.iter().zip(&b.starts).enumerate() {
        let dh = qnav::geom::wrap_angle(sa.heading_rad - sb.heading_rad).abs();
        assert!(
            (sa.position() - sb.position()).norm() < 1e-9 && dh < 1e-9,
            "{what}: starts[{i}] {sa:?} != {sb:?}"
        );
    }
    assert!(
        (a.goal.center() - b.goal.center()).norm() < 1e-9,
        "{what}: goal moved"
    );
}

#[test]
fn four_quarter_turns_are_the_identity_bit_for_bit() {
    let w = office();
    let mut t = w.clone();
    for _ in 0..4 {
        t = rotate(90.0).apply(&t).unwrap();
    }
    assert_eq!(
        t.walls, w.walls,
        "quarter turns are exact, so the walls must come back bit for bit"
    );
    assert_same(&w, &t, "4 x 90 deg");
}

#[test]
fn two_mirrors_are_the_identity() {
    let w = office();
    let m = WorldTransform {
        mirror: true,
        ..Default::default()
    };
    let t = m.apply(&m.apply(&w).unwrap()).unwrap();
    assert_same(&w, &t, "2 mirrors");
}

#[test]
fn a_quarter_turn_moves_everything() {
    let w = office();
    let t = rotate(90.0).apply(&w).unwrap();
    // (x, y) -> (-y, x); a start facing +x faces +y afterwards.
    assert_eq!(t.walls[0].segment.b, P2::new(0.0, 12.0));
    assert!((t.starts[0].position() - P2::new(-0.6, 1.5)).norm() < 1e-12);
    assert!((t.starts[0].heading_rad - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
    assert!(t.goal.contains(&P2::new(-4.0, 14.4)));
}

#[test]
fn mirror_flips_headings() {
    let w = office();
    let t = WorldTransform {
        mirror: true,
        ..Default::default()
    }
    .apply(&w)
    .unwrap();
    // A start facing +x faces -x in the mirror image; one facing +y still faces +y.
    assert!((t.starts[0].heading_rad.abs() - std::f64::consts::PI).abs() < 1e-12);
    assert!((t.starts[8].heading_rad - w.starts[8].heading_rad).abs() < 1e-12);
}

#[test]
fn non_uniform_scale_turns_the_goal_disc_into_an_ellipse() {
    let w = office();
    let t = WorldTransform {
        scale: Some((1.0, 0.7)),
        ..Default::default()
    }
    .apply(&w)
    .unwrap();
    match &t.goal {
        Goal::Polygon { points } => {
            assert_eq!(points.len(), 32);
            assert!(t.goal.contains(&P2::new(14.4 + 0.39, 4.0 * 0.7)));
            assert!(!t.goal.contains(&P2::new(14.4, 4.0 * 0.7 + 0.3)));
        }
        g => panic!("expected a polygon, got {g:?}"),
    }
    // A uniform scale keeps it a disc.
    let u = WorldTransform {
        scale: Some((2.0, 2.0)),
        ..Default::default()
    }
    .apply(&w)
    .unwrap();
    assert!(matches!(u.goal, Goal::Circle { radius_m, .. } if (radius_m - 0.8).abs() < 1e-12));
}

#[test]
fn landmarks_can_be_stripped_or_relabelled() {
    let w = office();
    let s = WorldTransform {
        strip_landmarks: true,
        ..Default::default()
    }
    .apply(&w)
    .unwrap();
    assert!(s.landmarks().is_empty());
    let r = WorldTransform {
        relabel_offset: Some(100),
        ..Default::default()
    }
    .apply(&w)
    .unwrap();
    assert_eq!(r.landmarks(), (100..122).collect::<Vec<u32>>());
    let overflow = WorldTransform {
        relabel_offset: Some(u32::MAX),
        ..Default::default()
    }
    .apply(&w);
    assert!(overflow.unwrap_err().to_string().contains("overflow"));
}

#[test]
fn transformed_worlds_are_valid_worlds() {
    let w = office();
    let t = WorldTransform {
        scale: Some((1.2, 0.8)),
        shear: Some(0.3),
        mirror: true,
        rotate_rad: Some(0.4),
        ..Default::default()
    }
    .apply(&w)
    .unwrap();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("t.toml");
    qnav::world::file::save(&t, &path).unwrap();
    let back = qnav::world::file::load(&path).unwrap();
    assert_same(&t, &back, "save and load");
}

#[test]
fn singular_transforms_are_refused() {
    let e = WorldTransform {
        scale: Some((1.0, 0.0)),
        ..Default::default()
    }
    .apply(&office())
    .unwrap_err();
    assert!(e.to_string().contains("singular"), "{e}");
}
