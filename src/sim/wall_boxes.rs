//! The full backend's walls as exact 2D geometry: each wall is a box of the world's thickness,
//! lengthened by it (as `full.rs` extrudes it), so a level ray at a height inside the walls hits
//! exactly the box's outline. Casting against the outlines answers the lidar's rays the way
//! rapier3d's scene query does (a test compares them) in a fraction of the time, because the walls
//! never move and a ray never meets the robot.

use crate::geom::{OrientedBox, P2, Pose2, Segment2, V2};
use crate::world::fan::Fan;
use crate::world::{RayHit, Wall, World};

/// The wall boxes and their outlines.
#[derive(Debug, Clone)]
pub struct WallBoxes {
    boxes: Vec<OrientedBox>,
    /// Four edges per box, as a world of walls for the exact casters; edge `i` belongs to wall
    /// `i / 4`.
    outlines: World,
    height_m: f64,
}

impl WallBoxes {
    /// The boxes of `world`'s walls.
    pub fn new(world: &World) -> Self {
        let t = world.wall_thickness_m;
        let boxes: Vec<OrientedBox> = world
            .walls
            .iter()
            .map(|w| {
                let (a, b) = (w.segment.a, w.segment.b);
                let mid = a + (b - a) * 0.5;
                OrientedBox {
                    pose: Pose2::new(mid.x, mid.y, (b.y - a.y).atan2(b.x - a.x)),
                    half_x_m: 0.5 * (b - a).norm() + 0.5 * t,
                    half_y_m: 0.5 * t,
                }
            })
            .collect();
        let mut outlines = world.clone();
        outlines.walls = boxes
            .iter()
            .flat_map(|bx| {
                let c = bx.corners();
                (0..4).map(move |k| Wall {
                    segment: Segment2::new(c[k], c[(k + 1) % 4]),
                    landmark: None,
                    color: None,
                })
            })
            .collect();
        Self {
            boxes,
            outlines,
            height_m: world.wall_height_m,
        }
    }

    /// A ray from inside a box hits it at once (rapier's solid ray casts do the same).
    fn inside(&self, origin: &P2) -> Option<RayHit> {
        self.boxes
            .iter()
            .position(|b| b.contains(origin))
            .map(|wall| RayHit {
                distance_m: 0.0,
                wall,
            })
    }

    /// Whether a level ray at `z_m` can meet the walls at all.
    fn level_hits(&self, z_m: f64) -> bool {
        (0.0..self.height_m).contains(&z_m)
    }

    /// The first wall on a level ray at height `z_m`.
    pub fn cast_ray(&self, origin: &P2, dir: &V2, max_range_m: f64, z_m: f64) -> Option<RayHit> {
        if !self.level_hits(z_m) {
            return None;
        }
        if let Some(hit) = self.inside(origin) {
            return Some(hit);
        }
        self.outlines
            .cast_ray(origin, dir, max_range_m)
            .map(|h| RayHit {
                distance_m: h.distance_m,
                wall: h.wall / 4,
            })
    }

    /// Every ray of a fan, level at height `z_m`.
    pub fn cast_fan(
        &self,
        origin: &P2,
        fan: &Fan<'_>,
        max_range_m: f64,
        z_m: f64,
        out: &mut Vec<Option<RayHit>>,
    ) {
        out.clear();
        if !self.level_hits(z_m) {
            out.resize(fan.dirs.len(), None);
            return;
        }
        if let Some(hit) = self.inside(origin) {
            out.resize(fan.dirs.len(), Some(hit));
            return;
        }
        self.outlines.cast_fan(origin, fan, max_range_m, out);
        for h in out.iter_mut().flatten() {
            h.wall /= 4;
        }
    }
}
