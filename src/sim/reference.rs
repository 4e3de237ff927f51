//! The reference backend: an analytic unicycle with exact ray/segment geometry. No physics engine,
//! no floating-point single precision: it is the oracle the physics backends are tested against.

use super::{Backend, WheelCommand};
use crate::geom::{Fan, OrientedBox, P2, Pose2, RayHit, SegmentCaster, V2, wrap_angle};
use crate::robot::{DiffDrive, Footprint};
use crate::world::World;

/// Analytic differential drive among exact wall segments.
pub struct ReferenceBackend {
    /// The walls, for contact and for rays.
    walls: SegmentCaster,
    robot: DiffDrive,
    pose: Pose2,
    contact: bool,
}

impl ReferenceBackend {
    /// A backend with the robot at the world's first start.
    pub fn new(world: &World, robot: &DiffDrive) -> Self {
        let pose = world.first_start();
        Self {
            walls: SegmentCaster::new(world.walls.iter().map(|w| w.segment)),
            robot: robot.clone(),
            pose,
            contact: false,
        }
    }

    fn touches_wall(&self, footprint: &Footprint, pose: &Pose2) -> bool {
        if let Some(r) = footprint.disc_radius_m() {
            let c = pose.transform_point(&footprint.center_in_robot());
            return self
                .walls
                .segments()
                .iter()
                .any(|s| s.distance_to_point(&c) <= r);
        }
        let b: OrientedBox = footprint.at(pose);
        self.walls
            .segments()
            .iter()
            .any(|s| b.intersects_segment(s))
    }
}

/// Exact integration of a unicycle moving at `v_mps` and `omega_radps` for `dt_s`: along a circular
/// arc, or a straight line when the rotation is negligible.
pub fn integrate_unicycle(pose: &Pose2, v_mps: f64, omega_radps: f64, dt_s: f64) -> Pose2 {
    let th = pose.heading_rad;
    let dth = omega_radps * dt_s;
    let (dx, dy) = if dth.abs() < 1e-12 {
        (v_mps * dt_s * th.cos(), v_mps * dt_s * th.sin())
    } else {
        let r = v_mps / omega_radps;
        (
            r * ((th + dth).sin() - th.sin()),
            -r * ((th + dth).cos() - th.cos()),
        )
    };
    Pose2::new(pose.x_m + dx, pose.y_m + dy, wrap_angle(th + dth))
}

impl Backend for ReferenceBackend {
    fn name(&self) -> &'static str {
        "reference"
    }

    fn reset(&mut self, pose: Pose2) {
        self.pose = pose;
        self.contact = false;
    }

    /// A substep whose motion would make the chassis touch a wall is not taken: the robot stays at
    /// its last free pose and reports contact. So the reference never penetrates a wall.
    fn step(&mut self, wheels: &WheelCommand, dt_s: f64) {
        let (v, w) = self
            .robot
            .body_speeds(wheels.left_radps, wheels.right_radps);
        let next = integrate_unicycle(&self.pose, v, w, dt_s);
        if self.touches_wall(&self.robot.footprint, &next) {
            self.contact = true;
        } else {
            self.pose = next;
            self.contact = false;
        }
    }

    fn pose(&self) -> Pose2 {
        self.pose
    }

    fn in_contact(&self) -> bool {
        self.contact
    }

    fn cast_ray(&self, origin: &P2, dir: &V2, max_range_m: f64) -> Option<RayHit> {
        self.walls.cast_ray(origin, dir, max_range_m)
    }

    fn cast_fan(
        &self,
        origin: &P2,
        fan: &Fan<'_>,
        max_range_m: f64,
        out: &mut Vec<Option<RayHit>>,
    ) {
        self.walls.cast_fan(origin, fan, max_range_m, out);
    }
}
