//! The full backend: rapier3d with gravity, the robot built from its URDF by rapier3d-urdf, wheels
//! driven by joint velocity motors, and walls extruded from the wall segments. The robot moves
//! only through wheel-ground friction, so slip, mass and motor limits are real.
//!
//! This is the only file that imports rapier3d and rapier3d-urdf; glam stops at its edge.
//!
//! Deliberate choices, each for a trap measured on rapier 0.36:
//! - The URDF loader squeezes a frame-only root (`base_footprint`) away and then forces the body
//!   under it to `Fixed`, whatever `make_roots_fixed` says: the robot could not move. Every link
//!   body is set back to `Dynamic` before insertion.
//! - `package://` meshes are dropped silently by the loader: collisions come from primitives
//!   (the URDF reader in `robot/urdf.rs` refuses a chassis with only mesh collisions) and visual
//!   shapes are never turned into colliders.
//! - The loader creates no motors. Each wheel joint gets a force-based velocity motor: the default
//!   acceleration-based model scales its gain by the light wheel's inertia and cannot turn the
//!   robot.
//! - Impulse joints, not multibody joints: multibody steps cost about 2.6 times as much, and a
//!   robot of a few rigid links does not drift apart at 5 ms steps. Links hung by fixed joints
//!   (the caster) are folded into their parent body: 16 % fewer instructions per step.
//! - The ground stays a box: a half-space is cheaper but its line contacts with the wheel
//!   cylinders turn the robot 0.8 % faster than commanded on the spot.
//! - Physics runs at its own 5 ms step whatever substep the caller asks for: wheel-ground contact
//!   needs it, and the kinematic backends' 250 ms would be far too coarse.

use super::wall_boxes::WallBoxes;
use super::{Backend, WheelCommand};
use crate::error::{Error, Result};
use crate::geom::{P2, Pose2, V2};
use crate::robot::DiffDrive;
use crate::sim::dynamics::PhysicalParams;
use crate::world::fan::Fan;
use crate::world::{RayHit, World};
use rapier3d::prelude::*;
use rapier3d_urdf::{UrdfLoaderOptions, UrdfRobot};
use std::path::Path;

/// Collider tags in `user_data`: walls carry their index, the ground and the robot these.
const GROUND_TAG: u128 = u128::MAX - 1;
const ROBOT_TAG: u128 = u128::MAX;

/// Collision groups: the ground, the walls, the robot's parts that stand on the ground and the
/// rest of its body.
const GROUND: Group = Group::GROUP_1;
const WALLS: Group = Group::GROUP_2;
const STANDS_ON: Group = Group::GROUP_3;
const BODY: Group = Group::GROUP_4;

/// The physics step, seconds.
pub const PHYSICS_DT_S: f64 = 0.005;

/// A contact point within this distance of a wall counts as touching, metres (as in `planar`).
pub const CONTACT_DISTANCE_M: f64 = 1e-3;

struct Wheel {
    joint: ImpulseJointHandle,
    /// +1 if positive joint speed drives the robot forward, -1 if the axis points the other way.
    sign: f32,
}

/// rapier3d backend.
pub struct FullBackend {
    pw: PhysicsWorld,
    /// Each robot body and its pose in the robot frame at rest.
    bodies: Vec<(RigidBodyHandle, Pose)>,
    chassis: RigidBodyHandle,
    /// The chassis body's pose in the robot frame.
    chassis_in_robot: Pose,
    chassis_colliders: Vec<ColliderHandle>,
    /// The wheel links' bodies by URDF link name, for recordings.
    wheel_bodies: Vec<(String, RigidBodyHandle)>,
    left: Wheel,
    right: Wheel,
    params: PhysicalParams,
    sensor_z_m: f64,
    /// The walls for exact level ray casts (see [`FullBackend::use_rapier_rays`]).
    walls: WallBoxes,
    rapier_rays: bool,
}

impl FullBackend {
    /// Builds the 3D scene. Fails when the robot has no URDF text or rapier3d-urdf cannot read it.
    pub fn new(world: &World, robot: &DiffDrive, params: &PhysicalParams) -> Result<Self> {
        if robot.urdf.is_empty() {
            return Err(Error::usage(
                "--backend full",
                format!(
                    "robot {} was not read from a URDF; the full backend builds the robot from one",
                    robot.name
                ),
            ));
        }
        let mut pw = PhysicsWorld::new();
        pw.gravity = Vector::new(0.0, 0.0, -9.81);
        pw.integration_parameters.dt = PHYSICS_DT_S as Real;
        // Manifold distances decide contact; with recycling they go stale while bodies touch.
        pw.integration_parameters.contact_recycling = false;
        pw.integration_parameters.num_solver_iterations = params.solver_iterations.max(1);
        add_walls(&mut pw, world);

        let options = UrdfLoaderOptions {
            create_colliders_from_visual_shapes: false,
            make_roots_fixed: false,
            // A resting robot would fall asleep and ignore its motors.
            rigid_body_blueprint: RigidBodyBuilder::dynamic().can_sleep(false),
            ..UrdfLoaderOptions::default()
        };
        let (mut urdf, desc) =
            UrdfRobot::from_str(&robot.urdf, options, Path::new(".")).map_err(|e| {
                Error::usage(
                    "--robot",
                    format!("rapier3d-urdf could not build {}: {e}", robot.name),
                )
            })?;
        let link_name = |i: usize| {
            desc.links
                .get(urdf.links[i].urdf_link_index)
                .map(|l| l.name.clone())
                .unwrap_or_default()
        };
        let names: Vec<String> = (0..urdf.links.len()).map(link_name).collect();
        let joint_names: Vec<String> = urdf
            .joints
            .iter()
            .map(|j| {
                desc.joints
                    .get(j.urdf_joint_index)
                    .map(|x| x.name.clone())
                    .unwrap_or_default()
            })
            .collect();
        let child_of = |joint: &str| {
            desc.joints
                .iter()
                .find(|j| j.name == joint)
                .map(|j| j.child.link.clone())
        };
        let (left_link, right_link) = (
            child_of(&robot.left_wheel_joint),
            child_of(&robot.right_wheel_joint),
        );
        let wheel_links: Vec<String> = [left_link.clone(), right_link.clone()]
            .into_iter()
            .flatten()
            .collect();
        let chassis_index = names
            .iter()
            .position(|n| *n == robot.base_link)
            .ok_or_else(|| {
                Error::usage(
                    "--robot",
                    format!("rapier3d-urdf dropped the base link {}", robot.base_link),
                )
            })?;
        let mut wheel_sign = |name: &str| -> Result<(usize, f32)> {
            let j = joint_names.iter().position(|n| n == name).ok_or_else(|| {
                Error::usage(
                    "--robot",
                    format!("rapier3d-urdf dropped wheel joint {name}"),
                )
            })?;
            // The joint's free axis is its local AngX, given in the parent (chassis) frame.
            let axis = urdf.joints[j].joint.local_frame1.rotation * Vector::X;
            let ok = urdf.joints[j].link1 == chassis_index;
            if !ok {
                return Err(Error::usage(
                    "--robot",
                    format!("wheel joint {name} is not attached to {}", robot.base_link),
                ));
            }
            let sign = if axis.y >= 0.0 { 1.0 } else { -1.0 };
            // Motors are added here: the loader creates none.
            let data = &mut urdf.joints[j].joint;
            data.set_motor_model(JointAxis::AngX, MotorModel::ForceBased);
            data.set_motor_velocity(JointAxis::AngX, 0.0, params.motor_gain as Real);
            data.set_motor_max_force(JointAxis::AngX, params.motor_max_torque_nm as Real);
            Ok((j, sign))
        };
        let (lj, ls) = wheel_sign(&robot.left_wheel_joint)?;
        let (rj, rs) = wheel_sign(&robot.right_wheel_joint)?;

        // Robot frame at rest: under the axle midpoint, on the ground, facing the chassis' x.
        let anchor = |j: usize| {
            let link1 = urdf.joints[j].link1;
            urdf.links[link1]
                .body
                .position()
                .transform_point(urdf.joints[j].joint.local_frame1.translation)
        };
        let mid = 0.5 * (anchor(lj) + anchor(rj));
        let chassis_pose = *urdf.links[chassis_index].body.position();
        let fwd = chassis_pose.rotation * Vector::X;
        let yaw = fwd.y.atan2(fwd.x);
        let ground_z = mid.z - robot.wheel_radius_m as Real;
        let robot_rest = Pose::from_parts(
            Vector::new(mid.x, mid.y, ground_z),
            Rotation::from_rotation_z(yaw),
        );

        for (i, link) in urdf.links.iter_mut().enumerate() {
            // The squeeze of a frame-only root leaves the body under it Fixed (see the file doc).
            link.body.set_body_type(RigidBodyType::Dynamic, false);
            scale_mass(&mut link.body, params.mass_scale, params.inertia_scale);
            let wheel = wheel_links.contains(&names[i]);
            for c in &mut link.colliders {
                let friction = if Some(&names[i]) == left_link.as_ref() {
                    params.wheel_friction_left
                } else if Some(&names[i]) == right_link.as_ref() {
                    params.wheel_friction_right
                } else {
                    params.caster_friction
                };
                c.collider.set_friction(friction as Real);
                c.collider
                    .set_friction_combine_rule(CoefficientCombineRule::Min);
                c.collider.user_data = ROBOT_TAG;
                if !wheel {
                    c.collider.set_active_events(ActiveEvents::COLLISION_EVENTS);
                }
                // What the robot stands on (the parts within 5 mm of the ground at rest: wheels,
                // caster) only meets the ground, the rest only the walls. Pairs that can never
                // matter (the chassis over the floor, a wheel beside a wall it sits inside the
                // footprint of) are then never computed.
                let pose = *link.body.position() * *c.collider.position();
                let bottom = c.collider.shape().compute_aabb(&pose).mins.z - ground_z;
                c.collider.set_collision_groups(if bottom <= 5e-3 {
                    InteractionGroups::new(STANDS_ON, GROUND, InteractionTestMode::And)
                } else {
                    InteractionGroups::new(BODY, WALLS, InteractionTestMode::And)
                });
            }
        }
        let inserted = insert_merging_fixed_links(urdf, &mut pw);
        let mut bodies = Vec::new();
        for (l, &h) in inserted.link_body.iter().enumerate() {
            // Each body once: merged links share their representative's.
            if inserted.link_body[..l].contains(&h) {
                continue;
            }
            if let Some(rb) = pw.bodies.get_mut(h) {
                rb.enable_ccd(false);
                bodies.push((h, robot_rest.inv_mul(rb.position())));
            }
        }
        let mut chassis_colliders = Vec::new();
        for (i, cs) in inserted.link_colliders.iter().enumerate() {
            if !wheel_links.contains(&names[i]) {
                chassis_colliders.extend(cs.iter().copied());
            }
        }
        let chassis = inserted.link_body[chassis_index];
        let wheel_bodies: Vec<(String, RigidBodyHandle)> = names
            .iter()
            .zip(&inserted.link_body)
            .filter(|(n, _)| wheel_links.contains(n))
            .map(|(n, h)| (n.clone(), *h))
            .collect();
        let chassis_pose = pw
            .bodies
            .get(chassis)
            .map_or(chassis_pose, |rb| *rb.position());
        let (Some(left_joint), Some(right_joint)) = (inserted.joint[lj], inserted.joint[rj]) else {
            return Err(Error::usage(
                "--robot",
                "a wheel joint was merged away as a fixed joint".to_owned(),
            ));
        };
        let chassis_in_robot = robot_rest.inv_mul(&chassis_pose);
        let mut me = Self {
            pw,
            bodies,
            chassis,
            chassis_in_robot,
            chassis_colliders,
            wheel_bodies,
            left: Wheel {
                joint: left_joint,
                sign: ls,
            },
            right: Wheel {
                joint: right_joint,
                sign: rs,
            },
            params: params.clone(),
            sensor_z_m: robot.sensor.z_m,
            walls: WallBoxes::new(world),
            rapier_rays: false,
        };
        let start = world.first_start();
        me.reset(start);
        Ok(me)
    }

    /// The chassis' height above the ground and its tilt (radians from upright), for checks that
    /// the robot stays on its wheels.
    pub fn chassis_height_and_tilt(&self) -> (f64, f64) {
        match self.pw.bodies.get(self.chassis) {
            Some(rb) => {
                let p = rb.position();
                let up = p.rotation * Vector::Z;
                (
                    p.translation.z as f64,
                    (up.z.clamp(-1.0, 1.0) as f64).acos(),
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
        self.rapier_rays = on;
    }

    fn rapier_ray(&self, origin: &P2, dir: &V2, max_range_m: f64) -> Option<RayHit> {
        let not_ground = |_h: ColliderHandle, c: &Collider| c.user_data < GROUND_TAG;
        let qp = self.pw.broad_phase.as_query_pipeline(
            self.pw.narrow_phase.query_dispatcher(),
            &self.pw.bodies,
            &self.pw.colliders,
            QueryFilter::only_fixed().predicate(&not_ground),
        );
        let ray = Ray::new(
            Vector::new(origin.x as Real, origin.y as Real, self.sensor_z_m as Real),
            Vector::new(dir.x as Real, dir.y as Real, 0.0),
        );
        let (h, toi) = qp.cast_ray(&ray, max_range_m as Real, true)?;
        let c = self.pw.colliders.get(h)?;
        (c.user_data < GROUND_TAG).then_some(RayHit {
            distance_m: toi as f64,
            wall: c.user_data as usize,
        })
    }

    /// Sets a wheel's motor target.
    fn drive(&mut self, left_radps: f64, right_radps: f64) {
        // The controller's wheel model is off by the radius error: it asks for the speed its
        // model needs, and the true (larger or smaller) wheel turns at it.
        let k = 1.0 / (1.0 + self.params.wheel_radius_error_frac);
        let gain = self.params.motor_gain as Real;
        for (w, target) in [(&self.left, left_radps), (&self.right, right_radps)] {
            if let Some(j) = self.pw.impulse_joints.get_mut(w.joint, true) {
                j.data
                    .set_motor_velocity(JointAxis::AngX, w.sign * (target * k) as Real, gain);
            }
        }
    }
}

/// The robot as inserted: per URDF-loader link its body (shared by links merged through fixed
/// joints) and its own colliders, per loader joint its handle (`None` when merged away).
struct Inserted {
    link_body: Vec<RigidBodyHandle>,
    link_colliders: Vec<Vec<ColliderHandle>>,
    joint: Vec<Option<ImpulseJointHandle>>,
}

/// Inserts the robot, with every link hung from its parent by a fixed joint folded into the
/// parent's body: its colliders are re-attached there and its mass added. A fixed joint costs as
/// much to solve as a wheel's revolute one and does nothing a rigid body does not do exactly
/// (the diffbot's caster alone was a third of the joint work).
fn insert_merging_fixed_links(urdf: UrdfRobot, pw: &mut PhysicsWorld) -> Inserted {
    let n = urdf.links.len();
    let mut fixed_parent: Vec<Option<usize>> = vec![None; n];
    for j in &urdf.joints {
        if j.joint.locked_axes == JointAxesMask::LOCKED_FIXED_AXES && j.link1 != j.link2 {
            fixed_parent[j.link2] = Some(j.link1);
        }
    }
    // A link's representative: the first ancestor not hung by a fixed joint (bounded, in case
    // of a malformed cycle).
    let rep = |mut l: usize| {
        for _ in 0..n {
            match fixed_parent[l] {
                Some(p) => l = p,
                None => break,
            }
        }
        l
    };
    let reps: Vec<usize> = (0..n).map(rep).collect();
    let rest: Vec<Pose> = urdf.links.iter().map(|l| *l.body.position()).collect();
    let mut links: Vec<Option<rapier3d_urdf::UrdfLink>> =
        urdf.links.into_iter().map(Some).collect();
    // Fold each merged link's mass into its representative, in the representative's frame.
    for l in 0..n {
        let r = reps[l];
        if r == l {
            continue;
        }
        let rel = rest[r].inv_mul(&rest[l]);
        let child = links[l].as_ref().and_then(|x| local_mass(&x.body));
        if let (Some(mp), Some(parent)) = (child, links[r].as_mut()) {
            let sum = local_mass(&parent.body).unwrap_or_default() + mp.transform_by(&rel);
            parent.body.set_additional_mass_properties(sum, false);
        }
    }
    let mut body_of: Vec<Option<RigidBodyHandle>> = vec![None; n];
    for l in 0..n {
        if reps[l] == l
            && let Some(link) = links[l].as_mut()
        {
            let body = std::mem::replace(&mut link.body, RigidBodyBuilder::fixed().build());
            body_of[l] = Some(pw.bodies.insert(body));
        }
    }
    let link_body: Vec<RigidBodyHandle> = (0..n)
        .map(|l| body_of[reps[l]].unwrap_or_else(RigidBodyHandle::invalid))
        .collect();
    let mut link_colliders = vec![Vec::new(); n];
    for l in 0..n {
        let r = reps[l];
        let rel = rest[r].inv_mul(&rest[l]);
        let Some(link) = links[l].take() else {
            continue;
        };
        for c in link.colliders {
            let mut collider = c.collider;
            // Before insertion a collider's position is its pose in its own link's frame.
            collider.set_position(rel * *collider.position());
            link_colliders[l].push(pw.colliders.insert_with_parent(
                collider,
                link_body[l],
                &mut pw.bodies,
            ));
        }
    }
    let joint = urdf
        .joints
        .into_iter()
        .map(|j| {
            (reps[j.link2] == j.link2).then(|| {
                pw.impulse_joints
                    .insert(link_body[j.link1], link_body[j.link2], j.joint, false)
            })
        })
        .collect();
    Inserted {
        link_body,
        link_colliders,
        joint,
    }
}

/// A body's mass properties as set from its URDF inertial, in its own frame.
fn local_mass(body: &RigidBody) -> Option<MassProperties> {
    match body.mass_properties().additional_local_mprops.as_deref() {
        Some(rapier3d::dynamics::RigidBodyAdditionalMassProps::MassProps(mp)) => Some(*mp),
        _ => None,
    }
}

/// Every wall becomes a static box of the world's height and thickness, lengthened by the thickness
/// so that corners are closed; a ground slab carries friction.
fn add_walls(pw: &mut PhysicsWorld, world: &World) {
    let (h, t) = (world.wall_height_m as Real, world.wall_thickness_m as Real);
    for (i, w) in world.walls.iter().enumerate() {
        let (a, b) = (w.segment.a, w.segment.b);
        let mid = a + (b - a) * 0.5;
        let len = (b - a).norm() as Real;
        let yaw = (b.y - a.y).atan2(b.x - a.x) as Real;
        pw.colliders.insert(
            ColliderBuilder::cuboid(0.5 * len + 0.5 * t, 0.5 * t, 0.5 * h)
                .position(Pose::from_parts(
                    Vector::new(mid.x as Real, mid.y as Real, 0.5 * h),
                    Rotation::from_rotation_z(yaw),
                ))
                .friction(0.3)
                .collision_groups(InteractionGroups::new(
                    WALLS,
                    BODY,
                    InteractionTestMode::And,
                ))
                .user_data(i as u128),
        );
    }
    let (lo, hi) = world.bounds();
    let c = lo + (hi - lo) * 0.5;
    let half = ((hi - lo) * 0.5).map(|v| v as Real + 5.0);
    pw.colliders.insert(
        ColliderBuilder::cuboid(half.x, half.y, 0.5)
            .position(Pose::from_translation(Vector::new(
                c.x as Real,
                c.y as Real,
                -0.5,
            )))
            .friction(1.0)
            .collision_groups(InteractionGroups::new(
                GROUND,
                STANDS_ON,
                InteractionTestMode::And,
            ))
            .user_data(GROUND_TAG),
    );
}

/// Scales a body's URDF mass (and rotational inertia by mass times `inertia_scale`).
fn scale_mass(body: &mut RigidBody, mass_scale: f64, inertia_scale: f64) {
    if mass_scale == 1.0 && inertia_scale == 1.0 {
        return;
    }
    let extra = body
        .mass_properties()
        .additional_local_mprops
        .as_deref()
        .cloned();
    if let Some(rapier3d::dynamics::RigidBodyAdditionalMassProps::MassProps(mut mp)) = extra {
        mp.inv_mass /= mass_scale as Real;
        mp.inv_principal_inertia /= (mass_scale * inertia_scale) as Real;
        body.set_additional_mass_properties(mp, false);
    }
}

impl Backend for FullBackend {
    fn name(&self) -> &'static str {
        "full"
    }

    /// The wheels' link frames relative to the planar robot frame: they carry the chassis' tilt
    /// and bounce and the wheels' spin, slip included.
    fn link_poses(&self) -> Vec<super::LinkPose> {
        let p = self.pose();
        let robot = Pose::from_parts(
            Vector::new(p.x_m as Real, p.y_m as Real, 0.0),
            Rotation::from_rotation_z(p.heading_rad as Real),
        );
        self.wheel_bodies
            .iter()
            .filter_map(|(link, h)| {
                let rel = robot.inv_mul(self.pw.bodies.get(*h)?.position());
                let (t, q) = (rel.translation, rel.rotation);
                Some(super::LinkPose {
                    link: link.clone(),
                    translation_m: [t.x, t.y, t.z].map(f64::from),
                    rotation_xyzw: [q.x, q.y, q.z, q.w].map(f64::from),
                })
            })
            .collect()
    }

    fn reset(&mut self, pose: Pose2) {
        // Half a millimetre up, so that the wheels do not start inside the ground.
        let robot = Pose::from_parts(
            Vector::new(pose.x_m as Real, pose.y_m as Real, 5e-4),
            Rotation::from_rotation_z(pose.heading_rad as Real),
        );
        for (h, rel) in &self.bodies {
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
        for (h, _) in &self.bodies {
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
        match self.pw.bodies.get(self.chassis) {
            Some(rb) => {
                let robot = *rb.position() * self.chassis_in_robot.inverse();
                let fwd = robot.rotation * Vector::X;
                Pose2::new(
                    robot.translation.x as f64,
                    robot.translation.y as f64,
                    (fwd.y as f64).atan2(fwd.x as f64),
                )
            }
            None => Pose2::new(f64::NAN, f64::NAN, f64::NAN),
        }
    }

    /// The chassis (any non-wheel collider) has a contact point within [`CONTACT_DISTANCE_M`] of a
    /// wall collider in rapier's contact graph. Ground contacts (the caster) do not count.
    fn in_contact(&self) -> bool {
        self.chassis_colliders.iter().any(|c| {
            self.pw.narrow_phase.contact_pairs_with(*c).any(|pair| {
                let other = if pair.collider1 == *c {
                    pair.collider2
                } else {
                    pair.collider1
                };
                let wall = self
                    .pw
                    .colliders
                    .get(other)
                    .is_some_and(|o| o.user_data < GROUND_TAG);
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
        if self.rapier_rays {
            self.rapier_ray(origin, dir, max_range_m)
        } else {
            self.walls
                .cast_ray(origin, dir, max_range_m, self.sensor_z_m)
        }
    }

    fn cast_fan(
        &self,
        origin: &P2,
        fan: &Fan<'_>,
        max_range_m: f64,
        out: &mut Vec<Option<RayHit>>,
    ) {
        if self.rapier_rays {
            super::cast_each(fan, out, |d| self.rapier_ray(origin, d, max_range_m));
        } else {
            self.walls
                .cast_fan(origin, fan, max_range_m, self.sensor_z_m, out);
        }
    }
}
