//! What one greedy run's trajectory (its pose after every basic action) shows against its world
//! and the world's regions: the regions it passed through, the basic actions it followed a wall,
//! the basic actions it spun, and its path through each curve. The definitions are
//! `docs/preregistration.md`'s, made exact here (REPORT.md states them).

use crate::geom::{P2, Pose2, V2, ray_segment};
use crate::world::World;
use crate::world::regions::{Region, RegionKind};
use serde::{Deserialize, Serialize};

/// The pre-registered settings of the measures (the protocol's `verdict.wall_follow_width_frac`,
/// `verdict.spin_basic_actions` and `verdict.spin_displacement_d`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct MeasureSettings {
    /// A basic action is near a wall when the nearer wall is closer than this share of the
    /// corridor's width.
    pub wall_width_frac: f64,
    /// A spin is this many consecutive basic actions ...
    pub spin_basic_actions: usize,
    /// ... with a net displacement under this many robot sizes.
    pub spin_displacement_d: f64,
}

impl Default for MeasureSettings {
    fn default() -> Self {
        Self::PRE_REGISTERED
    }
}

impl MeasureSettings {
    /// `docs/preregistration.md`'s values, for evaluations without a protocol (the transfer
    /// study); a test checks that they are `protocols/paper.toml`'s.
    pub const PRE_REGISTERED: Self = Self {
        wall_width_frac: 0.35,
        spin_basic_actions: 18,
        spin_displacement_d: 1.0,
    };
}

/// One pass through a curve region: entering it from outside and leaving it again.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CurvePass {
    /// The curve region's name.
    pub region: String,
    /// Path length from the point where the run entered it to the point where it left, metres.
    pub path_m: f64,
}

/// What a run's trajectory shows.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PathMeasures {
    /// Names of the regions it passed through, in the world's order.
    pub regions: Vec<String>,
    /// Basic actions after which the nearer wall was closer than the settings' share of the
    /// corridor width and on the same side as the nearer wall before the action.
    pub wall_following: usize,
    /// Basic actions that lie in some spin.
    pub spin_actions: usize,
    /// Whether its last basic actions are a spin.
    pub ends_in_spin: bool,
    /// Its complete passes through curve regions, in the order it entered them.
    pub curve_passes: Vec<CurvePass>,
}

/// Which side of the heading the nearer wall is on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Side {
    Left,
    Right,
}

/// The corridor at a pose: exact ray casts against every wall perpendicular to the heading, to
/// the left and to the right; `None` where either ray meets no wall.
pub fn sides(world: &World, pose: &Pose2) -> Option<(f64, f64)> {
    let (lo, hi) = world.wall_bounds()?;
    let range = 2.0 * (hi - lo).norm() + 1.0;
    let o = pose.position();
    let left = V2::new(-pose.heading_rad.sin(), pose.heading_rad.cos());
    let nearest = |dir: V2| {
        (world.walls.iter())
            .filter_map(|w| ray_segment(&o, &dir, &w.segment, range))
            .min_by(f64::total_cmp)
    };
    Some((nearest(left)?, nearest(-left)?))
}

/// The nearer wall's side at `pose`, and whether it is closer than `frac` of the width there.
fn nearer(world: &World, pose: &Pose2, frac: f64) -> Option<(Side, bool)> {
    let (l, r) = sides(world, pose)?;
    let (side, d) = if l <= r {
        (Side::Left, l)
    } else {
        (Side::Right, r)
    };
    Some((side, d < frac * (l + r)))
}

/// Points along a path at most `step_m` apart.
pub fn dense(path: &[Pose2], step_m: f64) -> Vec<P2> {
    let mut pts = Vec::with_capacity(path.len());
    for w in path.windows(2) {
        let (a, b) = (w[0].position(), w[1].position());
        let steps = ((b - a).norm() / step_m).ceil().max(1.0) as usize;
        for k in 0..steps {
            pts.push(a + (b - a) * (k as f64 / steps as f64));
        }
    }
    if let Some(p) = path.last() {
        pts.push(p.position());
    }
    pts
}

/// Spacing of the points a run's visited regions are found from, metres.
const REGION_STEP_M: f64 = 0.05;

/// Measures the trajectory `path` (the start pose, then the pose after every basic action) of a
/// robot of size `size_m` in `world` with `regions`.
pub fn measure_path(
    path: &[Pose2],
    world: &World,
    regions: &[Region],
    size_m: f64,
    s: &MeasureSettings,
) -> PathMeasures {
    let points = dense(path, REGION_STEP_M);
    let regions_visited = (regions.iter())
        .filter(|r| points.iter().any(|p| r.contains(p)))
        .map(|r| r.name.clone())
        .collect();
    let near: Vec<Option<(Side, bool)>> = (path.iter())
        .map(|p| nearer(world, p, s.wall_width_frac))
        .collect();
    let wall_following = (near.windows(2))
        .filter(|w| matches!((w[0], w[1]), (Some((a, _)), Some((b, true))) if a == b))
        .count();
    let (spin_actions, ends_in_spin) =
        spins(path, s.spin_basic_actions, s.spin_displacement_d * size_m);
    PathMeasures {
        regions: regions_visited,
        wall_following,
        spin_actions,
        ends_in_spin,
        curve_passes: curve_passes(path, regions),
    }
}

/// Basic actions in windows of `n` consecutive ones whose net displacement is under
/// `displacement_m`, and whether the last `n` are such a window.
fn spins(path: &[Pose2], n: usize, displacement_m: f64) -> (usize, bool) {
    let actions = path.len().saturating_sub(1);
    if n == 0 || actions < n {
        return (0, false);
    }
    let mut in_spin = vec![false; actions];
    let mut last = false;
    for i in 0..=actions - n {
        let d = (path[i + n].position() - path[i].position()).norm();
        if d < displacement_m {
            // Window i holds the basic actions i+1..=i+n, stored from 0.
            in_spin[i..i + n].fill(true);
            last = i == actions - n;
        }
    }
    (in_spin.iter().filter(|x| **x).count(), last)
}

/// Where between `a` (outside `r`) and `b` (inside) the straight step crosses into `r`: the
/// share of the step before the crossing, by bisection.
fn crossing(r: &Region, a: P2, b: P2) -> f64 {
    let (mut lo, mut hi) = (0.0, 1.0);
    for _ in 0..48 {
        let mid = 0.5 * (lo + hi);
        if r.contains(&(a + (b - a) * mid)) {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    hi
}

/// Every complete pass of `path` through a curve region: consecutive poses inside it, entered
/// from a pose outside and left to a pose outside (a run that starts or ends inside does not
/// count there); its length runs from the boundary crossing in to the crossing out.
pub fn curve_passes(path: &[Pose2], regions: &[Region]) -> Vec<CurvePass> {
    let pos: Vec<P2> = path.iter().map(Pose2::position).collect();
    let mut passes: Vec<(usize, CurvePass)> = Vec::new();
    for r in regions.iter().filter(|r| r.kind == RegionKind::Curve) {
        let inside: Vec<bool> = pos.iter().map(|p| r.contains(p)).collect();
        let mut j = 1;
        while j < pos.len() {
            if !inside[j] || inside[j - 1] {
                j += 1;
                continue;
            }
            let mut k = j;
            while k + 1 < pos.len() && inside[k + 1] {
                k += 1;
            }
            if k + 1 < pos.len() {
                let step = |a: usize, b: usize| (pos[b] - pos[a]).norm();
                // The inside parts of the steps that cross in and out, and every step between.
                let entering = step(j - 1, j) * (1.0 - crossing(r, pos[j - 1], pos[j]));
                let leaving = step(k, k + 1) * (1.0 - crossing(r, pos[k + 1], pos[k]));
                let within: f64 = (j..k).map(|i| step(i, i + 1)).sum();
                passes.push((
                    j,
                    CurvePass {
                        region: r.name.clone(),
                        path_m: entering + within + leaving,
                    },
                ));
            }
            j = k + 1;
        }
    }
    passes.sort_by_key(|(j, _)| *j);
    passes.into_iter().map(|(_, p)| p).collect()
}
