//! What a recording shows once: the walls, the goal and the robot's body. Walls are extruded the
//! way the `full` backend extrudes them, so the 3D panel shows the world the robot drives in.

use super::convert::{hex, point, pose, rgba, timestamp};
use super::topics::{BASE_FRAME, MAP_FRAME};
use crate::robot::DiffDrive;
use crate::world::{Goal, World};
use foxglove::messages::{
    ArrowPrimitive, CubePrimitive, CylinderPrimitive, KeyValuePair, LinePrimitive, SceneEntity,
    SceneUpdate, TextPrimitive, Vector3, line_primitive,
};

/// Every wall as a box of the world's height and thickness in its display colour, its landmark
/// id written above it; one entity per wall, so that the 3D panel can tell which wall was picked.
pub fn walls(world: &World, now_ns: u64) -> SceneUpdate {
    let (h, t) = (world.wall_height_m, world.wall_thickness_m);
    let entities = world
        .walls
        .iter()
        .enumerate()
        .map(|(i, w)| {
            let (a, b) = (w.segment.a, w.segment.b);
            let mid = a + (b - a) * 0.5;
            let yaw_rad = (b.y - a.y).atan2(b.x - a.x);
            let mut metadata = vec![KeyValuePair {
                key: "wall".into(),
                value: i.to_string(),
            }];
            let mut texts = Vec::new();
            if let Some(id) = w.landmark {
                metadata.push(KeyValuePair {
                    key: "landmark".into(),
                    value: id.to_string(),
                });
                texts.push(TextPrimitive {
                    pose: Some(pose(mid.x, mid.y, h + 0.1, 0.0)),
                    billboard: true,
                    font_size: 14.0,
                    scale_invariant: true,
                    color: Some(rgba(1.0, 1.0, 1.0, 1.0)),
                    text: id.to_string(),
                });
            }
            SceneEntity {
                timestamp: Some(timestamp(now_ns)),
                frame_id: MAP_FRAME.into(),
                id: format!("wall-{i}"),
                metadata,
                cubes: vec![CubePrimitive {
                    pose: Some(pose(mid.x, mid.y, 0.5 * h, yaw_rad)),
                    size: Some(Vector3 {
                        x: w.segment.length() + t,
                        y: t,
                        z: h,
                    }),
                    color: Some(hex(&w.display_color(), 1.0)),
                }],
                texts,
                ..SceneEntity::default()
            }
        })
        .collect();
    SceneUpdate {
        entities,
        ..SceneUpdate::default()
    }
}

/// The goal region, flat on the ground and translucent green.
pub fn goal(world: &World, now_ns: u64) -> SceneUpdate {
    let green = rgba(0.1, 0.8, 0.2, 0.35);
    let mut entity = SceneEntity {
        timestamp: Some(timestamp(now_ns)),
        frame_id: MAP_FRAME.into(),
        id: "goal".into(),
        ..SceneEntity::default()
    };
    match &world.goal {
        Goal::Circle { center, radius_m } => entity.cylinders.push(CylinderPrimitive {
            pose: Some(pose(center.x, center.y, 0.005, 0.0)),
            size: Some(Vector3 {
                x: 2.0 * radius_m,
                y: 2.0 * radius_m,
                z: 0.01,
            }),
            bottom_scale: 1.0,
            top_scale: 1.0,
            color: Some(green),
        }),
        Goal::Polygon { points } => entity.lines.push(LinePrimitive {
            r#type: line_primitive::Type::LineLoop as i32,
            pose: Some(pose(0.0, 0.0, 0.005, 0.0)),
            thickness: 0.04,
            points: points.iter().map(|p| point(p.x, p.y, 0.0)).collect(),
            color: Some(rgba(0.1, 0.8, 0.2, 0.9)),
            ..LinePrimitive::default()
        }),
    }
    let c = world.goal.center();
    entity.texts.push(TextPrimitive {
        pose: Some(pose(c.x, c.y, 0.2, 0.0)),
        billboard: true,
        font_size: 14.0,
        scale_invariant: true,
        color: Some(rgba(0.1, 0.8, 0.2, 1.0)),
        text: "goal".into(),
    });
    SceneUpdate {
        entities: vec![entity],
        ..SceneUpdate::default()
    }
}

/// The robot's outline (a box, or a cylinder for a round robot) as tall as the robot, with an
/// arrow along its heading. Locked to
/// `base_link`, so it is written once and follows the transforms.
pub fn robot(robot: &DiffDrive, now_ns: u64) -> SceneUpdate {
    let f = &robot.footprint;
    let c = f.center_in_robot();
    let h = robot.height_m.max(0.01);
    let body = Vector3 {
        x: f.length_m(),
        y: f.width_m(),
        z: h,
    };
    SceneUpdate {
        entities: vec![SceneEntity {
            timestamp: Some(timestamp(now_ns)),
            frame_id: BASE_FRAME.into(),
            id: "robot".into(),
            frame_locked: true,
            metadata: vec![KeyValuePair {
                key: "robot".into(),
                value: robot.name.clone(),
            }],
            cubes: if f.round {
                Vec::new()
            } else {
                vec![CubePrimitive {
                    pose: Some(pose(c.x, c.y, 0.5 * h, 0.0)),
                    size: Some(body),
                    color: Some(rgba(0.12, 0.47, 0.71, 0.8)),
                }]
            },
            cylinders: if f.round {
                vec![CylinderPrimitive {
                    pose: Some(pose(c.x, c.y, 0.5 * h, 0.0)),
                    size: Some(body),
                    bottom_scale: 1.0,
                    top_scale: 1.0,
                    color: Some(rgba(0.12, 0.47, 0.71, 0.8)),
                }]
            } else {
                Vec::new()
            },
            arrows: vec![ArrowPrimitive {
                pose: Some(pose(0.0, 0.0, h + 0.02, 0.0)),
                shaft_length: 0.7 * f.max_x_m.max(0.05),
                shaft_diameter: 0.02,
                head_length: 0.05,
                head_diameter: 0.05,
                color: Some(rgba(1.0, 1.0, 1.0, 0.9)),
            }],
            ..SceneEntity::default()
        }],
        ..SceneUpdate::default()
    }
}
