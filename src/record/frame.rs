//! What a recording shows at every instant: the transforms, the lidar, the landmark rays, the RLPR
//! regions, the pose and the path. Each function builds one message from plain data.

use super::convert::{hex, point, pose, pose2, rgba, timestamp, yaw};
use super::topics::{BASE_FRAME, MAP_FRAME, ODOM_FRAME};
use crate::geom::Pose2;
use crate::repr::rlpr::{Regions, RlprBits};
use crate::robot::SensorFrame;
use crate::sensors::Observation;
use crate::sim::LinkPose;
use crate::world::{LandmarkId, World};
use foxglove::messages::{
    Color, CubePrimitive, FrameTransform, FrameTransforms, KeyValuePair, LaserScan, LinePrimitive,
    PoseInFrame, PosesInFrame, Quaternion, SceneEntity, SceneUpdate, Vector3, line_primitive,
};
use std::collections::BTreeMap;

/// How the lidar's rays are laid out, which decides how `/scan` is written: a `LaserScan`
/// assumes its ranges evenly spaced from the start angle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ScanLayout {
    /// Evenly spaced: ray i at `start_rad + i step_rad` in the sensor frame.
    Even {
        /// Direction of the first ray in the sensor frame, radians.
        start_rad: f64,
        /// Angle between neighbouring rays, radians.
        step_rad: f64,
    },
    /// Anything else: the rays are drawn as lines.
    Lines,
}

impl ScanLayout {
    /// The layout of rays at `angles_rad` (sensor frame, in ray order).
    pub fn of(angles_rad: &[f64]) -> Self {
        let diff = |i: usize| crate::geom::wrap_angle(angles_rad[i + 1] - angles_rad[i]);
        if angles_rad.len() < 2 {
            return ScanLayout::Lines;
        }
        let step = diff(0);
        let even = step > 0.0 && (1..angles_rad.len() - 1).all(|i| (diff(i) - step).abs() < 1e-9);
        if even {
            ScanLayout::Even {
                start_rad: angles_rad[0],
                step_rad: step,
            }
        } else {
            ScanLayout::Lines
        }
    }
}

/// The sensors as a recording draws them.
#[derive(Debug, Clone)]
pub struct SensorLayout {
    /// Name of the sensor frame (the URDF's sensor link).
    pub frame: String,
    /// Where the sensor frame sits on the robot.
    pub mount: SensorFrame,
    /// Landmark ray directions in the sensor frame, radians.
    pub landmark_angles_rad: Vec<f64>,
    /// Landmark ray range, metres (rays that saw nothing are drawn this long).
    pub landmark_range_m: f64,
    /// The lidar's layout.
    pub scan: ScanLayout,
    /// Display colour of each landmark, from the walls that carry it.
    pub landmark_colors: BTreeMap<LandmarkId, Color>,
}

impl SensorLayout {
    /// The colour of a landmark ray by what it saw: the landmark's colour, grey for a plain
    /// wall, faint white for nothing in range.
    fn ray_color(&self, seen: Option<LandmarkId>, hit: bool) -> Color {
        match (seen, hit) {
            (Some(id), _) => self
                .landmark_colors
                .get(&id)
                .copied()
                .unwrap_or_else(|| hex(&crate::world::landmark_color(id), 1.0)),
            (None, true) => rgba(0.55, 0.55, 0.55, 1.0),
            (None, false) => rgba(1.0, 1.0, 1.0, 0.25),
        }
    }
}

/// The colours of a world's landmarks: the first wall that carries each one decides.
pub fn landmark_colors(world: &World) -> BTreeMap<LandmarkId, Color> {
    let mut colors = BTreeMap::new();
    for w in &world.walls {
        if let Some(id) = w.landmark {
            colors
                .entry(id)
                .or_insert_with(|| hex(&w.display_color(), 1.0));
        }
    }
    colors
}

fn transform(
    now_ns: u64,
    parent: &str,
    child: &str,
    translation_m: [f64; 3],
    rotation: Quaternion,
) -> FrameTransform {
    FrameTransform {
        timestamp: Some(timestamp(now_ns)),
        parent_frame_id: parent.into(),
        child_frame_id: child.into(),
        translation: Some(Vector3 {
            x: translation_m[0],
            y: translation_m[1],
            z: translation_m[2],
        }),
        rotation: Some(rotation),
    }
}

/// The whole tree, every time: `map -> odom` (identity: the pose is ground truth),
/// `odom -> base_link`, `base_link -> sensor`, and `base_link -> link` for every moving link.
/// Repeating the fixed ones costs a few bytes and keeps every instant self-contained.
pub fn tf(
    now_ns: u64,
    robot: &Pose2,
    sensors: &SensorLayout,
    links: &[LinkPose],
) -> FrameTransforms {
    let m = &sensors.mount;
    let mut transforms = vec![
        transform(now_ns, MAP_FRAME, ODOM_FRAME, [0.0; 3], yaw(0.0)),
        transform(
            now_ns,
            ODOM_FRAME,
            BASE_FRAME,
            [robot.x_m, robot.y_m, 0.0],
            yaw(robot.heading_rad),
        ),
        transform(
            now_ns,
            BASE_FRAME,
            &sensors.frame,
            [m.x_m, m.y_m, m.z_m],
            yaw(m.yaw_rad),
        ),
    ];
    transforms.extend(links.iter().map(|l| {
        let [x, y, z, w] = l.rotation_xyzw;
        transform(
            now_ns,
            BASE_FRAME,
            &l.link,
            l.translation_m,
            Quaternion { x, y, z, w },
        )
    }));
    FrameTransforms { transforms }
}

/// `/scan` as written, by the lidar's layout.
pub enum ScanMessage {
    /// Evenly spaced rays.
    Laser(LaserScan),
    /// Rays as lines.
    Lines(SceneUpdate),
}

/// `/scan` at one instant, in the sensor frame. A ray with no wall in range reads +infinity
/// (REP 117). The scan's angles are relative to the heading, so they include the sensor's yaw,
/// which the sensor frame already has: the layout's start angle is taken without it.
pub fn scan(now_ns: u64, obs: &Observation, sensors: &SensorLayout) -> ScanMessage {
    let s = &obs.scan;
    let range = |i: usize| s.hits[i].map_or(f64::INFINITY, |h| h.distance_m);
    match sensors.scan {
        ScanLayout::Even {
            start_rad,
            step_rad,
        } => ScanMessage::Laser(LaserScan {
            timestamp: Some(timestamp(now_ns)),
            frame_id: sensors.frame.clone(),
            pose: Some(pose(0.0, 0.0, 0.0, 0.0)),
            start_angle: start_rad,
            end_angle: start_rad + step_rad * (s.hits.len().max(1) - 1) as f64,
            ranges: (0..s.hits.len()).map(range).collect(),
            intensities: Vec::new(),
        }),
        ScanLayout::Lines => {
            let mut points = Vec::with_capacity(2 * s.hits.len());
            for (i, a) in s.angles_rad.iter().enumerate() {
                let Some(h) = s.hits.get(i).copied().flatten() else {
                    continue;
                };
                let a = a - sensors.mount.yaw_rad;
                points.push(point(0.0, 0.0, 0.0));
                points.push(point(h.distance_m * a.cos(), h.distance_m * a.sin(), 0.0));
            }
            ScanMessage::Lines(SceneUpdate {
                entities: vec![SceneEntity {
                    timestamp: Some(timestamp(now_ns)),
                    frame_id: sensors.frame.clone(),
                    id: "scan".into(),
                    lines: vec![LinePrimitive {
                        r#type: line_primitive::Type::LineList as i32,
                        thickness: 0.005,
                        points,
                        color: Some(rgba(1.0, 0.3, 0.3, 0.8)),
                        ..LinePrimitive::default()
                    }],
                    ..SceneEntity::default()
                }],
                ..SceneUpdate::default()
            })
        }
    }
}

/// The landmark rays from the sensor, each as long as its reading and coloured by what it saw.
pub fn landmark_rays(now_ns: u64, obs: &Observation, sensors: &SensorLayout) -> SceneUpdate {
    let lines = sensors
        .landmark_angles_rad
        .iter()
        .enumerate()
        .map(|(i, a)| {
            let d = obs.landmark_distances_m.get(i).copied().flatten();
            let seen = obs.landmarks.get(i).copied().flatten();
            let len = d.unwrap_or(sensors.landmark_range_m);
            LinePrimitive {
                r#type: line_primitive::Type::LineStrip as i32,
                thickness: 0.015,
                points: vec![
                    point(0.0, 0.0, 0.0),
                    point(len * a.cos(), len * a.sin(), 0.0),
                ],
                color: Some(sensors.ray_color(seen, d.is_some())),
                ..LinePrimitive::default()
            }
        })
        .collect();
    SceneUpdate {
        entities: vec![SceneEntity {
            timestamp: Some(timestamp(now_ns)),
            frame_id: sensors.frame.clone(),
            id: "landmark-rays".into(),
            lines,
            ..SceneEntity::default()
        }],
        ..SceneUpdate::default()
    }
}

/// Which of psi'_b's bits shades region R(i+1): tau'(R1..R6) are bits 0..5, tau(R9..R13) bits
/// 6..10; R7 and R8 have no bit of their own.
fn region_bit(region: usize) -> Option<usize> {
    match region {
        0..=5 => Some(region),
        8..=12 => Some(region - 2),
        _ => None,
    }
}

/// The 13 RLPR regions as flat boxes around the robot, cut at `reach_m`, orange where their bit
/// is set. Locked to `base_link`: written only when the bits change, it follows the robot.
pub fn rlpr(now_ns: u64, regions: &Regions, bits: RlprBits, reach_m: f64) -> SceneUpdate {
    let cubes = regions
        .rects
        .iter()
        .enumerate()
        .map(|(i, r)| {
            let [a, _, c, _] = r.corners(reach_m);
            let near = i >= 8;
            let color = match region_bit(i) {
                Some(b) if bits.bit(b) => rgba(1.0, 0.55, 0.0, if near { 0.6 } else { 0.35 }),
                Some(_) => rgba(0.6, 0.6, 0.6, 0.1),
                None => rgba(0.6, 0.6, 0.6, 0.04),
            };
            CubePrimitive {
                pose: Some(pose(
                    0.5 * (a.x + c.x),
                    0.5 * (a.y + c.y),
                    if near { 0.012 } else { 0.006 },
                    0.0,
                )),
                size: Some(Vector3 {
                    x: c.x - a.x,
                    y: c.y - a.y,
                    z: 0.004,
                }),
                color: Some(color),
            }
        })
        .collect();
    SceneUpdate {
        entities: vec![SceneEntity {
            timestamp: Some(timestamp(now_ns)),
            frame_id: BASE_FRAME.into(),
            id: "rlpr".into(),
            frame_locked: true,
            metadata: vec![KeyValuePair {
                key: "bits".into(),
                value: bits.to_string(),
            }],
            cubes,
            ..SceneEntity::default()
        }],
        ..SceneUpdate::default()
    }
}

/// The robot's pose in the map.
pub fn pose_in_map(now_ns: u64, robot: &Pose2) -> PoseInFrame {
    PoseInFrame {
        timestamp: Some(timestamp(now_ns)),
        frame_id: MAP_FRAME.into(),
        pose: Some(pose2(robot)),
    }
}

/// A path in the map.
pub fn path(now_ns: u64, poses: impl Iterator<Item = Pose2>) -> PosesInFrame {
    PosesInFrame {
        timestamp: Some(timestamp(now_ns)),
        frame_id: MAP_FRAME.into(),
        poses: poses.map(|p| pose2(&p)).collect(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn evenly_spaced_rays_make_a_laser_scan_and_others_lines() {
        let n = 72;
        let even: Vec<f64> = (0..n)
            .map(|i| {
                crate::geom::wrap_angle(2.0 * std::f64::consts::PI * f64::from(i) / f64::from(n))
            })
            .collect();
        match ScanLayout::of(&even) {
            ScanLayout::Even {
                start_rad,
                step_rad,
            } => {
                assert_eq!(start_rad, 0.0);
                assert!((step_rad - 5f64.to_radians()).abs() < 1e-12);
            }
            ScanLayout::Lines => panic!("72 rays over 360 degrees are evenly spaced"),
        }
        assert_eq!(ScanLayout::of(&[0.0, 0.1, 0.3]), ScanLayout::Lines);
        assert_eq!(ScanLayout::of(&[0.0]), ScanLayout::Lines);
    }

    #[test]
    fn every_bit_shades_its_region() {
        let bits: Vec<usize> = (0..13).filter_map(region_bit).collect();
        assert_eq!(bits, (0..11).collect::<Vec<_>>());
    }
}
