//! Small conversions from qnav's plain types to Foxglove's message parts.

use crate::geom::Pose2;
use foxglove::messages::{Color, Point3, Pose, Quaternion, Timestamp, Vector3};

/// A log time (nanoseconds) as a message timestamp; past u32 seconds (year 2106) it saturates.
pub fn timestamp(ns: u64) -> Timestamp {
    let sec = u32::try_from(ns / 1_000_000_000).unwrap_or(u32::MAX);
    Timestamp::new(sec, (ns % 1_000_000_000) as u32)
}

/// A rotation about +z.
pub fn yaw(yaw_rad: f64) -> Quaternion {
    let h = 0.5 * yaw_rad;
    Quaternion {
        x: 0.0,
        y: 0.0,
        z: h.sin(),
        w: h.cos(),
    }
}

/// A pose from a position and a rotation about +z.
pub fn pose(x_m: f64, y_m: f64, z_m: f64, yaw_rad: f64) -> Pose {
    Pose {
        position: Some(Vector3 {
            x: x_m,
            y: y_m,
            z: z_m,
        }),
        orientation: Some(yaw(yaw_rad)),
    }
}

/// A planar pose on the ground.
pub fn pose2(p: &Pose2) -> Pose {
    pose(p.x_m, p.y_m, 0.0, p.heading_rad)
}

/// A point.
pub fn point(x_m: f64, y_m: f64, z_m: f64) -> Point3 {
    Point3 {
        x: x_m,
        y: y_m,
        z: z_m,
    }
}

/// A colour from components in [0, 1].
pub fn rgba(r: f64, g: f64, b: f64, a: f64) -> Color {
    Color { r, g, b, a }
}

/// A colour from `#rrggbb` (the world's display colours); anything else is grey.
pub fn hex(color: &str, alpha: f64) -> Color {
    let channel = |i: usize| {
        color
            .get(i..i + 2)
            .and_then(|h| u8::from_str_radix(h, 16).ok())
            .map(|v| f64::from(v) / 255.0)
    };
    match (color.len(), channel(1), channel(3), channel(5)) {
        (7, Some(r), Some(g), Some(b)) if color.starts_with('#') => rgba(r, g, b, alpha),
        _ => rgba(0.5, 0.5, 0.5, alpha),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hex_colours_and_timestamps() {
        assert_eq!(hex("#ff8000", 1.0), rgba(1.0, 128.0 / 255.0, 0.0, 1.0));
        assert_eq!(hex("red", 0.5), rgba(0.5, 0.5, 0.5, 0.5));
        assert_eq!(hex("#zz0000", 1.0), rgba(0.5, 0.5, 0.5, 1.0));
        let t = timestamp(3_250_000_001);
        assert_eq!((t.sec(), t.nsec()), (3, 250_000_001));
        let q = yaw(std::f64::consts::PI);
        assert!((q.z - 1.0).abs() < 1e-12 && q.w.abs() < 1e-12);
    }
}
