//! How a physics backend answers ray casts. Its walls never move and a ray never meets the robot,
//! so an exact caster over the static walls gives its engine's answers (to f32 precision) at a
//! fraction of the cost. The engine's scene queries stay available to check that claim; the
//! choice between the two is made here, once, for every backend.

use super::cast_each;
use crate::geom::{Fan, P2, RayHit, SegmentCaster, V2};

/// Ray casting against walls that never move, without a physics engine.
pub trait ExactCaster {
    /// The first wall on the ray from `origin` along unit `dir` within `max_range_m`.
    fn cast_ray(&self, origin: &P2, dir: &V2, max_range_m: f64) -> Option<RayHit>;
    /// Every ray of a fan into `out`, one answer per ray as [`ExactCaster::cast_ray`] gives it.
    fn cast_fan(&self, origin: &P2, fan: &Fan<'_>, max_range_m: f64, out: &mut Vec<Option<RayHit>>);
}

impl ExactCaster for SegmentCaster {
    fn cast_ray(&self, origin: &P2, dir: &V2, max_range_m: f64) -> Option<RayHit> {
        SegmentCaster::cast_ray(self, origin, dir, max_range_m)
    }

    fn cast_fan(
        &self,
        origin: &P2,
        fan: &Fan<'_>,
        max_range_m: f64,
        out: &mut Vec<Option<RayHit>>,
    ) {
        SegmentCaster::cast_fan(self, origin, fan, max_range_m, out);
    }
}

/// A backend's rays: its exact caster by default, or its engine's scene query, ray by ray.
#[derive(Debug, Clone)]
pub struct Rays<C> {
    exact: C,
    engine: bool,
}

impl<C: ExactCaster> Rays<C> {
    /// Rays answered by `exact`.
    pub fn new(exact: C) -> Self {
        Self {
            exact,
            engine: false,
        }
    }

    /// Answers rays with the engine's query (the `engine` argument of the casts) instead.
    pub fn use_engine(&mut self, on: bool) {
        self.engine = on;
    }

    /// The exact caster.
    pub fn exact(&self) -> &C {
        &self.exact
    }

    /// The first wall on one ray; `engine` is the backend's scene query.
    pub fn cast_ray(
        &self,
        origin: &P2,
        dir: &V2,
        max_range_m: f64,
        engine: impl Fn(&P2, &V2, f64) -> Option<RayHit>,
    ) -> Option<RayHit> {
        if self.engine {
            engine(origin, dir, max_range_m)
        } else {
            self.exact.cast_ray(origin, dir, max_range_m)
        }
    }

    /// Every ray of a fan; the engine has no batched query, so it answers ray by ray.
    pub fn cast_fan(
        &self,
        origin: &P2,
        fan: &Fan<'_>,
        max_range_m: f64,
        out: &mut Vec<Option<RayHit>>,
        engine: impl Fn(&P2, &V2, f64) -> Option<RayHit>,
    ) {
        if self.engine {
            cast_each(fan, out, |d| engine(origin, d, max_range_m));
        } else {
            self.exact.cast_fan(origin, fan, max_range_m, out);
        }
    }
}
