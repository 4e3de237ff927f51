//! The sensor frame: the scanner link, or a default on top of the chassis when there is none.

use super::tree::Model;
use super::{Footprint, SensorFrame};
use nalgebra::{Point3, Vector3};

impl Model<'_> {
    /// The sensor link: exact names first (`base_scan`, `laser`, `scan`, `lidar`), then names
    /// like `laser_link` or `lidar_frame`, then any name containing scan/laser/lidar (shortest
    /// first), so that a `laser_mount` bracket loses to the `laser` it holds.
    fn sensor_link(&self) -> Option<usize> {
        const EXACT: [&str; 4] = ["base_scan", "laser", "scan", "lidar"];
        self.robot
            .links
            .iter()
            .enumerate()
            .filter_map(|(i, l)| {
                let name = l.name.to_ascii_lowercase();
                if !["scan", "laser", "lidar"].iter().any(|w| name.contains(w)) {
                    return None;
                }
                let rank = match EXACT.iter().position(|e| *e == name) {
                    Some(p) => p,
                    None if name.ends_with("_link") || name.ends_with("_frame") => EXACT.len(),
                    None => EXACT.len() + 1,
                };
                Some(((rank, name.len(), i), i))
            })
            .min_by_key(|(key, _)| *key)
            .map(|(_, i)| i)
    }

    /// The sensor frame relative to the robot frame, whose origin in the base frame is `origin`;
    /// without a sensor link, the top centre of the footprint.
    pub(super) fn sensor(
        &self,
        origin: &Point3<f64>,
        footprint: &Footprint,
        height_m: f64,
    ) -> SensorFrame {
        match self.sensor_link() {
            Some(i) => {
                let pose = &self.in_base[i];
                let p = pose.translation.vector - origin.coords;
                let x_axis = pose.rotation * Vector3::x();
                // Heading of the link's x axis seen from above; a link whose x points straight up
                // or down has no heading, and 0 is as good as any.
                let yaw = if x_axis.x.hypot(x_axis.y) > 1e-9 {
                    x_axis.y.atan2(x_axis.x)
                } else {
                    0.0
                };
                SensorFrame {
                    link: self.link(i).name.clone(),
                    x_m: p.x,
                    y_m: p.y,
                    z_m: p.z,
                    yaw_rad: yaw,
                }
            }
            None => {
                let c = footprint.center_in_robot();
                SensorFrame {
                    link: "default".to_string(),
                    x_m: c.x,
                    y_m: c.y,
                    z_m: height_m,
                    yaw_rad: 0.0,
                }
            }
        }
    }
}
