//! Pictures of what the robot senses: its footprint, the landmark rays in the colours they see,
//! the lidar hits and the detected segments (or the lines extracted from the hits), as overlays
//! for [`super::world`].

use super::world::Shape;
use crate::geom::P2;
use crate::repr::SegmentSource;
use crate::robot::DiffDrive;
use crate::sensors::{Observation, Sensors, detect_segments};
use crate::world::{World, landmark_color};

/// Colour of extracted lines: apart from every landmark colour, so they read as the robot's own.
pub const EXTRACTED_COLOR: &str = "#17becf";

/// The robot at the observation's pose with its rays, hits and detected segments. With `source`
/// [`SegmentSource::Extracted`], the lines extracted from the hits are drawn instead, with their
/// end points, over the true walls: what the robot makes of its scan without wall identities.
pub fn robot_overlay(
    robot: &DiffDrive,
    sensors: &Sensors,
    obs: &Observation,
    world: &World,
    source: SegmentSource,
) -> Vec<Shape> {
    let pose = obs.pose;
    let mut shapes = Vec::new();
    let origin = sensors.origin_in_world(&pose);
    for (i, a) in sensors.landmark_angles_rad().iter().enumerate() {
        let th = pose.heading_rad + a;
        let len = obs.landmark_distances_m[i].unwrap_or(sensors.landmark_range_m());
        let end = origin + crate::geom::V2::new(th.cos(), th.sin()) * len;
        // As in the paper's Fig. 1, a ray that sees nothing is not drawn.
        let Some(dist) = obs.landmark_distances_m[i] else {
            continue;
        };
        let _ = dist;
        let color = obs.landmarks[i].map_or_else(|| "#999999".to_owned(), landmark_color);
        shapes.push(Shape::Polyline {
            points: vec![origin, end],
            color,
            width_m: 0.02,
            opacity: 0.9,
        });
    }
    for i in 0..obs.scan.hits.len() {
        if let Some(p) = obs.scan.point_in_robot(i) {
            shapes.push(Shape::Dot {
                center: pose.transform_point(&p),
                radius_m: 0.025,
                fill: "#d62728".into(),
            });
        }
    }
    if source == SegmentSource::Extracted {
        shapes.extend(extracted_shapes(sensors, obs));
        shapes.extend(footprint_shape(robot, &pose, "#1f77b4"));
        return shapes;
    }
    for seg in detect_segments(&obs.scan) {
        let (a, b) = seg.ends();
        let color = world.walls.get(seg.wall).map_or_else(
            || "#000000".to_owned(),
            super::super::world::Wall::display_color,
        );
        shapes.push(Shape::Polyline {
            points: vec![pose.transform_point(&a), pose.transform_point(&b)],
            color,
            width_m: 0.06,
            opacity: 0.5,
        });
    }
    shapes.extend(footprint_shape(robot, &pose, "#1f77b4"));
    shapes
}

/// The lines extracted from the observation's scan, drawn in the world with a dot at each end.
fn extracted_shapes(sensors: &Sensors, obs: &Observation) -> Vec<Shape> {
    let pose = obs.pose;
    let mut shapes = Vec::new();
    for line in sensors.extract_lines(&obs.scan) {
        let s = line.segment();
        let (a, b) = (pose.transform_point(&s.a), pose.transform_point(&s.b));
        shapes.push(Shape::Polyline {
            points: vec![a, b],
            color: EXTRACTED_COLOR.into(),
            width_m: 0.06,
            opacity: 0.6,
        });
        for end in [a, b] {
            shapes.push(Shape::Dot {
                center: end,
                radius_m: 0.04,
                fill: EXTRACTED_COLOR.into(),
            });
        }
    }
    shapes
}

/// The robot's footprint and a heading mark at `pose`.
pub fn footprint_shape(robot: &DiffDrive, pose: &crate::geom::Pose2, color: &str) -> Vec<Shape> {
    let fp = &robot.footprint;
    let corners: Vec<P2> = match fp.disc_radius_m() {
        Some(r) => {
            let c = pose.transform_point(&fp.center_in_robot());
            (0..32)
                .map(|i| {
                    let a = std::f64::consts::TAU * f64::from(i) / 32.0;
                    P2::new(c.x + r * a.cos(), c.y + r * a.sin())
                })
                .collect()
        }
        None => fp.at(pose).corners().to_vec(),
    };
    let nose = pose.transform_point(&P2::new(robot.footprint.max_x_m, 0.0));
    vec![
        Shape::Polygon {
            points: corners,
            fill: color.to_owned(),
            fill_opacity: 0.35,
            stroke: color.to_owned(),
        },
        Shape::Polyline {
            points: vec![pose.position(), nose],
            color: color.to_owned(),
            width_m: 0.02,
            opacity: 1.0,
        },
    ]
}
