//! The settings of line extraction from a scan's points (`--segments extracted`), and their values
//! resolved to metres for one robot and one lidar.
//!
//! Lengths that describe the world's geometry (how large a bend is a corner, how wide a gap breaks a
//! wall) are in robot sizes d, like the rest of [`super::SensorConfig`], so that a scaled robot in a
//! scaled world extracts the same lines. The range noise is a property of the lidar, in metres.
//! The defaults follow ROS's `laser_line_extraction` (range sigma 0.02 m, min split distance
//! 0.05 m = 0.25 d for the 0.2 m diffbot) except where its defaults assume a finer scanner than the
//! paper's 72 rays over 4 m: min line points 9, min line length 0.5 m and max line gap 0.4 m would
//! drop most wall pieces that 5-degree rays see (at 3 m, neighbouring points on a wall seen at
//! 30 degrees lie 0.5 m apart). Over random office poses at 72 rays, a 0.4 m gap made the bits
//! differ from exact geometry at 23 % of poses, 2 m at 9 % (`tests/segments_agreement.rs`).

use crate::error::{Error, Result};
use serde::{Deserialize, Serialize};

/// How wall lines are extracted from the lidar's points (split-and-merge, Nguyen et al. 2005).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct LineExtraction {
    /// Fewest points a line is made of; runs with fewer give no line. ROS uses 9 for scanners of
    /// about 1 degree or finer; at 72 rays (5 degrees) a 1 m wall 3 m away has only 4 points.
    pub min_line_points: usize,
    /// Shortest line kept, robot sizes d (0 keeps every line of enough points).
    pub min_line_length_d: f64,
    /// A run of points is split when one lies farther than this from the run's fitted line, robot
    /// sizes d (ROS's min split distance 0.05 m). Smaller finds shallower bends; too small shatters
    /// noisy walls, which `split_sigmas` guards against.
    pub split_distance_d: f64,
    /// The split distance is at least this many range sigmas, so that noise alone does not split
    /// a wall: with 5 sigma, one point in about 1.7 million of a straight wall lies beyond it. At
    /// 4 sigma (one in 16 000) a 360-ray scan of a room now and then had a wall cut by one point.
    pub split_sigmas: f64,
    /// Neighbouring pieces are merged into one line only if its squared residuals exceed those of
    /// their own two lines by at most this many range variances (and it holds every point within
    /// the split distance). The increase is chi-square with 2 degrees of freedom for one wall cut
    /// in two: 9.2 keeps 1 % of such walls apart.
    pub merge_chi2: f64,
    /// The range noise the extractor assumes, metres (ROS's range sigma). The simulated lidar's own
    /// noise (`sensor.range_sigma_m` of the dynamics profile) is used when it is larger: a robot's
    /// driver knows its scanner's datasheet.
    pub range_sigma_m: f64,
    /// Neighbouring points farther apart than this are never on one line, robot sizes d (ROS's max
    /// line gap is 0.4 m = 2 d, for finer scanners): a doorway, an occluding wall's edge.
    pub max_gap_d: f64,
    /// The adaptive breakpoint of Borges and Aldon (2004): neighbouring points also break a run
    /// when farther apart than a wall seen at this incidence angle (degrees from the wall's
    /// direction) would put them, plus 3 range sigmas. It only bites where the ray spacing is
    /// below this angle (at 5 degrees: 360 rays and finer, not 72); 0 turns it off. Borges and
    /// Aldon suggest 10 degrees, which at 360 rays broke grazing walls that exact geometry sees.
    pub breakpoint_incidence_deg: f64,
}

impl Default for LineExtraction {
    fn default() -> Self {
        Self {
            min_line_points: 2,
            min_line_length_d: 0.0,
            split_distance_d: 0.25,
            split_sigmas: 5.0,
            merge_chi2: 9.2,
            range_sigma_m: 0.02,
            max_gap_d: 10.0,
            breakpoint_incidence_deg: 5.0,
        }
    }
}

impl LineExtraction {
    /// Checks the values; errors name the field under `line_extraction`.
    pub fn validate(&self, source: &str) -> Result<()> {
        let field = |name: &str| format!("line_extraction.{name}");
        if self.min_line_points < 2 || self.min_line_points > 100_000 {
            return Err(Error::invalid(
                source,
                field("min_line_points"),
                format!(
                    "{}; expected 2 to 100000 (a line needs two points)",
                    self.min_line_points
                ),
            ));
        }
        let lengths = [
            ("min_line_length_d", self.min_line_length_d, true),
            ("split_distance_d", self.split_distance_d, false),
            ("max_gap_d", self.max_gap_d, false),
        ];
        for (name, v, zero_ok) in lengths {
            if !(v.is_finite() && (v > 0.0 || (zero_ok && v == 0.0))) {
                let expected = if zero_ok { "non-negative" } else { "positive" };
                return Err(Error::invalid(
                    source,
                    field(name),
                    format!("{v} is not a {expected} length in robot sizes"),
                ));
            }
        }
        if !(self.split_sigmas.is_finite() && self.split_sigmas >= 0.0) {
            return Err(Error::invalid(
                source,
                field("split_sigmas"),
                format!("{}; expected a non-negative number", self.split_sigmas),
            ));
        }
        if !(self.merge_chi2.is_finite() && self.merge_chi2 >= 0.0) {
            return Err(Error::invalid(
                source,
                field("merge_chi2"),
                format!("{}; expected a non-negative number", self.merge_chi2),
            ));
        }
        if !(self.range_sigma_m.is_finite() && (0.0..=10.0).contains(&self.range_sigma_m)) {
            return Err(Error::invalid(
                source,
                field("range_sigma_m"),
                format!("{}; expected 0 to 10 metres", self.range_sigma_m),
            ));
        }
        if !(self.breakpoint_incidence_deg.is_finite()
            && (0.0..90.0).contains(&self.breakpoint_incidence_deg))
        {
            return Err(Error::invalid(
                source,
                field("breakpoint_incidence_deg"),
                format!(
                    "{}; expected 0 (off) up to, not including, 90 degrees",
                    self.breakpoint_incidence_deg
                ),
            ));
        }
        Ok(())
    }

    /// The settings in metres for a robot of size `d_m`, a lidar of `rays` rays over the full
    /// circle and range `range_m`, whose simulated range noise is `noise_sigma_m`.
    pub fn resolve(&self, d_m: f64, rays: usize, range_m: f64, noise_sigma_m: f64) -> Extractor {
        let sigma_m = self.range_sigma_m.max(noise_sigma_m);
        let spacing_rad = std::f64::consts::TAU / rays.max(1) as f64;
        let incidence_rad = self.breakpoint_incidence_deg.to_radians();
        // Borges and Aldon's D_max = r sin(dphi) / sin(lambda - dphi) + 3 sigma, as a factor of r;
        // with lambda at or below the ray spacing every gap is explained by a grazing wall.
        let breakpoint_per_m = (incidence_rad > spacing_rad)
            .then(|| spacing_rad.sin() / (incidence_rad - spacing_rad).sin());
        Extractor {
            min_points: self.min_line_points.max(2),
            min_length_m: self.min_line_length_d * d_m,
            split_m: (self.split_distance_d * d_m).max(self.split_sigmas * sigma_m),
            merge_chi2: self.merge_chi2,
            max_gap_m: self.max_gap_d * d_m,
            breakpoint_per_m,
            sigma_m,
            range_m,
        }
    }
}

/// Line extraction settings resolved to metres (see [`LineExtraction`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Extractor {
    /// Fewest points per line.
    pub min_points: usize,
    /// Shortest line kept, metres.
    pub min_length_m: f64,
    /// Largest distance of a point from its line, metres, before the run is split.
    pub split_m: f64,
    /// The merge test's bound on the growth of squared residuals, in range variances.
    pub merge_chi2: f64,
    /// Largest gap between neighbouring points of one line, metres.
    pub max_gap_m: f64,
    /// The adaptive breakpoint distance per metre of range, if on.
    pub breakpoint_per_m: Option<f64>,
    /// The range noise assumed, metres.
    pub sigma_m: f64,
    /// The lidar's range, metres: readings at it are "no return".
    pub range_m: f64,
}

impl Extractor {
    /// The largest gap between neighbouring points at ranges `r1_m` and `r2_m` that still lets
    /// them lie on one line.
    pub fn gap_limit_m(&self, r1_m: f64, r2_m: f64) -> f64 {
        match self.breakpoint_per_m {
            Some(k) => self.max_gap_m.min(k * r1_m.min(r2_m) + 3.0 * self.sigma_m),
            None => self.max_gap_m,
        }
    }
}
