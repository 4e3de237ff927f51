//! Every backend answers the same interface and is held to the same invariants: a straight drive
//! goes straight, an in-place turn stays in place, an arc follows the unicycle, walls stop the
//! robot and are reported as contact, and runs are deterministic bit for bit.

use crate::common;

use qnav::geom::{Pose2, wrap_angle};
use qnav::sim::reference::integrate_unicycle;
use qnav::sim::{ActionSpec, BackendKind, BasicAction, DynamicsProfile, Simulator, WheelCommand};

const BACKENDS: [BackendKind; 2] = [BackendKind::Planar, BackendKind::Reference];

/// Planar runs in f32 (rapier's Real). Adding a 1 mm step to a coordinate of about 10 m rounds
/// the same way every substep, so over 2 m of driving the pose drifts from the exact f64 arc by
/// up to about 0.15 % of the distance: a few millimetres. The tolerance is 5 mm.
const POSITION_TOL_M: f64 = 5e-3;
/// The same rounding, seen as sideways drift on a straight line, metres.
const LATERAL_TOL_M: f64 = 3e-3;
const HEADING_TOL_RAD: f64 = 2e-3;

fn simulator(kind: BackendKind, world: &qnav::world::World) -> Simulator {
    simulator_for(kind, world, common::robot())
}

fn simulator_for(
    kind: BackendKind,
    world: &qnav::world::World,
    robot: qnav::robot::DiffDrive,
) -> Simulator {
    Simulator::new(
        kind.build(world, &robot).unwrap(),
        robot,
        ActionSpec::default(),
        DynamicsProfile::ideal(),
    )
}

/// Drives both wheels at (l, r) rad/s for `seconds` from `start`; returns the end pose.
fn drive_wheels(kind: BackendKind, start: Pose2, l: f64, r: f64, seconds: f64) -> Pose2 {
    let world = common::room(20.0, 20.0);
    let mut sim = simulator(kind, &world);
    sim.reset(start);
    let substeps = (seconds / sim.actions().physics_dt_s).round() as usize;
    let out = sim.run(
        &WheelCommand {
            left_radps: l,
            right_radps: r,
        },
        substeps,
    );
    assert!(
        !out.contact,
        "{kind:?}: unexpected contact in an empty room"
    );
    out.pose
}

fn expected(start: Pose2, l: f64, r: f64, seconds: f64) -> Pose2 {
    let robot = common::robot();
    let (v, w) = robot.body_speeds(l, r);
    integrate_unicycle(&start, v, w, seconds)
}

fn assert_close(kind: BackendKind, what: &str, got: Pose2, want: Pose2) {
    let dp = (got.position() - want.position()).norm();
    let dh = wrap_angle(got.heading_rad - want.heading_rad).abs();
    assert!(
        dp <= POSITION_TOL_M && dh <= HEADING_TOL_RAD,
        "{kind:?} {what}: got {got:?}, expected {want:?} (position error {dp:.2e} m, heading error {dh:.2e} rad)"
    );
}

#[test]
fn straight_drive_goes_straight() {
    let start = Pose2::new(5.0, 10.0, 0.3);
    for kind in BACKENDS {
        let got = drive_wheels(kind, start, 6.0, 6.0, 10.0);
        let want = expected(start, 6.0, 6.0, 10.0);
        assert_close(kind, "straight drive 1.98 m", got, want);
        // Lateral deviation from the start's heading line.
        let d = got.position() - start.position();
        let lateral = d.x * (-start.heading_rad.sin()) + d.y * start.heading_rad.cos();
        assert!(
            lateral.abs() < LATERAL_TOL_M,
            "{kind:?}: drifted sideways by {lateral:.2e} m"
        );
    }
}

#[test]
fn in_place_turn_stays_in_place() {
    let start = Pose2::new(10.0, 10.0, -1.0);
    for kind in BACKENDS {
        let got = drive_wheels(kind, start, -3.0, 3.0, 4.0);
        let want = expected(start, -3.0, 3.0, 4.0);
        assert_close(kind, "in-place turn", got, want);
        assert!(
            (got.position() - start.position()).norm() < 1e-4,
            "{kind:?}: the turning point moved to {got:?}"
        );
    }
}

#[test]
fn arc_follows_the_unicycle() {
    let start = Pose2::new(10.0, 6.0, 0.0);
    for kind in BACKENDS {
        let got = drive_wheels(kind, start, 4.0, 6.0, 8.0);
        let want = expected(start, 4.0, 6.0, 8.0);
        assert_close(kind, "arc", got, want);
    }
}

#[test]
fn backends_agree_on_a_noisy_action_sequence() {
    let world = common::room(20.0, 20.0);
    let robot = common::robot();
    let mut poses = Vec::new();
    for kind in BACKENDS {
        let mut sim = Simulator::new(
            kind.build(&world, &robot).unwrap(),
            robot.clone(),
            ActionSpec::default(),
            DynamicsProfile::paper(),
        );
        sim.reset(Pose2::new(10.0, 10.0, 0.0));
        let mut rng = qnav::rng::stream(7, qnav::rng::Stream::Dynamics);
        let seq = [
            BasicAction::Forward,
            BasicAction::Left,
            BasicAction::Forward,
            BasicAction::Right,
        ];
        for i in 0..80 {
            sim.act(seq[i % 4], &mut rng);
        }
        poses.push(sim.pose());
    }
    assert_close(
        BackendKind::Planar,
        "80 noisy actions vs reference",
        poses[0],
        poses[1],
    );
}

#[test]
fn walls_stop_the_robot_and_count_as_contact() {
    let world = common::room(4.0, 4.0);
    let robot = common::robot();
    for kind in BACKENDS {
        let mut sim = simulator(kind, &world);
        // Facing the right wall (x = 4) from 1 m away; the nose is 0.07 m ahead of the axle.
        sim.reset(Pose2::new(3.0, 2.0, 0.0));
        let mut rng = qnav::rng::stream(0, qnav::rng::Stream::Dynamics);
        let mut actions = 0;
        let mut contact = None;
        for i in 0..200 {
            let out = sim.act(BasicAction::Forward, &mut rng);
            actions += 1;
            if out.contact {
                contact = Some((i, out.pose));
                break;
            }
        }
        let (i, pose) =
            contact.unwrap_or_else(|| panic!("{kind:?}: no contact after {actions} actions"));
        // 0.93 m of free travel at 0.05 m per action: contact in action 19 (index 18).
        assert_eq!(
            i, 18,
            "{kind:?}: contact in action {i}, expected 18 (pose {pose:?})"
        );
        // The robot stops within one substep's travel of the wall (the reference stays at its last
        // free pose; rapier's contact holds the box at the wall), and never more than 2 mm in it.
        let substep_m = sim
            .actions()
            .body_speeds(BasicAction::Forward, robot.size_m())
            .0
            * sim.actions().physics_dt_s;
        let nose_x = pose.x_m + robot.footprint.max_x_m;
        assert!(
            nose_x > 4.0 - substep_m - 1e-3 && nose_x <= 4.0 + 2e-3,
            "{kind:?}: nose at x = {nose_x:.4}, expected within {substep_m} m before the wall x = 4, not through it"
        );
        // Keep pushing: the robot must not pass through the wall.
        for _ in 0..50 {
            sim.act(BasicAction::Forward, &mut rng);
        }
        let nose_x = sim.pose().x_m + robot.footprint.max_x_m;
        assert!(
            nose_x < 4.0 + 5e-3,
            "{kind:?}: pushed through the wall to nose x = {nose_x:.4}"
        );
    }
}

#[test]
fn same_seed_gives_bit_identical_trajectories() {
    let world = common::room(6.0, 6.0);
    for kind in BACKENDS {
        let run = |seed: u64| -> Vec<[u64; 3]> {
            let mut sim = Simulator::new(
                kind.build(&world, &common::robot()).unwrap(),
                common::robot(),
                ActionSpec::default(),
                DynamicsProfile::noisy(),
            );
            sim.reset(Pose2::new(3.0, 3.0, 0.5));
            let mut rng = qnav::rng::stream(seed, qnav::rng::Stream::Dynamics);
            let mut rng_a = qnav::rng::stream(seed, qnav::rng::Stream::Policy);
            (0..300)
                .map(|_| {
                    let a = BasicAction::ALL[rand::Rng::random_range(&mut rng_a, 0..3)];
                    let p = sim.act(a, &mut rng).pose;
                    [p.x_m.to_bits(), p.y_m.to_bits(), p.heading_rad.to_bits()]
                })
                .collect()
        };
        let (a, b, c) = (run(3), run(3), run(4));
        assert_eq!(a, b, "{kind:?}: same seed, different trajectory");
        assert_ne!(a, c, "{kind:?}: different seeds gave the same trajectory");
    }
}

/// A wall 0.115 m from the axle is clear of a round robot 0.2 m across whatever its heading, but
/// inside the 0.141 m reach of the corners of a square robot of the same size: turning on the
/// spot there, only the square one touches it, and every backend says so.
#[test]
fn a_round_robot_turns_on_the_spot_beside_a_wall_where_a_square_one_touches_it() {
    let world = common::room(20.0, 20.0);
    for kind in BACKENDS {
        for round in [true, false] {
            let mut robot = common::robot();
            robot.footprint = qnav::robot::Footprint {
                min_x_m: -0.1,
                max_x_m: 0.1,
                min_y_m: -0.1,
                max_y_m: 0.1,
                round,
            };
            let mut sim = simulator_for(kind, &world, robot.clone());
            sim.reset(Pose2::new(10.0, 0.115, 0.0));
            // Half a turn at 1 rad/s: the square's corner sweeps past the wall at 45 degrees.
            let (l, r) = robot.wheel_speeds(0.0, 1.0);
            let seconds = std::f64::consts::PI;
            let substeps = (seconds / sim.actions().physics_dt_s).ceil() as usize;
            let out = sim.run(
                &WheelCommand {
                    left_radps: l,
                    right_radps: r,
                },
                substeps,
            );
            assert_eq!(out.contact, !round, "{kind:?} round {round}: {out:?}");
            if round {
                assert!(
                    (out.pose.position() - Pose2::new(10.0, 0.115, 0.0).position()).norm()
                        < POSITION_TOL_M,
                    "{kind:?}: the round robot turned in place: {out:?}"
                );
            }
        }
    }
}

/// Drives on a curve to the right for `steps` physics steps, recording every pose.
fn curve_right(backend: &mut dyn qnav::sim::Backend, steps: usize, dt_s: f64) -> Vec<Pose2> {
    let wheels = WheelCommand {
        left_radps: 6.0,
        right_radps: 5.0,
    };
    (0..steps)
        .map(|_| {
            backend.step(&wheels, dt_s);
            backend.pose()
        })
        .collect()
}

/// A reset starts the robot as in a freshly built scene, whatever the previous episode left (here:
/// the robot pressed against the same wall it starts beside). Otherwise a run resumed from its
/// policy file could not continue the uninterrupted run bit for bit: rapier keeps contact pairs
/// with their warm-start impulses, and the full backend its joints' and motors' state.
#[test]
fn a_reset_forgets_the_previous_episode() {
    let world = common::room(3.0, 3.0);
    let robot = qnav::bundled::robot("diffbot").unwrap();
    let dt_s = ActionSpec::default().physics_dt_s;
    // Parallel to the bottom wall, 4 mm from it: the curve to the right presses the robot's side
    // against that wall at once.
    let start = Pose2::new(1.0, 0.004 + robot.footprint.width_m() / 2.0, 0.0);
    for kind in [
        BackendKind::Planar,
        BackendKind::Reference,
        BackendKind::Full,
    ] {
        let mut fresh = kind.build(&world, &robot).unwrap();
        fresh.reset(start);
        let want = curve_right(fresh.as_mut(), 100, dt_s);

        let mut used = kind.build(&world, &robot).unwrap();
        used.reset(start);
        curve_right(used.as_mut(), 100, dt_s);
        assert!(
            used.in_contact(),
            "{kind:?}: the curve should press against the wall"
        );
        used.reset(start);
        let got = curve_right(used.as_mut(), 100, dt_s);
        assert!(
            got.iter().any(|p| (p.x_m - start.x_m).abs() > 1e-2),
            "{kind:?}: the robot should move"
        );
        assert_eq!(
            got, want,
            "{kind:?}: the drive after a reset depends on the previous episode"
        );
    }
}
