//! Where RLPR's line segments come from: the lidar's hits grouped by wall with their ends
//! estimated, the grouped hits as they are, lines extracted from the hits' points alone (what a
//! robot without the simulator's wall identities can know), or the true walls clipped to what the
//! sensor can see (what it would know with perfect resolution).

use crate::geom::{P2, Pose2, Segment2, ray_segment};
use crate::world::{WallIndex, World};
use serde::{Deserialize, Serialize};

/// The source of the segments RLPR is computed from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum SegmentSource {
    /// Consecutive lidar hits on one wall, their ends moved to where the wall most likely ends
    /// (the corner two walls meet in, or the middle of the gap to the next ray).
    Lidar,
    /// Consecutive lidar hits on one wall, from the first hit to the last.
    LidarHits,
    /// The walls' visible parts within sensor range, by exact geometry.
    Exact,
    /// Lines extracted from the lidar's points alone, without wall identity (split-and-merge
    /// with least-squares fits; settings in the sensor config's `line_extraction`). The default:
    /// what a robot without the simulator's wall identities can know.
    #[default]
    Extracted,
}

impl SegmentSource {
    /// Every source.
    pub const ALL: [SegmentSource; 4] = [
        SegmentSource::Lidar,
        SegmentSource::LidarHits,
        SegmentSource::Exact,
        SegmentSource::Extracted,
    ];

    /// The source of files written before they named one (`reproduce.json` and its results):
    /// `lidar`, the default until `extracted` replaced it.
    pub fn before_it_was_named() -> Self {
        SegmentSource::Lidar
    }

    /// Lower-case name.
    pub fn name(self) -> &'static str {
        match self {
            SegmentSource::Lidar => "lidar",
            SegmentSource::LidarHits => "lidar-hits",
            SegmentSource::Exact => "exact",
            SegmentSource::Extracted => "extracted",
        }
    }
}

/// The parts of the walls visible from `origin` (world frame) within `range_m`, in the world frame.
///
/// Visibility along a wall can only change where a ray from the origin through another wall's end
/// meets it, or where it leaves the range circle; between those points it is decided by the
/// midpoint. Neighbouring visible pieces of one wall are merged.
pub fn visible_segments(world: &World, origin: &P2, range_m: f64) -> Vec<(WallIndex, Segment2)> {
    let mut out = Vec::new();
    let ends: Vec<P2> = world
        .walls
        .iter()
        .flat_map(|w| [w.segment.a, w.segment.b])
        .collect();
    for (i, wall) in world.walls.iter().enumerate() {
        let s = wall.segment;
        let mut ts = vec![0.0, 1.0];
        for e in &ends {
            if let Some(t) = line_param_through(origin, e, &s) {
                ts.push(t);
            }
        }
        ts.extend(circle_params(origin, range_m, &s));
        ts.retain(|t| (0.0..=1.0).contains(t));
        ts.sort_by(f64::total_cmp);
        ts.dedup_by(|a, b| (*a - *b).abs() < 1e-12);
        let mut current: Option<(f64, f64)> = None;
        for w in ts.windows(2) {
            let (t0, t1) = (w[0], w[1]);
            if (t1 - t0) * s.length() < 1e-9 {
                continue;
            }
            let visible = is_visible(world, i, origin, &s.at(0.5 * (t0 + t1)), range_m);
            current = match (current, visible) {
                (Some((a, _)), true) => Some((a, t1)),
                (None, true) => Some((t0, t1)),
                (Some((a, b)), false) => {
                    out.push((i, Segment2::new(s.at(a), s.at(b))));
                    None
                }
                (None, false) => None,
            };
        }
        if let Some((a, b)) = current {
            out.push((i, Segment2::new(s.at(a), s.at(b))));
        }
    }
    out
}

/// The visible wall parts for a robot at `pose` with its sensor at `origin`, in the robot frame.
pub fn exact_segments(
    world: &World,
    pose: &Pose2,
    origin: &P2,
    range_m: f64,
) -> Vec<(WallIndex, Segment2)> {
    visible_segments(world, origin, range_m)
        .into_iter()
        .map(|(i, s)| {
            (
                i,
                Segment2::new(
                    pose.inverse_transform_point(&s.a),
                    pose.inverse_transform_point(&s.b),
                ),
            )
        })
        .collect()
}

/// Whether point `p` on wall `own` is seen from `origin`: within range and no other wall crosses
/// the sight line before it.
fn is_visible(world: &World, own: WallIndex, origin: &P2, p: &P2, range_m: f64) -> bool {
    let v = p - origin;
    let dist = v.norm();
    if dist > range_m {
        return false;
    }
    if dist < 1e-12 {
        return true;
    }
    let dir = v / dist;
    world.walls.iter().enumerate().all(|(j, w)| {
        j == own || ray_segment(origin, &dir, &w.segment, dist).is_none_or(|d| d >= dist - 1e-9)
    })
}

/// Parameter along `s` where the line from `o` through `e` meets it (in front of `o`).
fn line_param_through(o: &P2, e: &P2, s: &Segment2) -> Option<f64> {
    let dir = e - o;
    let ds = s.b - s.a;
    let denom = crate::geom::cross(&dir, &ds);
    if denom.abs() < 1e-15 {
        return None;
    }
    let w = s.a - o;
    let k = crate::geom::cross(&w, &ds) / denom;
    (k > 0.0).then(|| crate::geom::cross(&w, &dir) / denom)
}

/// Parameters along `s` where it crosses the circle of radius `r` about `o`.
fn circle_params(o: &P2, r: f64, s: &Segment2) -> Vec<f64> {
    let d = s.b - s.a;
    let f = s.a - o;
    let (a, b, c) = (d.dot(&d), 2.0 * f.dot(&d), f.dot(&f) - r * r);
    let disc = b * b - 4.0 * a * c;
    if a < 1e-18 || disc < 0.0 {
        return Vec::new();
    }
    let sq = disc.sqrt();
    vec![(-b - sq) / (2.0 * a), (-b + sq) / (2.0 * a)]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::world::{Goal, Wall};

    type Ends = ((f64, f64), (f64, f64));

    fn world(walls: &[Ends]) -> World {
        World {
            name: "t".into(),
            description: String::new(),
            wall_height_m: 0.5,
            wall_thickness_m: 0.05,
            robot_radius_m: 0.1,
            walls: walls
                .iter()
                .map(|&((ax, ay), (bx, by))| Wall {
                    segment: Segment2::new(P2::new(ax, ay), P2::new(bx, by)),
                    landmark: None,
                    color: None,
                })
                .collect(),
            starts: vec![Pose2::new(0.0, 0.0, 0.0)],
            goal: Goal::Circle {
                center: P2::new(0.0, 0.0),
                radius_m: 0.1,
            },
        }
    }

    #[test]
    fn a_pillar_hides_the_middle_of_a_wall() {
        // Wall x = 4 from y = -2..2 behind a pillar x = 2, y = -0.5..0.5: the shadow on the far wall
        // is y in [-1, 1] (similar triangles from the origin).
        let w = world(&[((4.0, -2.0), (4.0, 2.0)), ((2.0, -0.5), (2.0, 0.5))]);
        let vis = visible_segments(&w, &P2::origin(), 10.0);
        let far: Vec<_> = vis.iter().filter(|(i, _)| *i == 0).collect();
        assert_eq!(far.len(), 2, "{vis:?}");
        let ys: Vec<(f64, f64)> = far.iter().map(|(_, s)| (s.a.y, s.b.y)).collect();
        assert!(
            (ys[0].0 + 2.0).abs() < 1e-9 && (ys[0].1 + 1.0).abs() < 1e-9,
            "{ys:?}"
        );
        assert!(
            (ys[1].0 - 1.0).abs() < 1e-9 && (ys[1].1 - 2.0).abs() < 1e-9,
            "{ys:?}"
        );
    }

    #[test]
    fn range_clips_a_long_wall() {
        // Wall y = 3 from x = -10..10, range 5: visible for |x| <= 4.
        let w = world(&[((-10.0, 3.0), (10.0, 3.0))]);
        let vis = visible_segments(&w, &P2::origin(), 5.0);
        assert_eq!(vis.len(), 1);
        let s = vis[0].1;
        assert!(
            (s.a.x + 4.0).abs() < 1e-9 && (s.b.x - 4.0).abs() < 1e-9,
            "{s:?}"
        );
    }
}
