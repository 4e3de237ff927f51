//! Inserting the loader's robot into the physics world, with every link hung by a fixed joint (the
//! caster) folded into its parent's body.
//!
//! Deliberate choice, measured on rapier 0.36: the fold takes 16 % fewer instructions per step
//! ([`insert_merging_fixed_links`] says why a fixed joint is worth removing).

use rapier3d::prelude::*;
use rapier3d_urdf::UrdfRobot;

/// The robot as inserted: per URDF-loader link its body (shared by links merged through fixed
/// joints) and its own colliders, per loader joint its handle (`None` when merged away).
pub(super) struct Inserted {
    pub(super) link_body: Vec<RigidBodyHandle>,
    pub(super) link_colliders: Vec<Vec<ColliderHandle>>,
    pub(super) joint: Vec<Option<ImpulseJointHandle>>,
}

/// Inserts the robot, with every link hung from its parent by a fixed joint folded into the
/// parent's body: its colliders are re-attached there and its mass added. A fixed joint costs as
/// much to solve as a wheel's revolute one and does nothing a rigid body does not do exactly
/// (the diffbot's caster alone was a third of the joint work).
pub(super) fn insert_merging_fixed_links(urdf: UrdfRobot, pw: &mut PhysicsWorld) -> Inserted {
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
