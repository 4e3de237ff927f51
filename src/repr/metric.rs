//! The metric baselines of the paper's Sec. 5.1: coordinates, and colours with ray distances.

use crate::geom::Pose2;
use crate::sensors::Observation;
use crate::tiles::{Tile, TileCoder};
use serde::{Deserialize, Serialize};

/// Tile coding of (x, y, heading).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CoordinateTiling {
    /// Number of tilings.
    pub tilings: usize,
    /// Tile width in x and y, metres.
    pub tile_m: f64,
    /// Tile width in heading, degrees (360 must be a multiple).
    pub tile_heading_deg: f64,
}

impl Default for CoordinateTiling {
    fn default() -> Self {
        Self {
            tilings: 8,
            tile_m: 0.5,
            tile_heading_deg: 30.0,
        }
    }
}

/// Tile coding of ray distances for `color-distance`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DistanceTiling {
    /// Number of rays: 0 uses the landmark rays; n > 0 takes n lidar rays evenly spaced.
    pub rays: usize,
    /// Number of tilings.
    pub tilings: usize,
    /// Tile width, metres.
    pub tile_m: f64,
}

impl Default for DistanceTiling {
    fn default() -> Self {
        Self {
            rays: 0,
            tilings: 8,
            tile_m: 0.5,
        }
    }
}

/// Active tiles of (x, y, heading); heading wraps around.
pub fn coordinate_tiles(tc: &TileCoder, c: &CoordinateTiling, pose: &Pose2) -> Vec<Tile> {
    let heading_deg = pose.heading_rad.to_degrees().rem_euclid(360.0);
    let wrap = (360.0 / c.tile_heading_deg).round() as i64;
    tc.tiles(
        &[
            pose.x_m / c.tile_m,
            pose.y_m / c.tile_m,
            heading_deg / c.tile_heading_deg,
        ],
        &[0, 0, wrap],
        &[],
    )
}

/// The distances the color-distance representation uses, metres: the landmark rays' (nothing in
/// range counts as the range), or `rays` lidar rays evenly spaced over the scan.
pub fn ray_distances(d: &DistanceTiling, obs: &Observation, landmark_range_m: f64) -> Vec<f64> {
    if d.rays == 0 {
        return obs
            .landmark_distances_m
            .iter()
            .map(|x| x.unwrap_or(landmark_range_m))
            .collect();
    }
    let n = obs.scan.hits.len();
    (0..d.rays)
        .map(|i| {
            let k = i * n / d.rays;
            obs.scan.hits[k].map_or(obs.scan.range_m, |h| h.distance_m)
        })
        .collect()
}

/// Active tiles of the distances, with the landmark codes as exact (untiled) inputs.
pub fn distance_tiles(
    tc: &TileCoder,
    d: &DistanceTiling,
    dist_m: &[f64],
    codes: &[i64],
) -> Vec<Tile> {
    let floats: Vec<f64> = dist_m.iter().map(|x| x / d.tile_m).collect();
    tc.tiles(&floats, &[], codes)
}
