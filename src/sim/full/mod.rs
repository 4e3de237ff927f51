//! The full backend: rapier3d with gravity, the robot built from its URDF by rapier3d-urdf, wheels
//! driven by joint velocity motors, and walls extruded from the wall segments. The robot moves
//! only through wheel-ground friction, so slip, mass and motor limits are real.
//!
//! Only the files of this folder import rapier3d and rapier3d-urdf; glam stops at its edge. The
//! robot's bodies and motors are built in `robot.rs` (and `fixed_links.rs`), the walls and ground
//! in `scene.rs`; each file lists the deliberate choices its code makes.
//!
//! Deliberate choice, for a trap measured on rapier 0.36:
//! - Physics runs at its own 6.25 ms step whatever substep the caller asks for: wheel-ground
//!   contact needs a short step, and the kinematic backends' 250 ms would be far too coarse.
//!   6.25 ms (40 steps to a 250 ms basic action) costs a fifth fewer instructions per training
//!   action than 5 ms, while the straight drive, the arc and the in-place turn stay within 1 cm
//!   and half a degree of the kinematic backends (tests/full_backend.rs); at 10 ms, or with 3
//!   solver iterations at 6.25 ms, the in-place turn and the wheels' recorded turn no longer hold
//!   (measured, issue 34).

mod fixed_links;
mod robot;
mod scene;

use super::rays::Rays;
use super::wall_boxes::WallBoxes;
use super::{Backend, LinkPose, WheelCommand};
use crate::error::{Error, Result};
use crate::geom::{Fan, P2, Pose2, RayHit, V2};
use crate::robot::DiffDrive;
use crate::sim::dynamics::PhysicalParams;
use crate::world::World;
use rapier3d::prelude::*;
use robot::RobotBodies;

/// The physics step, seconds.
pub const PHYSICS_DT_S: f64 = 0.00625;

/// A contact point within this distance of a wall counts as touching, metres (as in `planar`).
pub const CONTACT_DISTANCE_M: f64 = 1e-3;

/// rapier3d backend.
pub struct FullBackend {
    pw: PhysicsWorld,
    robot: RobotBodies,
    params: PhysicalParams,
    sensor_z_m: f64,
    /// The walls for exact level ray casts (see [`FullBackend::use_rapier_rays`]).
    rays: Rays<WallBoxes>,
    /// What the scene is built from, to build it afresh at every reset.
    world: World,
    spec: DiffDrive,
}

/// The 3D scene: walls, ground and the robot's bodies and motors.
fn build_scene(
    world: &World,
    robot: &DiffDrive,
    params: &PhysicalParams,
) -> Result<(PhysicsWorld, RobotBodies)> {
    let mut pw = scene::physics_world(params);
    scene::add_walls(&mut pw, world);
    scene::add_ground(&mut pw, world);
    let bodies = RobotBodies::insert(&mut pw, robot, params)?;
    Ok((pw, bodies))
}

impl FullBackend {
    /// Builds the 3D scene. Fails when the robot has no URDF text or rapier3d-urdf cannot read it.
    pub fn new(world: &World, robot: &DiffDrive, params: &PhysicalParams) -> Result<Self> {
        if robot.urdf.is_empty() {
            return Err(Error::config(
                "backend",
                format!(
                    "robot {} was not read from a URDF; the full backend builds the robot from one",
                    robot.name
                ),
            ));
        }
        let (pw, bodies) = build_scene(world, robot, params)?;
        let mut me = Self {
            pw,
            robot: bodies,
            params: params.clone(),
            sensor_z_m: robot.sensor.z_m,
            rays: Rays::new(WallBoxes::new(world, robot.sensor.z_m)),
            world: world.clone(),
            spec: robot.clone(),
        };
        me.reset(world.first_start());
        Ok(me)
    }

    /// The chassis' height above the ground and its tilt (radians from upright), for checks that
    /// the robot stays on its wheels.
    pub fn chassis_height_and_tilt(&self) -> (f64, f64) {
        match self.pw.bodies.get(self.robot.chassis) {
            Some(rb) => {
                let p = rb.position();
                let up = p.rotation * Vector::Z;
                (
                    f64::from(p.translation.z),
                    f64::from(up.z.clamp(-1.0, 1.0)).acos(),
                )
            }
            None => (f64::NAN, f64::NAN),
        }
    }

    /// Casts rays through rapier3d's scene queries instead of the exact wall-box caster.
    ///
    /// Rays are level at the sensor's height, the walls are static boxes and the robot is never
    /// hit, so a ray's answer is the first crossing of a box outline in the plane: the exact
    /// caster gives rapier's hits (to f32 precision, `tests/full_backend.rs` compares them) at a
    /// fraction of the cost. Rapier's queries stay available for that check.
    pub fn use_rapier_rays(&mut self, on: bool) {
        self.rays.use_engine(on);
    }

    fn rapier_ray(&self, origin: &P2, dir: &V2, max_range_m: f64) -> Option<RayHit> {
        scene::wall_ray(&self.pw, origin, dir, max_range_m, self.sensor_z_m)
    }

    fn drive(&mut self, left_radps: f64, right_radps: f64) {
        self.robot.drive(
            &mut self.pw.impulse_joints,
            left_radps,
            right_radps,
            &self.params,
        );
    }
}

impl Backend for FullBackend {
    fn name(&self) -> &'static str {
        "full"
    }

    /// The wheels' link frames relative to the planar robot frame: they carry the chassis' tilt
    /// and bounce and the wheels' spin, slip included.
    fn link_poses(&self) -> Vec<LinkPose> {
        let p = self.pose();
        let robot = Pose::from_parts(
            Vector::new(p.x_m as Real, p.y_m as Real, 0.0),
            Rotation::from_rotation_z(p.heading_rad as Real),
        );
        self.robot
            .wheel_bodies
            .iter()
            .filter_map(|(link, h)| {
                let rel = robot.inv_mul(self.pw.bodies.get(*h)?.position());
                let (t, q) = (rel.translation, rel.rotation);
                Some(LinkPose {
                    link: link.clone(),
                    translation_m: [t.x, t.y, t.z].map(f64::from),
                    rotation_xyzw: [q.x, q.y, q.z, q.w].map(f64::from),
                })
            })
            .collect()
    }

    fn reset(&mut self, pose: Pose2) {
        // A fresh scene: rapier keeps contacts, warm-start impulses, joint and motor state, so a
        // robot reset in the old scene would carry the previous episode's wheel spin and wall
        // contact into the next, and a resumed run could not continue the uninterrupted one bit
        // for bit. The same inputs built this scene once already, so a rebuild cannot fail; if it
        // ever did, the old scene is reset in place rather than giving up the run.
        if let Ok((pw, bodies)) = build_scene(&self.world, &self.spec, &self.params) {
            self.pw = pw;
            self.robot = bodies;
        }
        // Half a millimetre up, so that the wheels do not start inside the ground.
        let robot = Pose::from_parts(
            Vector::new(pose.x_m as Real, pose.y_m as Real, 5e-4),
            Rotation::from_rotation_z(pose.heading_rad as Real),
        );
        for (h, rel) in &self.robot.bodies {
            if let Some(rb) = self.pw.bodies.get_mut(*h) {
                rb.set_position(robot * *rel, true);
                rb.set_linvel(Vector::ZERO, true);
                rb.set_angvel(Vector::ZERO, true);
            }
        }
        self.drive(0.0, 0.0);
        // Ray casts right after a reset need a filled broad phase. Collision detection alone
        // consumes the bodies' change flags, and bodies the physics pipeline has not seen change
        // are never put into its islands (they would not move): flag them again.
        self.pw.detect_collisions(&(), &());
        for (h, _) in &self.robot.bodies {
            if let Some(rb) = self.pw.bodies.get_mut(*h) {
                rb.set_linvel(Vector::ZERO, true);
            }
        }
    }

    fn step(&mut self, wheels: &WheelCommand, dt_s: f64) {
        self.drive(wheels.left_radps, wheels.right_radps);
        let n = (dt_s / PHYSICS_DT_S).round().max(1.0) as usize;
        self.pw.integration_parameters.dt = (dt_s / n as f64) as Real;
        for _ in 0..n {
            self.pw.step();
        }
    }

    fn pose(&self) -> Pose2 {
        match self.pw.bodies.get(self.robot.chassis) {
            Some(rb) => {
                let robot = *rb.position() * self.robot.chassis_in_robot.inverse();
                let fwd = robot.rotation * Vector::X;
                Pose2::new(
                    f64::from(robot.translation.x),
                    f64::from(robot.translation.y),
                    f64::from(fwd.y).atan2(f64::from(fwd.x)),
                )
            }
            None => Pose2::new(f64::NAN, f64::NAN, f64::NAN),
        }
    }

    /// The chassis (any non-wheel collider) has a contact point within [`CONTACT_DISTANCE_M`] of a
    /// wall collider in rapier's contact graph. Ground contacts (the caster) do not count.
    fn in_contact(&self) -> bool {
        self.robot.chassis_colliders.iter().any(|c| {
            self.pw.narrow_phase.contact_pairs_with(*c).any(|pair| {
                let other = if pair.collider1 == *c {
                    pair.collider2
                } else {
                    pair.collider1
                };
                let wall = self.pw.colliders.get(other).is_some_and(scene::is_wall);
                wall && pair
                    .manifolds()
                    .iter()
                    .flat_map(|m| m.points.iter())
                    .any(|p| f64::from(p.dist) <= CONTACT_DISTANCE_M)
            })
        })
    }

    /// Rays run level at the sensor frame's height: a wall lower than the sensor is not seen.
    fn cast_ray(&self, origin: &P2, dir: &V2, max_range_m: f64) -> Option<RayHit> {
        self.rays
            .cast_ray(origin, dir, max_range_m, |o, d, r| self.rapier_ray(o, d, r))
    }

    fn cast_fan(
        &self,
        origin: &P2,
        fan: &Fan<'_>,
        max_range_m: f64,
        out: &mut Vec<Option<RayHit>>,
    ) {
        self.rays
            .cast_fan(origin, fan, max_range_m, out, |o, d, r| {
                self.rapier_ray(o, d, r)
            });
    }
}
