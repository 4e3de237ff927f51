//! Bug: in the full backend the robot did not move at all, not even under gravity.
//! Cause: `reset` runs rapier's collision-only pass to fill the broad phase for the first ray
//! casts. That pass consumes the bodies' change flags, and bodies the physics pipeline never sees
//! change are never put into its islands, so they are never integrated.
//! Fix: after the pass, `reset` flags every robot body again (`set_linvel(0)`, waking it).

use qnav::geom::Pose2;
use qnav::sim::{Backend, DynamicsProfile, WheelCommand, full::FullBackend};

#[test]
fn the_robot_moves_after_every_reset() {
    let world = qnav::bundled::world("office").unwrap();
    let robot = qnav::bundled::robot("diffbot").unwrap();
    let mut b = FullBackend::new(&world, &robot, &DynamicsProfile::ideal().physics).unwrap();
    for start in [world.starts[0], Pose2::new(7.5, 0.6, 0.0)] {
        b.reset(start);
        for _ in 0..200 {
            b.step(
                &WheelCommand {
                    left_radps: 5.0,
                    right_radps: 5.0,
                },
                0.005,
            );
        }
        let moved = (b.pose().position() - start.position()).norm();
        // 1 s at 5 rad/s on 0.033 m wheels: 0.165 m less the spin-up.
        assert!(moved > 0.14, "moved {moved} m from {start:?} after a reset");
    }
}
