//! The full 3D backend against the kinematic ones and physical invariants: it agrees with planar
//! and reference on straight drives, in-place turns and arcs (ideal profile), stays upright and
//! still at zero command, detects walls and never passes through them, is deterministic bit for
//! bit, and builds every shipped robot and a TurtleBot3-class description as published.

use crate::common;

use qnav::geom::{Pose2, wrap_angle};
use qnav::sim::full::{FullBackend, PHYSICS_DT_S};
use qnav::sim::{ActionSpec, Backend, BackendKind, DynamicsProfile, Simulator, WheelCommand};

fn sim(kind: BackendKind, world: &qnav::world::World, robot: &qnav::robot::DiffDrive) -> Simulator {
    Simulator::new(
        kind.build(world, robot).unwrap(),
        robot.clone(),
        ActionSpec::default(),
        DynamicsProfile::ideal(),
    )
}

/// Pose after driving wheels at (l, r) rad/s for `seconds` from `start` in a big empty room.
fn drive(
    kind: BackendKind,
    robot: &qnav::robot::DiffDrive,
    start: Pose2,
    l: f64,
    r: f64,
    seconds: f64,
) -> Pose2 {
    let world = common::room(20.0, 20.0);
    let mut s = sim(kind, &world, robot);
    s.reset(start);
    let n = (seconds / s.actions().physics_dt_s).round() as usize;
    let out = s.run(
        &WheelCommand {
            left_radps: l,
            right_radps: r,
        },
        n,
    );
    assert!(!out.contact, "{kind:?}: contact in an empty room");
    out.pose
}

/// The full backend accelerates through its motors and rolls on real contacts: over a 2 m drive
/// it trails the kinematic models by the distance lost while spinning up (a few millimetres) and
/// a little slip. Tolerances: 3 cm in position, 2 degrees in heading.
const POSITION_TOL_M: f64 = 0.03;
const HEADING_TOL_RAD: f64 = 0.035;

fn check(what: &str, l: f64, r: f64, seconds: f64) {
    let robot = qnav::bundled::robot("diffbot").unwrap();
    let start = Pose2::new(8.0, 8.0, 0.4);
    let full = drive(BackendKind::Full, &robot, start, l, r, seconds);
    for kind in [BackendKind::Planar, BackendKind::Reference] {
        let other = drive(kind, &robot, start, l, r, seconds);
        let dp = (full.position() - other.position()).norm();
        let dh = wrap_angle(full.heading_rad - other.heading_rad).abs();
        println!(
            "{what}: full vs {kind:?}: {dp:.4} m, {:.3} deg",
            dh.to_degrees()
        );
        assert!(
            dp <= POSITION_TOL_M && dh <= HEADING_TOL_RAD,
            "{what}: full {full:?} vs {kind:?} {other:?}: {dp:.4} m, {dh:.4} rad apart"
        );
    }
}

#[test]
fn straight_drive_agrees_with_the_kinematic_backends() {
    check("straight 2 m", 6.0, 6.0, 10.0);
}

#[test]
fn in_place_turn_agrees() {
    check("in-place turn", -3.0, 3.0, 4.0);
}

#[test]
fn arc_agrees() {
    check("arc", 4.0, 6.0, 8.0);
}

#[test]
fn the_robot_stays_upright_and_does_not_creep_at_zero_command() {
    let world = common::room(6.0, 6.0);
    let robot = qnav::bundled::robot("diffbot").unwrap();
    let mut b = FullBackend::new(&world, &robot, &DynamicsProfile::ideal().physics).unwrap();
    let start = Pose2::new(3.0, 3.0, 1.0);
    b.reset(start);
    for _ in 0..1000 {
        b.step(&WheelCommand::default(), PHYSICS_DT_S);
    }
    let p = b.pose();
    let (_, tilt) = b.chassis_height_and_tilt();
    assert!(
        (p.position() - start.position()).norm() < 1e-3,
        "crept to {p:?}"
    );
    assert!(tilt < 3f64.to_radians(), "tilted by {tilt} rad");
    // And after driving and turning, it is still on its wheels.
    for _ in 0..1000 {
        b.step(
            &WheelCommand {
                left_radps: 6.0,
                right_radps: 2.0,
            },
            0.005,
        );
    }
    let (_, tilt) = b.chassis_height_and_tilt();
    assert!(
        tilt < 5f64.to_radians(),
        "tilted by {tilt} rad while driving"
    );
}

#[test]
fn walls_are_detected_and_never_passed_at_top_speed() {
    let world = common::room(4.0, 4.0);
    let robot = qnav::bundled::robot("diffbot").unwrap();
    let top = robot.max_wheel_speed_radps.unwrap();
    let mut s = sim(BackendKind::Full, &world, &robot);
    // Nose 0.1 m ahead of the axle, 0.9 m from the wall x = 4 at top speed 6.5 * 0.033 = 0.21 m/s:
    // contact after about 4.3 s of driving plus the spin-up.
    s.reset(Pose2::new(3.0, 2.0, 0.0));
    let out = s.run(
        &WheelCommand {
            left_radps: top,
            right_radps: top,
        },
        600,
    );
    assert!(out.contact, "no contact after {} s", out.duration_s);
    println!("contact after {:.3} s at top speed", out.duration_s);
    assert!(
        (4.0..5.5).contains(&out.duration_s),
        "contact after {} s",
        out.duration_s
    );
    // Push on for 5 s: the wall holds.
    let mut b = FullBackend::new(&world, &robot, &DynamicsProfile::ideal().physics).unwrap();
    b.reset(Pose2::new(3.0, 2.0, 0.0));
    for _ in 0..2000 {
        b.step(
            &WheelCommand {
                left_radps: top,
                right_radps: top,
            },
            0.005,
        );
    }
    let nose = b.pose().x_m + robot.footprint.max_x_m;
    assert!(
        nose < 4.0 - world.wall_thickness_m / 2.0 + 0.01,
        "nose at x = {nose}: through the wall"
    );
    assert!(b.in_contact());
}

#[test]
fn same_seed_gives_bit_identical_trajectories() {
    let world = common::room(6.0, 6.0);
    let robot = qnav::bundled::robot("diffbot").unwrap();
    let run = || -> Vec<[u64; 3]> {
        let mut s = Simulator::new(
            BackendKind::Full.build(&world, &robot).unwrap(),
            robot.clone(),
            ActionSpec::default(),
            DynamicsProfile::paper(),
        );
        s.reset(Pose2::new(3.0, 3.0, 0.0));
        let mut rng = qnav::rng::stream(4, qnav::rng::Stream::Dynamics);
        (0..40)
            .map(|i| {
                let p = s.act(qnav::sim::BasicAction::ALL[i % 3], &mut rng).pose;
                [p.x_m.to_bits(), p.y_m.to_bits(), p.heading_rad.to_bits()]
            })
            .collect()
    };
    assert_eq!(run(), run());
}

#[test]
fn every_robot_loads_and_drives() {
    let world = common::room(10.0, 10.0);
    let tb3 = qnav::robot::urdf::load(&common::repo_path(
        "tests/fixtures/urdf/turtlebot3_burger_like.urdf",
    ))
    .unwrap();
    for robot in [
        qnav::bundled::robot("diffbot").unwrap(),
        qnav::bundled::robot("widebot").unwrap(),
        tb3,
    ] {
        let mut s = sim(BackendKind::Full, &world, &robot);
        s.reset(Pose2::new(5.0, 5.0, 0.0));
        let mut rng = qnav::rng::stream(0, qnav::rng::Stream::Dynamics);
        for _ in 0..20 {
            s.act(qnav::sim::BasicAction::Forward, &mut rng);
        }
        // 20 forward actions of 0.25 d each: 5 robot sizes.
        let d = s.pose().x_m - 5.0;
        let want = 5.0 * robot.size_m();
        assert!(
            (d - want).abs() < 0.1 * want,
            "{}: drove {d:.3} m, expected about {want:.3} m",
            robot.name
        );
    }
}

#[test]
fn rays_run_at_the_sensor_height_in_3d() {
    // Walls 5 cm high, below the diffbot's scanner at 10 cm: the full backend's rays pass over
    // them, the planar backend (a top view) sees them.
    let mut world = common::room(4.0, 4.0);
    let robot = qnav::bundled::robot("diffbot").unwrap();
    let dir = qnav::geom::V2::new(1.0, 0.0);
    let origin = qnav::geom::P2::new(2.0, 2.0);
    world.wall_height_m = 0.5;
    let tall = BackendKind::Full.build(&world, &robot).unwrap();
    let hit = tall
        .cast_ray(&origin, &dir, 10.0)
        .expect("a 0.5 m wall is seen");
    assert_eq!(hit.wall, 1);
    assert!(
        (hit.distance_m - (2.0 - world.wall_thickness_m / 2.0)).abs() < 1e-4,
        "{hit:?}"
    );
    world.wall_height_m = 0.05;
    let low = BackendKind::Full.build(&world, &robot).unwrap();
    assert_eq!(low.cast_ray(&origin, &dir, 10.0), None);
    assert!(
        BackendKind::Planar
            .build(&world, &robot)
            .unwrap()
            .cast_ray(&origin, &dir, 10.0)
            .is_some()
    );
}

/// The exact wall-box caster answers every lidar ray as rapier3d's scene query does (to f32
/// precision), from random free poses in three worlds, and whole fans equal ray-by-ray casts.
#[test]
fn exact_wall_box_rays_agree_with_rapier3d_queries() {
    use qnav::geom::{Fan, circle_dirs};
    let robot = qnav::bundled::robot("diffbot").unwrap();
    let mut rng = qnav::rng::stream(5, qnav::rng::Stream::Starts);
    let (mut rays, mut ties) = (0, 0);
    for name in ["office", "corridors", "unknown"] {
        let world = qnav::bundled::world(name).unwrap();
        let free = qnav::world::free_space::FreeSpace::new(&world, robot.radius_m() + 0.05, 0.1);
        let exact = FullBackend::new(&world, &robot, &DynamicsProfile::ideal().physics).unwrap();
        let mut rapier =
            FullBackend::new(&world, &robot, &DynamicsProfile::ideal().physics).unwrap();
        rapier.use_rapier_rays(true);
        for _ in 0..40 {
            let pose = free.sample(&world, &mut rng).unwrap();
            let dirs = circle_dirs(pose.heading_rad, 72);
            let fan = Fan {
                first_rad: pose.heading_rad,
                dirs: &dirs,
            };
            let origin = pose.position();
            let (mut a, mut b) = (Vec::new(), Vec::new());
            exact.cast_fan(&origin, &fan, 4.0, &mut a);
            rapier.cast_fan(&origin, &fan, 4.0, &mut b);
            for (i, (x, y)) in a.iter().zip(&b).enumerate() {
                assert_eq!(x.is_some(), y.is_some(), "{name} {pose:?} ray {i}");
                if let (Some(x), Some(y)) = (x, y) {
                    // Boxes overlap at the corners they close: where a ray meets two at the
                    // same distance, either wall is right (f32 rounding picks rapier's).
                    assert!(
                        (x.distance_m - y.distance_m).abs() < 1e-4,
                        "{name} {pose:?} ray {i}: {x:?} vs {y:?}"
                    );
                    if x.wall != y.wall {
                        ties += 1;
                    }
                }
                assert_eq!(*x, exact.cast_ray(&origin, &dirs[i], 4.0), "fan vs ray {i}");
                rays += 1;
            }
        }
    }
    assert_eq!(rays, 3 * 40 * 72);
    assert!(
        ties * 100 < rays,
        "{ties} of {rays} rays disagree on the wall"
    );
}
