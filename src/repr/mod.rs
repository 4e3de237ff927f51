//! Representations: what the learner sees of an [`Observation`]. Each maps it to a discrete key
//! (tabular learning) or to the active tiles of a tile coder (function approximation):
//!
//! | name | paper | encoding |
//! |---|---|---|
//! | `coordinates` | Sec. 5.1 (i) | (x, y, heading) tile-coded |
//! | `color-only` | Sec. 4.1, psi_a | key: the 7 landmark readings |
//! | `color-distance` | Sec. 5.1 (ii) | psi_a exact, ray distances tile-coded |
//! | `color-rlpr` | Eq. 6 | key: (psi_a, psi'_b) |
//! | `color-grlpr` | Sec. 4.3 | psi_a tile-coded with N tilings, psi'_b exact |
//! | `near-rlpr` | Sec. 5.2 ablation | key: (psi_a, tau(R9..R13)) |
//! | `near-grlpr` | Sec. 5.2 ablation | psi_a tile-coded as GRLPR, with only tau(R9..R13) |
//!
//! With landmarks off every landmark reading becomes one "unknown" colour that no world uses, so a
//! policy runs in landmark-free or unknown worlds.

pub mod metric;
pub mod rlpr;
pub mod segments;

pub use metric::{CoordinateTiling, DistanceTiling};
pub use rlpr::{REGION_NAMES, Regions, RlprBits, RlprCounts, rlpr};
pub use segments::SegmentSource;

use crate::error::{Error, Result};
use crate::geom::Segment2;
use crate::robot::DiffDrive;
use crate::sensors::{Observation, Sensors};
use crate::tiles::{Displacement, Tile, TileCoder};
use crate::world::{LandmarkId, World};
use serde::{Deserialize, Serialize};

/// Key code of "no landmark seen" in discrete keys.
pub const NONE_CODE: u32 = 0;
/// Key code of the unknown colour (landmarks off).
pub const UNKNOWN_CODE: u32 = u32::MAX;

/// The representations of the paper.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum ReprKind {
    /// (x, y, heading), tile-coded.
    Coordinates,
    /// psi_a: the landmark readings.
    ColorOnly,
    /// psi_a and tile-coded ray distances.
    ColorDistance,
    /// (psi_a, psi'_b).
    ColorRlpr,
    /// psi_a tile-coded (GRLPR) with psi'_b exact.
    ColorGrlpr,
    /// psi_a with only the near regions R9..R13.
    NearRlpr,
    /// psi_a tile-coded as in GRLPR, with only the near regions R9..R13: the ablation's
    /// generalising form, which can act without landmarks as GRLPR does.
    NearGrlpr,
}

impl ReprKind {
    /// All kinds, in the table's order.
    pub const ALL: [ReprKind; 7] = [
        ReprKind::Coordinates,
        ReprKind::ColorOnly,
        ReprKind::ColorDistance,
        ReprKind::ColorRlpr,
        ReprKind::ColorGrlpr,
        ReprKind::NearRlpr,
        ReprKind::NearGrlpr,
    ];

    /// The name used in files and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            ReprKind::Coordinates => "coordinates",
            ReprKind::ColorOnly => "color-only",
            ReprKind::ColorDistance => "color-distance",
            ReprKind::ColorRlpr => "color-rlpr",
            ReprKind::ColorGrlpr => "color-grlpr",
            ReprKind::NearRlpr => "near-rlpr",
            ReprKind::NearGrlpr => "near-grlpr",
        }
    }

    /// Parses a name.
    pub fn parse(s: &str) -> Result<Self> {
        Self::ALL
            .into_iter()
            .find(|k| k.name() == s)
            .ok_or_else(|| {
                Error::config(
                    "repr.kind",
                    format!(
                        "unknown representation {s:?}; expected one of {}",
                        Self::ALL.map(ReprKind::name).join(", ")
                    ),
                )
            })
    }

    /// Whether this representation needs the RLPR bits.
    pub fn uses_rlpr(self) -> bool {
        matches!(
            self,
            ReprKind::ColorRlpr | ReprKind::ColorGrlpr | ReprKind::NearRlpr | ReprKind::NearGrlpr
        )
    }

    /// Whether it is tile-coded (else a discrete key).
    pub fn is_tile_coded(self) -> bool {
        matches!(
            self,
            ReprKind::Coordinates
                | ReprKind::ColorDistance
                | ReprKind::ColorGrlpr
                | ReprKind::NearGrlpr
        )
    }
}

/// Everything that defines a representation. Saved with a policy, so a policy always encodes
/// observations the way it was trained.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ReprConfig {
    /// Which representation.
    pub kind: ReprKind,
    /// Depth of R9..R13 beyond the robot's box, robot sizes d.
    pub near_depth_d: f64,
    /// Where RLPR's segments come from.
    pub segments: SegmentSource,
    /// Whether landmarks are seen (false: every reading is the unknown colour).
    pub landmarks: bool,
    /// GRLPR: number of colours N expected (tilings and colour scale, Sec. 4.3). Colour index 0 is
    /// "none", landmark id L is L + 1, and N - 1 is the unknown colour; ids beyond are unknown.
    /// `qnav train` sets it from the training world ([`colors_expected`]); the paper used 25.
    pub grlpr_colors: usize,
    /// GRLPR: how its tilings are displaced against each other. The paper does not say; the
    /// default is the displacement of Sutton's tile-coding software of the time (tiles.C, tiles3:
    /// colour k shifted by t (2k + 1) / N of a tile in tiling t). With it, an unknown colour
    /// vector shares a trained tile with the known ones almost only in tiling 0, the tiling that
    /// puts every colour in one tile, as Sec. 4.3 intends. Policy files without the field were
    /// trained with uniform offsets and keep them.
    #[serde(default = "legacy_offsets")]
    pub grlpr_offsets: Displacement,
    /// Coordinates tiling.
    pub coordinates: CoordinateTiling,
    /// Color-distance tiling.
    pub distance: DistanceTiling,
    /// Tile-coded kinds: the most distinct tiles the value function may hold (training stops with
    /// an error when it is full). Memory grows with the tiles actually trained, not with this.
    pub table_size: usize,
}

impl ReprConfig {
    /// The paper's defaults for a representation.
    pub fn new(kind: ReprKind) -> Self {
        Self {
            kind,
            near_depth_d: 1.0,
            segments: SegmentSource::default(),
            landmarks: true,
            grlpr_colors: 25,
            grlpr_offsets: Displacement::Asymmetric,
            coordinates: CoordinateTiling::default(),
            distance: DistanceTiling::default(),
            table_size: 1 << 22,
        }
    }

    /// Checks ranges.
    pub fn validate(&self) -> Result<()> {
        let bad = |field: &str, msg: String| Err(Error::config(field, msg));
        if !(self.near_depth_d.is_finite() && self.near_depth_d > 0.0) {
            return bad(
                "repr.near_depth_d",
                format!(
                    "{} is not a positive depth in robot sizes",
                    self.near_depth_d
                ),
            );
        }
        if self.grlpr_colors < 3 {
            return bad(
                "repr.grlpr_colors",
                format!(
                    "{}; expected at least 3 (none, one landmark, unknown)",
                    self.grlpr_colors
                ),
            );
        }
        let c = &self.coordinates;
        if c.tilings == 0
            || !(c.tile_m > 0.0 && c.tile_m.is_finite())
            || !(c.tile_heading_deg > 0.0 && c.tile_heading_deg <= 360.0)
        {
            return bad(
                "repr.coordinates",
                "expected tilings > 0, tile_m > 0, 0 < tile_heading_deg <= 360".into(),
            );
        }
        let wraps = 360.0 / c.tile_heading_deg;
        if (wraps - wraps.round()).abs() > 1e-9 {
            return bad(
                "repr.coordinates.tile_heading_deg",
                format!("{}; 360 must be a multiple of it", c.tile_heading_deg),
            );
        }
        let d = &self.distance;
        if d.tilings == 0 || !(d.tile_m > 0.0 && d.tile_m.is_finite()) {
            return bad(
                "repr.distance",
                "expected tilings > 0 and tile_m > 0".into(),
            );
        }
        if self.table_size == 0 || self.table_size > 1 << 28 {
            return bad(
                "repr.table_size",
                format!("{}; expected 1 to 2^28", self.table_size),
            );
        }
        Ok(())
    }
}

/// The GRLPR offsets of policy files written before the offsets were a setting.
fn legacy_offsets() -> Displacement {
    Displacement::Uniform
}

/// GRLPR's N for a training world (Sec. 4.3: "the number of different colors we expect to
/// perceive"): none, the colours of its landmarks (landmark L is colour L + 1, so up to the largest
/// id) and the unknown colour of landmarks-off runs and unknown worlds. 24 for `office`, 14 for
/// `corridors`. Fewer colours make each of the N tilings, and tiling 0 that holds every colour in
/// one tile, a larger share of every value.
pub fn colors_expected(world: &World) -> usize {
    world
        .walls
        .iter()
        .filter_map(|w| w.landmark)
        .max()
        .map_or(3, |max| max as usize + 3)
}

/// A discrete observation: landmark codes, then (for RLPR kinds) the bits.
#[derive(Debug, Clone, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub struct ObsKey(pub Vec<u32>);

/// What the learner sees.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub enum Encoded {
    /// A discrete key for tabular learning.
    Key(ObsKey),
    /// Active tiles, one per tiling, in tiling order.
    Tiles(Vec<Tile>),
}

/// An observation seen through a representation, with its RLPR part when it has one.
#[derive(Debug, Clone, PartialEq)]
pub struct Encoding {
    /// The learner's input.
    pub encoded: Encoded,
    /// psi'_b (for every kind, so it can be logged and drawn).
    pub rlpr: RlprBits,
    /// The RLPR counts behind the bits.
    pub counts: RlprCounts,
    /// The landmark readings as the representation sees them (after landmarks-off).
    pub landmarks: Vec<Option<LandmarkId>>,
}

/// Detected segments as plain segments, into `out`.
fn lines_into(found: Vec<crate::sensors::DetectedSegment>, out: &mut Vec<Segment2>) {
    out.extend(found.iter().map(|s| {
        let (a, b) = s.ends();
        Segment2::new(a, b)
    }));
}

/// What one encoding fills and the next reuses: encoding runs at every basic action.
#[derive(Default)]
struct Scratch {
    segments: Vec<Segment2>,
    lines: Vec<crate::sensors::ExtractedLine>,
}

thread_local! {
    static SCRATCH: std::cell::RefCell<Scratch> = std::cell::RefCell::new(Scratch::default());
}

/// `f` with this thread's scratch buffers, or fresh ones if a caller up the stack holds them.
fn with_scratch<T>(f: impl FnOnce(&mut Scratch) -> T) -> T {
    SCRATCH.with(|s| match s.try_borrow_mut() {
        Ok(mut s) => f(&mut s),
        Err(_) => f(&mut Scratch::default()),
    })
}

/// The discrete key buffer of `encoded`, emptied, to be filled and put back as a key.
fn take_key(encoded: &mut Encoded) -> Vec<u32> {
    let mut v = match std::mem::replace(encoded, Encoded::Tiles(Vec::new())) {
        Encoded::Key(ObsKey(v)) => v,
        Encoded::Tiles(_) => Vec::new(),
    };
    v.clear();
    v
}

/// The tile buffer of `encoded`, emptied, to be filled and put back as tiles.
fn take_tiles(encoded: &mut Encoded) -> Vec<Tile> {
    let mut v = match std::mem::replace(encoded, Encoded::Tiles(Vec::new())) {
        Encoded::Tiles(v) => v,
        Encoded::Key(_) => Vec::new(),
    };
    v.clear();
    v
}

/// Encodes observations for one robot in one world.
#[derive(Debug, Clone)]
pub struct Encoder {
    config: ReprConfig,
    regions: Regions,
    world: World,
    robot: DiffDrive,
    sensors: Sensors,
    tiles: TileCoder,
}

impl Encoder {
    /// An encoder; `sensors` must be the ones that made the observations.
    pub fn new(
        config: ReprConfig,
        robot: &DiffDrive,
        world: &World,
        sensors: &Sensors,
    ) -> Result<Self> {
        config.validate()?;
        let regions = Regions::new(&robot.footprint, config.near_depth_d * robot.size_m());
        let tiles = match config.kind {
            ReprKind::Coordinates => {
                TileCoder::new(config.coordinates.tilings, Displacement::Asymmetric)
            }
            ReprKind::ColorDistance => {
                TileCoder::new(config.distance.tilings, Displacement::Asymmetric)
            }
            _ => TileCoder::new(config.grlpr_colors, config.grlpr_offsets),
        };
        Ok(Self {
            config,
            regions,
            world: world.clone(),
            robot: robot.clone(),
            sensors: sensors.clone(),
            tiles,
        })
    }

    /// The configuration.
    pub fn config(&self) -> &ReprConfig {
        &self.config
    }

    /// The RLPR regions.
    pub fn regions(&self) -> &Regions {
        &self.regions
    }

    /// Active tiles per input (tile-coded kinds), or 1.
    pub fn tiles_per_input(&self) -> usize {
        if self.config.kind.is_tile_coded() {
            self.tiles.tilings()
        } else {
            1
        }
    }

    /// Whether the learner's input reads the lidar scan (RLPR's segments, or color-distance's
    /// lidar rays); the others read only the landmark rays and the pose.
    pub fn reads_lidar(&self) -> bool {
        self.config.kind.uses_rlpr()
            || (self.config.kind == ReprKind::ColorDistance && self.config.distance.rays > 0)
    }

    /// The segments RLPR sees for an observation, in the robot frame.
    pub fn segments(&self, obs: &Observation) -> Vec<Segment2> {
        let mut out = Vec::new();
        with_scratch(|s| self.segments_into(obs, &mut s.lines, &mut out));
        out
    }

    /// [`Encoder::segments`] into `out` (cleared first), with `lines` for extracted lines.
    fn segments_into(
        &self,
        obs: &Observation,
        lines: &mut Vec<crate::sensors::ExtractedLine>,
        out: &mut Vec<Segment2>,
    ) {
        out.clear();
        match self.config.segments {
            SegmentSource::Lidar => lines_into(crate::sensors::detect_segments(&obs.scan), out),
            SegmentSource::LidarHits => lines_into(crate::sensors::hit_segments(&obs.scan), out),
            SegmentSource::Exact => out.extend(
                segments::exact_segments(
                    &self.world,
                    &obs.pose,
                    &self.sensors.origin_in_world(&obs.pose),
                    self.sensors.lidar_range_m(),
                )
                .into_iter()
                .map(|(_, s)| s),
            ),
            SegmentSource::Extracted => {
                crate::sensors::extract_lines_into(&obs.scan, self.sensors.extractor(), lines);
                out.extend(lines.iter().map(crate::sensors::ExtractedLine::segment));
            }
        }
    }

    /// RLPR counts of an observation.
    pub fn rlpr(&self, obs: &Observation) -> RlprCounts {
        with_scratch(|s| {
            let Scratch { segments, lines } = s;
            self.segments_into(obs, lines, segments);
            rlpr(segments, &self.regions)
        })
    }

    /// The landmark readings after landmarks-off.
    pub fn landmarks(&self, obs: &Observation) -> Vec<Option<LandmarkId>> {
        let mut out = Vec::new();
        self.landmarks_into(obs, &mut out);
        out
    }

    /// [`Encoder::landmarks`] into `out` (cleared first).
    fn landmarks_into(&self, obs: &Observation, out: &mut Vec<Option<LandmarkId>>) {
        out.clear();
        if self.config.landmarks {
            out.extend_from_slice(&obs.landmarks);
        } else {
            out.resize(obs.landmarks.len(), Some(UNKNOWN_CODE));
        }
    }

    /// Whether `landmarks` are what [`Encoder::landmarks`] gives for `obs`.
    fn same_landmarks(&self, obs: &Observation, landmarks: &[Option<LandmarkId>]) -> bool {
        if self.config.landmarks {
            obs.landmarks == landmarks
        } else {
            obs.landmarks.len() == landmarks.len()
                && landmarks.iter().all(|l| *l == Some(UNKNOWN_CODE))
        }
    }

    /// The landmark codes of discrete keys, appended to `out`.
    fn landmark_codes(&self, landmarks: &[Option<LandmarkId>], out: &mut Vec<u32>) {
        out.extend(landmarks.iter().map(|l| match l {
            None => NONE_CODE,
            Some(UNKNOWN_CODE) => UNKNOWN_CODE,
            Some(id) => id.saturating_add(1).min(UNKNOWN_CODE - 1),
        }));
    }

    /// GRLPR's colour index (Sec. 4.3): none 0, landmark L at L + 1, unknown (and any id beyond
    /// the N colours expected) N - 1.
    fn grlpr_index(&self, l: Option<LandmarkId>) -> usize {
        let n = self.config.grlpr_colors;
        match l {
            None => 0,
            Some(UNKNOWN_CODE) => n - 1,
            Some(id) => (id as usize + 1).min(n - 1),
        }
    }

    /// GRLPR's tiles: the colour vector tile-coded, `bits` exact, into `out` (cleared first).
    fn grlpr_tiles(&self, landmarks: &[Option<LandmarkId>], bits: u16, out: &mut Vec<Tile>) {
        let n = self.config.grlpr_colors as f64;
        let colour = |l: &Option<LandmarkId>| self.grlpr_index(*l) as f64 / n;
        // The colour vector on the stack when it is short (it is the 7 landmark rays).
        let mut buf = [0.0f64; 16];
        let long: Vec<f64>;
        let floats: &[f64] = if landmarks.len() <= buf.len() {
            for (f, l) in buf.iter_mut().zip(landmarks) {
                *f = colour(l);
            }
            &buf[..landmarks.len()]
        } else {
            long = landmarks.iter().map(colour).collect();
            &long
        };
        self.tiles.tiles_into(floats, &[], &[i64::from(bits)], out);
    }

    /// Encodes an observation.
    pub fn encode(&self, obs: &Observation) -> Encoding {
        let mut e = Encoding {
            encoded: Encoded::Tiles(Vec::new()),
            rlpr: RlprBits(0),
            counts: RlprCounts {
                tau: [0; 13],
                tau_prime: [0; 8],
            },
            landmarks: Vec::new(),
        };
        self.encode_into(obs, &mut e);
        e
    }

    /// [`Encoder::encode`] into `out`, reusing its buffers: what a run does at every basic
    /// action. `out` must be an encoding by this encoder: GRLPR's tiles are a function of the
    /// landmark readings and the bits alone, so when both are `out`'s already its tiles stay.
    pub(crate) fn encode_into(&self, obs: &Observation, out: &mut Encoding) {
        let counts = self.rlpr(obs);
        let bits = counts.bits();
        let unchanged = out.rlpr == bits && self.same_landmarks(obs, &out.landmarks);
        self.landmarks_into(obs, &mut out.landmarks);
        let landmarks = &out.landmarks;
        let key = |out: &mut Encoded, last: Option<u32>| {
            let mut k = take_key(out);
            self.landmark_codes(landmarks, &mut k);
            k.extend(last);
            *out = Encoded::Key(ObsKey(k));
        };
        let tiles = |out: &mut Encoded, bits: u16| {
            if unchanged && matches!(out, Encoded::Tiles(t) if t.len() == self.tiles.tilings()) {
                return;
            }
            let mut t = take_tiles(out);
            self.grlpr_tiles(landmarks, bits, &mut t);
            *out = Encoded::Tiles(t);
        };
        match self.config.kind {
            ReprKind::ColorOnly => key(&mut out.encoded, None),
            ReprKind::ColorRlpr => key(&mut out.encoded, Some(u32::from(bits.0))),
            ReprKind::NearRlpr => key(&mut out.encoded, Some(u32::from(bits.0 >> 6))),
            ReprKind::ColorGrlpr => tiles(&mut out.encoded, bits.0),
            ReprKind::NearGrlpr => tiles(&mut out.encoded, bits.0 >> 6),
            ReprKind::Coordinates => {
                out.encoded = Encoded::Tiles(metric::coordinate_tiles(
                    &self.tiles,
                    &self.config.coordinates,
                    &obs.pose,
                ));
            }
            ReprKind::ColorDistance => {
                let mut codes = Vec::with_capacity(landmarks.len());
                self.landmark_codes(landmarks, &mut codes);
                let codes: Vec<i64> = codes.into_iter().map(i64::from).collect();
                let d = metric::ray_distances(
                    &self.config.distance,
                    obs,
                    self.sensors.landmark_range_m(),
                );
                out.encoded = Encoded::Tiles(metric::distance_tiles(
                    &self.tiles,
                    &self.config.distance,
                    &d,
                    &codes,
                ));
            }
        }
        out.rlpr = bits;
        out.counts = counts;
    }

    /// The robot.
    pub fn robot(&self) -> &DiffDrive {
        &self.robot
    }
}
