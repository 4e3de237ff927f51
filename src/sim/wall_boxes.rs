//! The full backend's walls as exact 2D geometry: each wall is a box of the world's thickness,
//! lengthened by it (as `full/scene.rs` extrudes it), so a level ray at a height inside the walls
//! hits exactly the box's outline. Casting against the outlines answers the lidar's rays the way
//! rapier3d's scene query does (a test compares them) in a fraction of the time, because the walls
//! never move and a ray never meets the robot.

use super::rays::ExactCaster;
use crate::geom::{Fan, OrientedBox, P2, Pose2, RayHit, Segment2, SegmentCaster, V2};
use crate::world::World;

/// The wall boxes and their outlines, as level rays at one height meet them.
#[derive(Debug, Clone)]
pub struct WallBoxes {
    boxes: Vec<OrientedBox>,
    /// Four edges per box; edge `i` belongs to wall `i / 4`.
    outlines: SegmentCaster,
    /// Whether the rays' height is within the walls' (rays above or below them meet nothing).
    level_hits: bool,
}

impl WallBoxes {
    /// The boxes of `world`'s walls, for rays level at `z_m` above the ground.
    pub fn new(world: &World, z_m: f64) -> Self {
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
        let outlines = SegmentCaster::new(boxes.iter().flat_map(|bx| {
            let c = bx.corners();
            (0..4).map(move |k| Segment2::new(c[k], c[(k + 1) % 4]))
        }));
        Self {
            boxes,
            outlines,
            level_hits: (0.0..world.wall_height_m).contains(&z_m),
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
}

impl ExactCaster for WallBoxes {
    fn cast_ray(&self, origin: &P2, dir: &V2, max_range_m: f64) -> Option<RayHit> {
        if !self.level_hits {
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

    fn cast_fan(
        &self,
        origin: &P2,
        fan: &Fan<'_>,
        max_range_m: f64,
        out: &mut Vec<Option<RayHit>>,
    ) {
        out.clear();
        if !self.level_hits {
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
