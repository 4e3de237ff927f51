//! Trajectories of test runs on their world, coloured by outcome (the paper's Fig. 7-9).

use super::world::{Shape, render_svg};
use crate::env::Outcome;
use crate::geom::Pose2;
use crate::world::World;

/// Draws each run's path: green reached the goal, red collided, grey was cut by the action cap.
pub fn render_trajectories(world: &World, runs: &[(Vec<Pose2>, Outcome)], caption: &str) -> String {
    render_svg(world, &trajectory_shapes(runs), caption)
}

/// The shapes of [`render_trajectories`], to draw over another picture of the world.
pub fn trajectory_shapes(runs: &[(Vec<Pose2>, Outcome)]) -> Vec<Shape> {
    let mut shapes = Vec::new();
    for (poses, outcome) in runs {
        let color = match outcome {
            Outcome::Goal => "#2ca02c",
            Outcome::Collision => "#d62728",
            _ => "#7f7f7f",
        };
        shapes.push(Shape::Polyline {
            points: poses.iter().map(Pose2::position).collect(),
            color: color.into(),
            width_m: 0.035,
            opacity: 0.85,
        });
        if let (Outcome::Collision, Some(last)) = (outcome, poses.last()) {
            shapes.push(Shape::Dot {
                center: last.position(),
                radius_m: 0.07,
                fill: "#d62728".into(),
            });
        }
    }
    shapes
}

/// The shapes of an open-loop drive: each episode's path in blue, each contact as a red dot.
pub fn drive_shapes(paths: &[Vec<Pose2>], contacts: &[Pose2]) -> Vec<Shape> {
    let mut shapes: Vec<Shape> = paths
        .iter()
        .map(|ep| Shape::Polyline {
            points: ep.iter().map(Pose2::position).collect(),
            color: "#1f77b4".into(),
            width_m: 0.03,
            opacity: 0.8,
        })
        .collect();
    shapes.extend(contacts.iter().map(|p| Shape::Dot {
        center: p.position(),
        radius_m: 0.06,
        fill: "#d62728".into(),
    }));
    shapes
}
