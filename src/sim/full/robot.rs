//! The robot in the full backend: its bodies built from its URDF by rapier3d-urdf, with a velocity
//! motor on each wheel joint.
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
//!   robot of a few rigid links does not drift apart at 6.25 ms steps. Links hung by fixed joints
//!   (the caster) are folded into their parent body ([`super::fixed_links`]).

use super::fixed_links::insert_merging_fixed_links;
use super::scene::{ROBOT_TAG, robot_part_groups};
use crate::error::{Error, Result};
use crate::robot::DiffDrive;
use crate::sim::dynamics::PhysicalParams;
use rapier3d::prelude::*;
use rapier3d_urdf::{UrdfLoaderOptions, UrdfRobot};
use std::path::Path;

struct Wheel {
    joint: ImpulseJointHandle,
    /// +1 if positive joint speed drives the robot forward, -1 if the axis points the other way.
    sign: f32,
}

/// The robot as inserted into the physics world.
pub(super) struct RobotBodies {
    /// Each robot body and its pose in the robot frame at rest.
    pub(super) bodies: Vec<(RigidBodyHandle, Pose)>,
    pub(super) chassis: RigidBodyHandle,
    /// The chassis body's pose in the robot frame.
    pub(super) chassis_in_robot: Pose,
    pub(super) chassis_colliders: Vec<ColliderHandle>,
    /// The wheel links' bodies by URDF link name, for recordings.
    pub(super) wheel_bodies: Vec<(String, RigidBodyHandle)>,
    left: Wheel,
    right: Wheel,
}

/// URDF names of the loader's links and joints, and which links are the wheels.
struct Names {
    /// Per loader link.
    links: Vec<String>,
    /// Per loader joint.
    joints: Vec<String>,
    /// The child links of the wheel joints, when the URDF has those joints.
    left_wheel: Option<String>,
    right_wheel: Option<String>,
}

impl Names {
    fn is_wheel(&self, link: &str) -> bool {
        [&self.left_wheel, &self.right_wheel]
            .into_iter()
            .flatten()
            .any(|w| w == link)
    }

    /// Friction of a link's colliders on the ground.
    fn friction(&self, link: &str, params: &PhysicalParams) -> f64 {
        if self.left_wheel.as_deref() == Some(link) {
            params.wheel_friction_left
        } else if self.right_wheel.as_deref() == Some(link) {
            params.wheel_friction_right
        } else {
            params.caster_friction
        }
    }
}

impl RobotBodies {
    /// Builds the robot from its URDF and inserts it into `pw`, at rest in its own frame (moved
    /// to a pose by the backend's reset).
    pub(super) fn insert(
        pw: &mut PhysicsWorld,
        robot: &DiffDrive,
        params: &PhysicalParams,
    ) -> Result<Self> {
        let (mut urdf, desc) = load_urdf(robot)?;
        let names = names(&urdf, &desc, robot);
        let chassis_index = names
            .links
            .iter()
            .position(|n| *n == robot.base_link)
            .ok_or_else(|| {
                Error::config(
                    "robot",
                    format!("rapier3d-urdf dropped the base link {}", robot.base_link),
                )
            })?;
        let (lj, ls) = add_wheel_motor(
            &mut urdf,
            &names,
            &robot.left_wheel_joint,
            chassis_index,
            robot,
            params,
        )?;
        let (rj, rs) = add_wheel_motor(
            &mut urdf,
            &names,
            &robot.right_wheel_joint,
            chassis_index,
            robot,
            params,
        )?;
        let (robot_rest, ground_z) = rest_frame(&urdf, lj, rj, chassis_index, robot.wheel_radius_m);
        let chassis_pose = *urdf.links[chassis_index].body.position();
        prepare_links(&mut urdf, &names, ground_z, params);
        let inserted = insert_merging_fixed_links(urdf, pw);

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
            if !names.is_wheel(&names.links[i]) {
                chassis_colliders.extend(cs.iter().copied());
            }
        }
        let chassis = inserted.link_body[chassis_index];
        let wheel_bodies: Vec<(String, RigidBodyHandle)> = names
            .links
            .iter()
            .zip(&inserted.link_body)
            .filter(|(n, _)| names.is_wheel(n))
            .map(|(n, h)| (n.clone(), *h))
            .collect();
        let chassis_pose = pw
            .bodies
            .get(chassis)
            .map_or(chassis_pose, |rb| *rb.position());
        let (Some(left_joint), Some(right_joint)) = (inserted.joint[lj], inserted.joint[rj]) else {
            return Err(Error::config(
                "robot",
                "a wheel joint was merged away as a fixed joint".to_owned(),
            ));
        };
        Ok(Self {
            bodies,
            chassis,
            chassis_in_robot: robot_rest.inv_mul(&chassis_pose),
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
        })
    }

    /// Sets the wheel motors' targets.
    pub(super) fn drive(
        &self,
        joints: &mut ImpulseJointSet,
        left_radps: f64,
        right_radps: f64,
        params: &PhysicalParams,
    ) {
        // The controller's wheel model is off by the radius error: it asks for the speed its
        // model needs, and the true (larger or smaller) wheel turns at it.
        let k = 1.0 / (1.0 + params.wheel_radius_error_frac);
        let gain = params.motor_gain as Real;
        for (w, target) in [(&self.left, left_radps), (&self.right, right_radps)] {
            if let Some(j) = joints.get_mut(w.joint, true) {
                j.data
                    .set_motor_velocity(JointAxis::AngX, w.sign * (target * k) as Real, gain);
            }
        }
    }
}

/// The loader's robot and the URDF it read.
fn load_urdf(robot: &DiffDrive) -> Result<(UrdfRobot, urdf_rs::Robot)> {
    let options = UrdfLoaderOptions {
        create_colliders_from_visual_shapes: false,
        make_roots_fixed: false,
        // A resting robot would fall asleep and ignore its motors.
        rigid_body_blueprint: RigidBodyBuilder::dynamic().can_sleep(false),
        ..UrdfLoaderOptions::default()
    };
    UrdfRobot::from_str(&robot.urdf, options, Path::new(".")).map_err(|e| {
        Error::config(
            "robot",
            format!("rapier3d-urdf could not build {}: {e}", robot.name),
        )
    })
}

fn names(urdf: &UrdfRobot, desc: &urdf_rs::Robot, robot: &DiffDrive) -> Names {
    let link_name = |i: usize| {
        desc.links
            .get(urdf.links[i].urdf_link_index)
            .map(|l| l.name.clone())
            .unwrap_or_default()
    };
    let joints = urdf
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
    Names {
        links: (0..urdf.links.len()).map(link_name).collect(),
        joints,
        left_wheel: child_of(&robot.left_wheel_joint),
        right_wheel: child_of(&robot.right_wheel_joint),
    }
}

/// Gives the wheel joint `name` its motor (the loader creates none); returns the joint's index
/// and the sign that turns the robot forward.
fn add_wheel_motor(
    urdf: &mut UrdfRobot,
    names: &Names,
    name: &str,
    chassis_index: usize,
    robot: &DiffDrive,
    params: &PhysicalParams,
) -> Result<(usize, f32)> {
    let j = names.joints.iter().position(|n| n == name).ok_or_else(|| {
        Error::config("robot", format!("rapier3d-urdf dropped wheel joint {name}"))
    })?;
    // The joint's free axis is its local AngX, given in the parent (chassis) frame.
    let axis = urdf.joints[j].joint.local_frame1.rotation * Vector::X;
    if urdf.joints[j].link1 != chassis_index {
        return Err(Error::config(
            "robot",
            format!("wheel joint {name} is not attached to {}", robot.base_link),
        ));
    }
    let sign = if axis.y >= 0.0 { 1.0 } else { -1.0 };
    let data = &mut urdf.joints[j].joint;
    data.set_motor_model(JointAxis::AngX, MotorModel::ForceBased);
    data.set_motor_velocity(JointAxis::AngX, 0.0, params.motor_gain as Real);
    data.set_motor_max_force(JointAxis::AngX, params.motor_max_torque_nm as Real);
    Ok((j, sign))
}

/// The robot frame at rest, in the loader's frame: under the axle midpoint, on the ground, facing
/// the chassis' x; and the ground's height in that frame.
fn rest_frame(
    urdf: &UrdfRobot,
    left_joint: usize,
    right_joint: usize,
    chassis_index: usize,
    wheel_radius_m: f64,
) -> (Pose, Real) {
    let anchor = |j: usize| {
        let link1 = urdf.joints[j].link1;
        urdf.links[link1]
            .body
            .position()
            .transform_point(urdf.joints[j].joint.local_frame1.translation)
    };
    let mid = 0.5 * (anchor(left_joint) + anchor(right_joint));
    let chassis_pose = *urdf.links[chassis_index].body.position();
    let fwd = chassis_pose.rotation * Vector::X;
    let yaw = fwd.y.atan2(fwd.x);
    let ground_z = mid.z - wheel_radius_m as Real;
    let rest = Pose::from_parts(
        Vector::new(mid.x, mid.y, ground_z),
        Rotation::from_rotation_z(yaw),
    );
    (rest, ground_z)
}

/// Readies every link for insertion: dynamic, its mass scaled, its colliders given friction, tag
/// and collision groups.
fn prepare_links(urdf: &mut UrdfRobot, names: &Names, ground_z: Real, params: &PhysicalParams) {
    for (i, link) in urdf.links.iter_mut().enumerate() {
        // The squeeze of a frame-only root leaves the body under it Fixed (see the file doc).
        link.body.set_body_type(RigidBodyType::Dynamic, false);
        scale_mass(&mut link.body, params.mass_scale, params.inertia_scale);
        let name = &names.links[i];
        let wheel = names.is_wheel(name);
        for c in &mut link.colliders {
            c.collider
                .set_friction(names.friction(name, params) as Real);
            c.collider
                .set_friction_combine_rule(CoefficientCombineRule::Min);
            c.collider.user_data = ROBOT_TAG;
            if !wheel {
                c.collider.set_active_events(ActiveEvents::COLLISION_EVENTS);
            }
            // The robot stands on the parts within 5 mm of the ground at rest.
            let pose = *link.body.position() * *c.collider.position();
            let bottom = c.collider.shape().compute_aabb(&pose).mins.z - ground_z;
            c.collider
                .set_collision_groups(robot_part_groups(bottom <= 5e-3));
        }
    }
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
        .copied();
    if let Some(rapier3d::dynamics::RigidBodyAdditionalMassProps::MassProps(mut mp)) = extra {
        mp.inv_mass /= mass_scale as Real;
        mp.inv_principal_inertia /= (mass_scale * inertia_scale) as Real;
        body.set_additional_mass_properties(mp, false);
    }
}
