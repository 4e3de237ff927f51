//! The full backend's scene: the physics world, the walls extruded to static boxes, the ground
//! slab, and which colliders meet which.
//!
//! Deliberate choice, for a trap measured on rapier 0.36:
//! - The ground stays a box: a half-space is cheaper but its line contacts with the wheel
//!   cylinders turn the robot 0.8 % faster than commanded on the spot.

use super::PHYSICS_DT_S;
use crate::geom::{P2, RayHit, V2};
use crate::sim::dynamics::PhysicalParams;
use crate::world::World;
use rapier3d::prelude::*;

/// Collider tags in `user_data`: walls carry their index, the ground and the robot these.
const GROUND_TAG: u128 = u128::MAX - 1;
pub(super) const ROBOT_TAG: u128 = u128::MAX;

/// Collision groups: the ground, the walls, the robot's parts that stand on the ground and the
/// rest of its body.
const GROUND: Group = Group::GROUP_1;
const WALLS: Group = Group::GROUP_2;
const STANDS_ON: Group = Group::GROUP_3;
const BODY: Group = Group::GROUP_4;

/// An empty world with gravity, stepping at [`PHYSICS_DT_S`].
pub(super) fn physics_world(params: &PhysicalParams) -> PhysicsWorld {
    let mut pw = PhysicsWorld::new();
    pw.gravity = Vector::new(0.0, 0.0, -9.81);
    pw.integration_parameters.dt = PHYSICS_DT_S as Real;
    // Manifold distances decide contact; with recycling they go stale while bodies touch.
    pw.integration_parameters.contact_recycling = false;
    pw.integration_parameters.num_solver_iterations = params.solver_iterations.max(1);
    pw
}

/// Every wall becomes a static box of the world's height and thickness, lengthened by the thickness
/// so that corners are closed.
pub(super) fn add_walls(pw: &mut PhysicsWorld, world: &World) {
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
}

/// A ground slab under the whole world, 5 m beyond it on every side, that carries the friction.
pub(super) fn add_ground(pw: &mut PhysicsWorld, world: &World) {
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

/// What a robot part may collide with. What the robot stands on (wheels, caster) only meets the
/// ground, the rest only the walls: pairs that can never matter (the chassis over the floor, a
/// wheel beside a wall it sits inside the footprint of) are then never computed.
pub(super) fn robot_part_groups(stands_on_ground: bool) -> InteractionGroups {
    if stands_on_ground {
        InteractionGroups::new(STANDS_ON, GROUND, InteractionTestMode::And)
    } else {
        InteractionGroups::new(BODY, WALLS, InteractionTestMode::And)
    }
}

/// Whether a collider is a wall (not the ground, not the robot).
pub(super) fn is_wall(c: &Collider) -> bool {
    c.user_data < GROUND_TAG
}

/// The first wall on a level ray at height `z_m`, by rapier3d's scene query.
pub(super) fn wall_ray(
    pw: &PhysicsWorld,
    origin: &P2,
    dir: &V2,
    max_range_m: f64,
    z_m: f64,
) -> Option<RayHit> {
    let not_ground = |_h: ColliderHandle, c: &Collider| is_wall(c);
    let qp = pw.broad_phase.as_query_pipeline(
        pw.narrow_phase.query_dispatcher(),
        &pw.bodies,
        &pw.colliders,
        QueryFilter::only_fixed().predicate(&not_ground),
    );
    let ray = Ray::new(
        Vector::new(origin.x as Real, origin.y as Real, z_m as Real),
        Vector::new(dir.x as Real, dir.y as Real, 0.0),
    );
    let (h, toi) = qp.cast_ray(&ray, max_range_m as Real, true)?;
    let c = pw.colliders.get(h)?;
    is_wall(c).then_some(RayHit {
        distance_m: f64::from(toi),
        wall: c.user_data as usize,
    })
}
