//! Representations: what the learner sees of an [`Observation`](crate::sensors::Observation). Each maps it to a discrete key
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

mod encoder;
pub mod grlpr;
pub mod metric;
pub mod rlpr;
pub mod segments;

pub use encoder::Encoder;

pub use metric::{CoordinateTiling, DistanceTiling};
pub use rlpr::{BIT_NAMES, REGION_NAMES, Regions, RlprBits, RlprCounts, rlpr};
pub use segments::SegmentSource;

use crate::error::{Error, Result};
use crate::tiles::{Displacement, Tile};
use crate::world::{LandmarkId, World};
use serde::{Deserialize, Serialize};

/// Key code of "no landmark seen" in discrete keys.
pub const NONE_CODE: u32 = 0;
/// Key code of the unknown colour (landmarks off).
pub const UNKNOWN_CODE: u32 = u32::MAX;

/// The representations of the paper.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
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

    /// GRLPR kinds: how many RLPR patterns their tiles are keyed by (psi'_b's 11 bits: 2048; the
    /// near bits' 5: 32); none for the other kinds.
    pub fn grlpr_patterns(self) -> Option<u32> {
        match self {
            ReprKind::ColorGrlpr => Some(1 << 11),
            ReprKind::NearGrlpr => Some(1 << 5),
            _ => None,
        }
    }

    /// GRLPR kinds: the RLPR pattern of `bits` as their tiles name it (the integer hashed beside
    /// the tile-coded colours: psi'_b, or only its near bits tau(R9..R13)); none for the others.
    pub fn grlpr_pattern(self, bits: RlprBits) -> Option<u32> {
        match self {
            ReprKind::ColorGrlpr => Some(u32::from(bits.0)),
            ReprKind::NearGrlpr => Some(u32::from(bits.0 >> 6)),
            _ => None,
        }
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
    /// The paper's 25 by default (Sec. 4.3: "tile coding with 25 tilings is chosen when using
    /// GRLPR in this work"); [`ReprConfig::for_world`] takes the training world's count instead.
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

    /// The paper's defaults with GRLPR's N (its colours and tilings) the colours `world` shows
    /// ([`colors_expected`]) instead of the paper's 25: an explicit choice (`qnav train
    /// --grlpr-colors world`, the protocol value `world`), never the default. The one place that
    /// chooses N from a world.
    pub fn for_world(kind: ReprKind, world: &World) -> Self {
        Self {
            grlpr_colors: colors_expected(world),
            ..Self::new(kind)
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
        if self.grlpr_colors < 3 || self.grlpr_colors > MAX_TILINGS {
            return bad(
                "repr.grlpr_colors",
                format!(
                    "{}; expected 3 (none, one landmark, unknown) to {MAX_TILINGS} (each colour \
                     is a tiling, an active tile every step)",
                    self.grlpr_colors
                ),
            );
        }
        for (field, n) in [
            ("repr.coordinates.tilings", self.coordinates.tilings),
            ("repr.distance.tilings", self.distance.tilings),
        ] {
            if n > MAX_TILINGS {
                return bad(
                    field,
                    format!("{n}; expected 1 to {MAX_TILINGS} (an active tile every step each)"),
                );
            }
        }
        if self.distance.rays > MAX_DISTANCE_RAYS {
            return bad(
                "repr.distance.rays",
                format!(
                    "{}; expected 0 (the landmark rays) to {MAX_DISTANCE_RAYS} lidar rays (one a \
                     degree; more repeat rays)",
                    self.distance.rays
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

/// The most tilings a tile-coded representation may have (GRLPR's colours, the coordinate and
/// distance tilings): 4096. Each tiling is one active tile of every step and of every update;
/// the paper's office needs 24 colours, tile-coding baselines use 8 to 64 tilings, and a world
/// with a landmark on every metre of a large building's walls a few hundred colours.
pub const MAX_TILINGS: usize = 4096;

/// The most lidar rays color-distance may read: 360, one a degree; the lidar has 72.
pub const MAX_DISTANCE_RAYS: usize = 360;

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

impl Encoded {
    /// Makes `self` a copy of `other`, reusing its buffer when both are of one kind (an
    /// environment compares every basic action's encoding with the one before).
    pub fn copy_from(&mut self, other: &Encoded) {
        match (self, other) {
            (Encoded::Key(a), Encoded::Key(b)) => a.0.clone_from(&b.0),
            (Encoded::Tiles(a), Encoded::Tiles(b)) => a.clone_from(b),
            (me, _) => *me = other.clone(),
        }
    }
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
    /// GRLPR kinds: the RLPR pattern its tiles are keyed by ([`ReprKind::grlpr_pattern`]); none
    /// for the others.
    pub pattern: Option<u32>,
}
