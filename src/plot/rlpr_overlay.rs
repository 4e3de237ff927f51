//! RLPR drawn on the world: the regions around the robot shaded by their bits, and the segments
//! RLPR was computed from.

use super::world::Shape;
use crate::geom::{Pose2, Segment2};
use crate::repr::{Encoding, Regions};

/// Shapes for the regions at `pose`: R1..R6 filled when their tau' bit is set, R9..R13 when their
/// tau bit is set; R7 and R8 (not part of psi'_b) only outlined. Far regions are cut at `reach_m`.
pub fn region_shapes(regions: &Regions, pose: &Pose2, enc: &Encoding, reach_m: f64) -> Vec<Shape> {
    let bits = enc.rlpr;
    let mut shapes = Vec::new();
    for (i, rect) in regions.rects.iter().enumerate() {
        let (on, color) = match i {
            0..=5 => (bits.bit(i), "#ff7f0e"),
            6 | 7 => (false, "#ff7f0e"),
            _ => (bits.bit(i - 2), "#9467bd"),
        };
        let pts = rect
            .corners(reach_m)
            .map(|p| pose.transform_point(&p))
            .to_vec();
        shapes.push(Shape::Polygon {
            points: pts,
            fill: color.into(),
            fill_opacity: if on { 0.28 } else { 0.0 },
            stroke: if i < 8 {
                "#ffbb78".into()
            } else {
                "#c5b0d5".into()
            },
        });
    }
    shapes
}

/// The segments (robot frame) drawn at `pose`.
pub fn segment_shapes(segments: &[Segment2], pose: &Pose2) -> Vec<Shape> {
    segments
        .iter()
        .map(|s| Shape::Polyline {
            points: vec![pose.transform_point(&s.a), pose.transform_point(&s.b)],
            color: "#000000".into(),
            width_m: 0.035,
            opacity: 0.85,
        })
        .collect()
}
