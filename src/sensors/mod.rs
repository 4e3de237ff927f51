//! The robot's sensors: a landmark scanner (the paper's 7 colour rays) and a lidar whose hits,
//! grouped by wall or by the lines their points lie on, give the line segments that RLPR is
//! computed from.

pub mod extract;
pub mod line_extraction;
pub mod lines;
pub mod polyline;
mod sensor_set;
mod split_merge;

use crate::error::{Error, Result};
use crate::geom::{P2, Pose2, V2};
use crate::world::{LandmarkId, WallIndex};
use serde::{Deserialize, Serialize};
use std::sync::Arc;

pub use extract::{ExtractedLine, extract_lines, extract_lines_into};
pub use line_extraction::{Extractor, LineExtraction};
pub use lines::{DetectedSegment, detect_segments, estimate_ends, hit_segments};
pub use sensor_set::Sensors;

/// Sensor layout, in the paper's units (robot sizes d) where lengths are concerned.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SensorConfig {
    /// Directions of the landmark rays relative to the heading, degrees, in ray order.
    pub landmark_angles_deg: Vec<f64>,
    /// Range of the landmark rays, robot sizes d (the paper: 20 d).
    pub landmark_range_d: f64,
    /// Number of lidar rays, evenly over 360 degrees starting straight ahead.
    pub lidar_rays: usize,
    /// Range of the lidar, robot sizes d.
    pub lidar_range_d: f64,
    /// How `--segments extracted` finds wall lines in the lidar's points.
    pub line_extraction: LineExtraction,
}

impl Default for SensorConfig {
    fn default() -> Self {
        Self {
            landmark_angles_deg: vec![-90.0, -60.0, -30.0, 0.0, 30.0, 60.0, 90.0],
            landmark_range_d: 20.0,
            lidar_rays: 72,
            lidar_range_d: 20.0,
            line_extraction: LineExtraction::default(),
        }
    }
}

impl SensorConfig {
    /// Checks the values; `source` names where they came from.
    pub fn validate(&self, source: &str) -> Result<()> {
        if self.landmark_angles_deg.is_empty()
            || self.landmark_angles_deg.iter().any(|a| !a.is_finite())
        {
            return Err(Error::invalid(
                source,
                "landmark_angles_deg",
                "expected at least one finite angle in degrees",
            ));
        }
        if !(self.landmark_range_d.is_finite() && self.landmark_range_d > 0.0) {
            return Err(Error::invalid(
                source,
                "landmark_range_d",
                format!(
                    "{} is not a positive range in robot sizes",
                    self.landmark_range_d
                ),
            ));
        }
        if self.lidar_rays < 3 || self.lidar_rays > 100_000 {
            return Err(Error::invalid(
                source,
                "lidar_rays",
                format!("{} rays; expected 3 to 100000", self.lidar_rays),
            ));
        }
        if !(self.lidar_range_d.is_finite() && self.lidar_range_d > 0.0) {
            return Err(Error::invalid(
                source,
                "lidar_range_d",
                format!(
                    "{} is not a positive range in robot sizes",
                    self.lidar_range_d
                ),
            ));
        }
        self.line_extraction.validate(source)
    }
}

/// One lidar return.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct LidarHit {
    /// Range, metres.
    pub distance_m: f64,
    /// The wall hit.
    pub wall: WallIndex,
}

/// A lidar scan: ray angles in the robot frame and what each ray hit.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LidarScan {
    /// Ray directions relative to the robot's heading, radians, counter-clockwise from straight
    /// ahead (the sensor's, shared by every scan).
    pub angles_rad: Arc<[f64]>,
    /// Each ray's first wall within range, or `None`.
    pub hits: Vec<Option<LidarHit>>,
    /// The sensor's position in the robot frame, metres (where the rays start).
    pub origin_in_robot: [f64; 2],
    /// Maximum range, metres.
    pub range_m: f64,
    /// Unit vector of each ray in the robot frame (the sensor's, shared by every scan).
    #[serde(skip)]
    pub dirs_in_robot: Arc<[V2]>,
}

impl LidarScan {
    /// The hit point of ray `i` in the robot frame.
    pub fn point_in_robot(&self, i: usize) -> Option<P2> {
        let h = self.hits.get(i).copied().flatten()?;
        let u = self.dirs_in_robot.get(i).copied().unwrap_or_else(|| {
            let a = self.angles_rad[i];
            V2::new(a.cos(), a.sin())
        });
        Some(P2::new(
            self.origin_in_robot[0] + h.distance_m * u.x,
            self.origin_in_robot[1] + h.distance_m * u.y,
        ))
    }
}

/// What the robot senses at one instant.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Observation {
    /// Ground-truth pose (for logging and the coordinate representation).
    pub pose: Pose2,
    /// The landmark each landmark ray sees first, or `None`, in ray order.
    pub landmarks: Vec<Option<LandmarkId>>,
    /// Distance along each landmark ray to the first wall, metres, or `None` beyond range.
    pub landmark_distances_m: Vec<Option<f64>>,
    /// The lidar scan; without hits when it was not read ([`Sensors::observe_landmarks`]).
    pub scan: LidarScan,
    /// Whether the chassis touches a wall.
    pub contact: bool,
}
