//! The planar backend: rapier2d seen from above. The robot is one dynamic rigid body with its
//! footprint as collider; walls are static segment colliders. Wheel speeds become body velocities
//! through the differential drive's forward kinematics, and rapier's solver keeps the robot out of
//! the walls. Wall contact comes from rapier's collision events.
//!
//! This is the only file that imports rapier2d; rapier's glam types stop at its edge.

use super::rays::Rays;
use super::{Backend, WheelCommand};
use crate::geom::{Fan, P2, Pose2, RayHit, Segment2, SegmentCaster, V2};
use crate::robot::DiffDrive;
use crate::world::World;
use rapier2d::prelude::*;
use std::sync::Mutex;

/// Marks the robot's collider in `user_data`; walls carry their wall index.
const ROBOT_TAG: u128 = u128::MAX;

/// The chassis counts as touching a wall when a contact point is at most this far apart, metres.
/// rapier reports contacts up to its prediction distance (2 cm) before the shapes touch; this is
/// the gap a real bumper switch would close.
pub const CONTACT_DISTANCE_M: f64 = 1e-3;

/// Counts the robot's wall contacts from rapier's Started/Stopped events.
struct ContactCounter {
    robot: ColliderHandle,
    /// Net number of wall colliders the robot touches (Started minus Stopped).
    touching: Mutex<i64>,
}

impl EventHandler for ContactCounter {
    fn handle_collision_event(
        &self,
        _bodies: &RigidBodySet,
        _colliders: &ColliderSet,
        event: CollisionEvent,
        _contact_pair: Option<&ContactPair>,
    ) {
        let (h1, h2) = (event.collider1(), event.collider2());
        if h1 != self.robot && h2 != self.robot {
            return;
        }
        if let Ok(mut n) = self.touching.lock() {
            *n += if event.started() { 1 } else { -1 };
        }
    }

    fn handle_contact_force_event(
        &self,
        _dt: Real,
        _bodies: &RigidBodySet,
        _colliders: &ColliderSet,
        _contact_pair: &ContactPair,
        _total_force_magnitude: Real,
    ) {
    }

    fn handle_soft_body_tear_event(&self, _soft_bodies: &SoftBodySet, _event: &SoftBodyTearEvent) {}
}

/// rapier2d backend.
pub struct PlanarBackend {
    world: PhysicsWorld,
    robot_body: RigidBodyHandle,
    contacts: ContactCounter,
    robot: DiffDrive,
    /// The walls for exact ray casts (see [`PlanarBackend::use_rapier_rays`]).
    rays: Rays<SegmentCaster>,
    /// The world's walls, to build the scene afresh at every reset.
    walls: Vec<Segment2>,
    /// The footprint grown by [`CONTACT_DISTANCE_M`] (a rounded box: exactly the points within
    /// that distance), and its centre in the robot frame: the contact probe.
    probe: SharedShape,
    probe_center: Vector,
    /// Farthest a footprint point is from the robot origin, metres.
    reach_m: f64,
}

/// Rapier solver iterations per step.
const SOLVER_ITERATIONS: usize = 1;

impl PlanarBackend {
    /// Builds the rapier2d scene for a world and robot, with the robot at the world's first start.
    pub fn new(world: &World, robot: &DiffDrive) -> Self {
        let walls: Vec<Segment2> = world.walls.iter().map(|w| w.segment).collect();
        let (pw, robot_body, robot_collider) = build_scene(&walls, robot);
        let fp = robot.footprint;
        let c = fp.center_in_robot();
        let (l, wd) = (fp.length_m(), fp.width_m());
        let mut me = Self {
            world: pw,
            robot_body,
            contacts: ContactCounter {
                robot: robot_collider,
                touching: Mutex::new(0),
            },
            robot: robot.clone(),
            rays: Rays::new(SegmentCaster::new(walls.iter().copied())),
            walls,
            probe: match fp.disc_radius_m() {
                Some(r) => SharedShape::ball((r + CONTACT_DISTANCE_M) as Real),
                None => SharedShape::round_cuboid(
                    (0.5 * l) as Real,
                    (0.5 * wd) as Real,
                    CONTACT_DISTANCE_M as Real,
                ),
            },
            probe_center: Vector::new(c.x as Real, c.y as Real),
            reach_m: fp.circumradius_m(),
        };
        me.place(world.first_start());
        me
    }

    /// Puts the robot at rest at `pose` in the current scene and counts the walls it touches
    /// there. A teleport must not look like a collision event: contacts are refreshed without the
    /// event handler (this also fills the broad phase that ray casts need before the first step),
    /// then counted from the contact graph.
    fn place(&mut self, pose: Pose2) {
        if let Some(rb) = self.world.bodies.get_mut(self.robot_body) {
            rb.set_position(
                Pose::new(
                    Vector::new(pose.x_m as Real, pose.y_m as Real),
                    pose.heading_rad as Real,
                ),
                true,
            );
            rb.set_linvel(Vector::ZERO, true);
            rb.set_angvel(0.0, true);
        }
        self.world.detect_collisions(&(), &());
        let touching = self
            .world
            .narrow_phase
            .contact_pairs_with(self.contacts.robot)
            .filter(|p| p.has_any_active_contact())
            .count() as i64;
        if let Ok(mut n) = self.contacts.touching.lock() {
            *n = touching;
        }
    }
}

/// The rapier2d scene: static segment walls (their index in `user_data`) and the robot's body and
/// collider, at the origin.
fn build_scene(
    walls: &[Segment2],
    robot: &DiffDrive,
) -> (PhysicsWorld, RigidBodyHandle, ColliderHandle) {
    let mut pw = PhysicsWorld::new();
    // With contact recycling, manifold distances go stale while bodies touch; contact is
    // judged by those distances, so they must be fresh every step.
    pw.integration_parameters.contact_recycling = false;
    // One body among fixed walls: there is no stack or chain for more iterations to converge,
    // only the robot held off at most two walls at a corner, which one pass resolves (the
    // contact tests hold at 1 as at rapier's default 4, for 11% fewer instructions per
    // training step). The spin-rate correction in `step` follows this number.
    pw.integration_parameters.num_solver_iterations = SOLVER_ITERATIONS;
    // Seen from above: no gravity.
    pw.gravity = Vector::ZERO;
    for (i, w) in walls.iter().enumerate() {
        let (a, b) = (w.a, w.b);
        pw.colliders.insert(
            ColliderBuilder::segment(
                Vector::new(a.x as Real, a.y as Real),
                Vector::new(b.x as Real, b.y as Real),
            )
            .user_data(i as u128),
        );
    }
    let fp = robot.footprint;
    let c = fp.center_in_robot();
    // The centre of mass is put at the robot origin (the axle midpoint): rapier integrates the
    // velocity of the centre of mass, and the differential drive's kinematics hold for the axle.
    let (l, wd) = (fp.length_m(), fp.width_m());
    let m = robot.mass_kg.max(1e-3);
    let inertia = m * (l * l + wd * wd) / 12.0 + m * c.coords.norm_squared();
    let body = RigidBodyBuilder::dynamic()
        .can_sleep(false)
        .additional_mass_properties(MassProperties::new(
            Vector::ZERO,
            m as Real,
            inertia as Real,
        ))
        .build();
    let robot_body = pw.bodies.insert(body);
    let collider = match fp.disc_radius_m() {
        Some(r) => ColliderBuilder::ball(r as Real),
        None => ColliderBuilder::cuboid((0.5 * l) as Real, (0.5 * wd) as Real),
    }
    .translation(Vector::new(c.x as Real, c.y as Real))
    .density(0.0)
    .friction(0.0)
    .user_data(ROBOT_TAG)
    .active_events(ActiveEvents::COLLISION_EVENTS);
    let robot_collider = pw
        .colliders
        .insert_with_parent(collider, robot_body, &mut pw.bodies);
    (pw, robot_body, robot_collider)
}

impl PlanarBackend {
    /// Whether a wall is within [`CONTACT_DISTANCE_M`] of the footprint at the current pose.
    fn touches_a_wall(&self) -> bool {
        let Some(rb) = self.world.bodies.get(self.robot_body) else {
            return false;
        };
        let pose = *rb.position() * Pose::from_translation(self.probe_center);
        let qp = self.world.broad_phase.as_query_pipeline(
            self.world.narrow_phase.query_dispatcher(),
            &self.world.bodies,
            &self.world.colliders,
            QueryFilter::only_fixed(),
        );
        qp.intersect_shape(pose, self.probe.as_ref())
            .next()
            .is_some()
    }

    /// Casts rays through rapier's scene queries instead of the exact static-wall caster.
    ///
    /// The walls never move and the robot is excluded from its own rays, so a ray's answer only
    /// depends on the static segments: an exact f64 loop over them gives the same hits as
    /// rapier's BVH query (to f32 precision) in a third of the time (5 us against 15 us for a
    /// 79-ray sweep of the office, `cargo bench --bench sim`). Rapier's queries stay available for
    /// checking that claim (`tests/sensors.rs`).
    pub fn use_rapier_rays(&mut self, on: bool) {
        self.rays.use_engine(on);
    }

    fn rapier_ray(&self, origin: &P2, dir: &V2, max_range_m: f64) -> Option<RayHit> {
        let qp = self.world.broad_phase.as_query_pipeline(
            self.world.narrow_phase.query_dispatcher(),
            &self.world.bodies,
            &self.world.colliders,
            QueryFilter::only_fixed(),
        );
        let ray = Ray::new(
            Vector::new(origin.x as Real, origin.y as Real),
            Vector::new(dir.x as Real, dir.y as Real),
        );
        let (h, toi) = qp.cast_ray(&ray, max_range_m as Real, true)?;
        let wall = self.world.colliders.get(h)?.user_data;
        (wall != ROBOT_TAG).then_some(RayHit {
            distance_m: f64::from(toi),
            wall: wall as usize,
        })
    }
}

impl Backend for PlanarBackend {
    fn name(&self) -> &'static str {
        "planar"
    }

    fn reset(&mut self, pose: Pose2) {
        // A fresh scene: rapier keeps contact pairs, warm-start impulses and the last step's
        // prediction distance, so a reset robot in the old scene would move on from where the
        // previous episode left it, and a run resumed from its policy file could not continue
        // the uninterrupted one bit for bit. Rebuilding a few dozen segments costs microseconds
        // per episode.
        let (pw, robot_body, robot_collider) = build_scene(&self.walls, &self.robot);
        self.world = pw;
        self.robot_body = robot_body;
        self.contacts.robot = robot_collider;
        self.place(pose);
    }

    fn step(&mut self, wheels: &WheelCommand, dt_s: f64) {
        let (v, w) = self
            .robot
            .body_speeds(wheels.left_radps, wheels.right_radps);
        if let Some(rb) = self.world.bodies.get_mut(self.robot_body) {
            let th = f64::from(rb.rotation().angle());
            // Rapier moves the centre of mass (the axle) in a straight line per step. Along the
            // arc's chord (at the mid-step heading, shortened by sinc) that line ends where the
            // unicycle's arc ends, so the pose is exact at every step, whatever its length.
            let half = 0.5 * w * dt_s;
            let mid = th + half;
            let chord = if half.abs() < 1e-9 {
                v
            } else {
                v * half.sin() / half
            };
            rb.set_linvel(
                Vector::new((chord * mid.cos()) as Real, (chord * mid.sin()) as Real),
                true,
            );
            // The solver advances the rotation in `num_solver_iterations` linearised pieces, each
            // turning by atan(angvel * h) instead of angvel * h: ask for the rate whose pieces add
            // up to the commanded turn.
            let n = self
                .world
                .integration_parameters
                .num_solver_iterations
                .max(1) as f64;
            let h = dt_s / n;
            let rate = if (w * h).abs() < 1e-9 {
                w
            } else {
                (w * h).tan() / h
            };
            rb.set_angvel(rate as Real, true);
        }
        // Contacts are predicted up to this distance ahead. It must cover the most a footprint
        // point can move in the step, so that the solver meets every wall before the robot can
        // reach it (no tunnelling, whatever the step) and the collision event opens the contact
        // check in time.
        let travel_m = (v.abs() + w.abs() * self.reach_m) * dt_s;
        self.world
            .integration_parameters
            .normalized_prediction_distance = (travel_m + 0.005).max(0.02) as Real;
        self.world.integration_parameters.dt = dt_s as Real;
        self.world.step_with_events(&(), &self.contacts);
    }

    fn pose(&self) -> Pose2 {
        match self.world.bodies.get(self.robot_body) {
            Some(rb) => {
                let t = rb.translation();
                Pose2::new(
                    f64::from(t.x),
                    f64::from(t.y),
                    f64::from(rb.rotation().angle()),
                )
            }
            None => Pose2::new(f64::NAN, f64::NAN, f64::NAN),
        }
    }

    /// The collision events say whether any wall is within rapier's prediction distance (cheap,
    /// and nothing else is looked at when none is). Then the footprint grown by
    /// [`CONTACT_DISTANCE_M`] is tested against the walls at the pose the robot has now: the
    /// contact manifolds date from the start of the step, which is up to a step stale.
    fn in_contact(&self) -> bool {
        let near = self.contacts.touching.lock().is_ok_and(|n| *n > 0);
        near && self.touches_a_wall()
    }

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
