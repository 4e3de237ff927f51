//! What a Gymnasium observation holds ([`Layout`]: which parts, in which form) and one observation's
//! values ([`ObsData`]), turned into fresh numpy arrays for one environment or a batch.

use crate::errors::value_error;
use crate::ndarray::{array, vector};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyString};
use qnav::NavEnv;
use qnav::repr::{Encoding, ReprKind, UNKNOWN_CODE};

/// One part of an observation.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Part {
    /// psi_a: the colour each landmark ray sees first (0 none, landmark L at L + 1, the unknown
    /// colour last), `MultiDiscrete`.
    Landmarks,
    /// psi'_b: the 11 RLPR bits in the paper's order, `MultiBinary(11)`.
    Rlpr,
    /// tau(R9..R13): the near-region bits the `near-*` representations see, `MultiBinary(5)`.
    NearRlpr,
    /// Distance along each landmark ray to the first wall, metres (the range when nothing is
    /// within it), `Box`.
    Distances,
    /// Range of each lidar ray, metres (the range when nothing is within it), `Box`.
    Lidar,
    /// Ground-truth pose (x_m, y_m, heading_rad in [-pi, pi]), `Box`: the coordinate baseline.
    Pose,
}

impl Part {
    /// Every part, in the order a flat observation concatenates them.
    pub const ALL: [Part; 6] = [
        Part::Landmarks,
        Part::Rlpr,
        Part::NearRlpr,
        Part::Distances,
        Part::Lidar,
        Part::Pose,
    ];

    /// The key in a `Dict` observation.
    pub fn name(self) -> &'static str {
        match self {
            Part::Landmarks => "landmarks",
            Part::Rlpr => "rlpr",
            Part::NearRlpr => "near_rlpr",
            Part::Distances => "distances",
            Part::Lidar => "lidar",
            Part::Pose => "pose",
        }
    }

    /// The key as an interned Python string, made once per interpreter (no string per step).
    fn py_name<'py>(self, py: Python<'py>) -> &'py Bound<'py, PyString> {
        match self {
            Part::Landmarks => pyo3::intern!(py, "landmarks"),
            Part::Rlpr => pyo3::intern!(py, "rlpr"),
            Part::NearRlpr => pyo3::intern!(py, "near_rlpr"),
            Part::Distances => pyo3::intern!(py, "distances"),
            Part::Lidar => pyo3::intern!(py, "lidar"),
            Part::Pose => pyo3::intern!(py, "pose"),
        }
    }

    fn parse(name: &str) -> Option<Part> {
        Part::ALL.into_iter().find(|p| p.name() == name)
    }

    /// Whether its values are discrete (a flat `MultiDiscrete` or a key can hold it).
    pub fn is_discrete(self) -> bool {
        matches!(self, Part::Landmarks | Part::Rlpr | Part::NearRlpr)
    }

    /// Whether it reads the lidar scan (RLPR's segments come from it, and the ranges are it).
    fn reads_scan(self) -> bool {
        matches!(self, Part::Rlpr | Part::NearRlpr | Part::Lidar)
    }

    /// Bits of an RLPR part.
    fn bits(self) -> u32 {
        match self {
            Part::Rlpr => 11,
            Part::NearRlpr => 5,
            _ => 0,
        }
    }
}

/// How the parts are put together.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Form {
    /// A `Dict` space, one key per part.
    Dict,
    /// The one part's own space.
    Single,
    /// One `MultiDiscrete` of the parts concatenated (landmarks, then bits).
    Flat,
    /// One `Discrete` integer for tabular learning: the landmark colours in base N, then the bits.
    Key,
}

impl Form {
    /// Its name, as `obs=` takes it (`single` is a part's name).
    pub fn name(self) -> &'static str {
        match self {
            Form::Dict => "dict",
            Form::Single => "single",
            Form::Flat => "flat",
            Form::Key => "key",
        }
    }
}

/// The observation of an environment.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Layout {
    /// The form.
    pub form: Form,
    /// The parts in [`Part::ALL`]'s order, each once.
    pub parts: Vec<Part>,
    /// Colours a landmark reading takes (N: none, the world's landmarks, unknown).
    pub colors: u64,
    /// Landmark rays.
    pub landmark_rays: usize,
}

/// What a representation's learner sees, as parts: the default observation.
pub fn default_parts(kind: ReprKind) -> Vec<Part> {
    match kind {
        ReprKind::Coordinates => vec![Part::Pose],
        ReprKind::ColorOnly => vec![Part::Landmarks],
        ReprKind::ColorDistance => vec![Part::Landmarks, Part::Distances],
        ReprKind::ColorRlpr | ReprKind::ColorGrlpr => vec![Part::Landmarks, Part::Rlpr],
        ReprKind::NearRlpr | ReprKind::NearGrlpr => vec![Part::Landmarks, Part::NearRlpr],
    }
}

impl Layout {
    /// The layout `obs` asks for: `None` or `"dict"` (the representation's parts as a `Dict`),
    /// `"flat"`, `"key"`, one part's name, or a sequence of part names (a `Dict` of those).
    pub fn parse(
        obs: Option<&Bound<'_, PyAny>>,
        kind: ReprKind,
        colors: u64,
        landmark_rays: usize,
    ) -> PyResult<Layout> {
        let names = || {
            Part::ALL
                .iter()
                .map(|p| format!("{:?}", p.name()))
                .collect::<Vec<_>>()
                .join(", ")
        };
        let expected = || {
            format!(
                "expected \"dict\", \"flat\", \"key\", one of {} or a list of them",
                names()
            )
        };
        let (form, mut parts) = match obs {
            None => (Form::Dict, default_parts(kind)),
            Some(o) if o.is_instance_of::<PyString>() => {
                let s: String = o.extract()?;
                match s.as_str() {
                    "dict" => (Form::Dict, default_parts(kind)),
                    "flat" => (Form::Flat, default_parts(kind)),
                    "key" => (Form::Key, default_parts(kind)),
                    other => match Part::parse(other) {
                        Some(p) => (Form::Single, vec![p]),
                        None => return Err(value_error("obs", format!("{s:?}; {}", expected()))),
                    },
                }
            }
            Some(o) => {
                let items: Vec<String> = o
                    .extract()
                    .map_err(|_| value_error("obs", format!("{}; {}", describe(o), expected())))?;
                let mut parts = Vec::new();
                for item in &items {
                    let p = Part::parse(item).ok_or_else(|| {
                        value_error(
                            "obs",
                            format!("unknown part {item:?}; expected some of {}", names()),
                        )
                    })?;
                    if parts.contains(&p) {
                        return Err(value_error("obs", format!("{item:?} is given twice")));
                    }
                    parts.push(p);
                }
                if parts.is_empty() {
                    return Err(value_error(
                        "obs",
                        format!("an empty list; expected some of {}", names()),
                    ));
                }
                (Form::Dict, parts)
            }
        };
        parts.sort();
        let layout = Layout {
            form,
            parts,
            colors,
            landmark_rays,
        };
        if matches!(form, Form::Flat | Form::Key)
            && let Some(p) = layout.parts.iter().find(|p| !p.is_discrete())
        {
            return Err(value_error(
                "obs",
                format!(
                    "{:?} needs a discrete observation (landmarks and RLPR bits), but {} \
                         observes {:?}; use obs=\"dict\" (and gymnasium.wrappers.FlattenObservation)",
                    form.name(),
                    kind.name(),
                    p.name()
                ),
            ));
        }
        if form == Form::Key && layout.key_size().is_none() {
            return Err(value_error(
                "obs",
                format!(
                    "\"key\": {colors}^{landmark_rays} landmark colours times the RLPR values \
                     exceed 2^63 keys; use obs=\"flat\""
                ),
            ));
        }
        Ok(layout)
    }

    /// Whether a part reads the lidar scan: then every step takes it, even where the
    /// representation alone would leave it out.
    pub fn reads_scan(&self) -> bool {
        self.parts.iter().any(|p| p.reads_scan())
    }

    /// Whether it holds `part`.
    pub fn has(&self, part: Part) -> bool {
        self.parts.contains(&part)
    }

    /// Bits of the RLPR part, if there is one.
    fn bits(&self) -> u32 {
        self.parts.iter().map(|p| p.bits()).sum()
    }

    /// Number of distinct keys (`Discrete(n)`), if it fits in an `i64`.
    pub fn key_size(&self) -> Option<u64> {
        let mut n: u128 = 1;
        if self.has(Part::Landmarks) {
            for _ in 0..self.landmark_rays {
                n = n.checked_mul(u128::from(self.colors))?;
            }
        }
        n = n.checked_mul(1u128 << self.bits())?;
        u64::try_from(n).ok().filter(|n| *n <= i64::MAX as u64)
    }

    /// Length of a flat observation.
    pub fn flat_len(&self) -> usize {
        let lm = if self.has(Part::Landmarks) {
            self.landmark_rays
        } else {
            0
        };
        lm + self.bits() as usize
    }

    /// The parts in a `Dict`'s key order (Gymnasium sorts a `Dict` space's keys).
    pub fn dict_order(&self) -> Vec<Part> {
        let mut v = self.parts.clone();
        v.sort_by_key(|p| p.name());
        v
    }
}

/// A Python value's type, for a message.
fn describe(o: &Bound<'_, PyAny>) -> String {
    o.get_type()
        .name()
        .map_or_else(|_| "a value".to_owned(), |n| format!("a {n}"))
}

/// One observation's values, for the parts a layout holds (the others stay empty).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ObsData {
    /// Colour index of each landmark ray.
    pub colors: Vec<i64>,
    /// psi'_b.
    pub bits: u16,
    /// Landmark ray distances, metres.
    pub distances: Vec<f32>,
    /// Lidar ranges, metres.
    pub lidar: Vec<f32>,
    /// Pose within the space's bounds.
    pub pose: [f32; 3],
}

/// Pose bounds of an observation space: (low, high) of (x_m, y_m, heading_rad).
pub type PoseBounds = ([f32; 3], [f32; 3]);

impl ObsData {
    /// The values of `env`'s current observation, as seen through `encoding`.
    pub fn new(layout: &Layout, env: &NavEnv, encoding: &Encoding, bounds: &PoseBounds) -> Self {
        let mut d = ObsData {
            bits: encoding.rlpr.0,
            ..ObsData::default()
        };
        let obs = env.observation();
        if layout.has(Part::Landmarks) {
            let n = layout.colors as i64;
            d.colors = encoding
                .landmarks
                .iter()
                .map(|l| match l {
                    None => 0,
                    Some(UNKNOWN_CODE) => n - 1,
                    // Landmark L is colour L + 1; an id beyond the world's (none in a validated
                    // world) reads as unknown rather than leaving the space.
                    Some(id) => (i64::from(*id) + 1).min(n - 1),
                })
                .collect();
        }
        if layout.has(Part::Distances) {
            let range = env.sensors().landmark_range_m();
            d.distances = obs
                .landmark_distances_m
                .iter()
                .map(|x| x.unwrap_or(range).clamp(0.0, range) as f32)
                .collect();
        }
        if layout.has(Part::Lidar) {
            let range = obs.scan.range_m;
            d.lidar = obs
                .scan
                .hits
                .iter()
                .map(|h| h.map_or(range, |h| h.distance_m).clamp(0.0, range) as f32)
                .collect();
        }
        if layout.has(Part::Pose) {
            let p = obs.pose;
            let h = qnav::geom::wrap_angle(p.heading_rad);
            let raw = [p.x_m as f32, p.y_m as f32, h as f32];
            // Only a robot outside every wall could leave the bounds; clipping keeps the
            // observation inside its space even then.
            d.pose = std::array::from_fn(|i| raw[i].clamp(bounds.0[i], bounds.1[i]));
        }
        d
    }

    /// The discrete parts concatenated: colours, then bits.
    fn flat(&self, layout: &Layout) -> Vec<i64> {
        let mut v = Vec::with_capacity(layout.flat_len());
        v.extend_from_slice(&self.colors);
        for (part, shift) in [(Part::Rlpr, 0u32), (Part::NearRlpr, 6)] {
            if layout.has(part) {
                v.extend((0..part.bits()).map(|i| i64::from(self.bits >> (shift + i) & 1)));
            }
        }
        v
    }

    /// The key: colours in base N, then the bits.
    pub fn key(&self, layout: &Layout) -> u64 {
        let mut k: u64 = 0;
        for c in &self.colors {
            k = k * layout.colors + *c as u64;
        }
        if layout.has(Part::Rlpr) {
            k = (k << 11) | u64::from(self.bits);
        }
        if layout.has(Part::NearRlpr) {
            k = (k << 5) | u64::from(self.bits >> 6);
        }
        k
    }

    /// Bits of an RLPR part as 0/1.
    fn part_bits(&self, part: Part) -> Vec<i8> {
        let shift = if part == Part::NearRlpr { 6 } else { 0 };
        (0..part.bits())
            .map(|i| (self.bits >> (shift + i) & 1) as i8)
            .collect()
    }

    /// One part as a fresh 1-D array.
    fn part_array<'py>(&self, py: Python<'py>, part: Part) -> PyResult<Bound<'py, PyAny>> {
        match part {
            Part::Landmarks => vector(py, &self.colors),
            Part::Rlpr | Part::NearRlpr => vector(py, &self.part_bits(part)),
            Part::Distances => vector(py, &self.distances),
            Part::Lidar => vector(py, &self.lidar),
            Part::Pose => vector(py, &self.pose),
        }
    }

    /// The observation of one environment: fresh arrays, never a buffer shared with another
    /// call (a reused buffer would make Gymnasium's determinism check pass falsely).
    pub fn to_py<'py>(&self, py: Python<'py>, layout: &Layout) -> PyResult<Bound<'py, PyAny>> {
        Ok(match layout.form {
            Form::Dict => {
                let d = PyDict::new(py);
                for part in layout.dict_order() {
                    d.set_item(part.py_name(py), self.part_array(py, part)?)?;
                }
                d.into_any()
            }
            Form::Single => self.part_array(py, layout.parts[0])?,
            Form::Flat => vector(py, &self.flat(layout))?,
            Form::Key => self.key(layout).into_pyobject(py)?.into_any(),
        })
    }
}

/// Rows of equal length stacked into a fresh 2-D array.
fn stack<'py, T: crate::ndarray::Element>(
    py: Python<'py>,
    rows: impl ExactSizeIterator<Item = Vec<T>>,
    width: usize,
) -> PyResult<Bound<'py, PyAny>> {
    let n = rows.len();
    let mut flat = Vec::with_capacity(n * width);
    for r in rows {
        flat.extend(r);
    }
    array(py, &[n, width], &flat)
}

/// One part for a batch, shape (N, len).
fn batch_part<'py>(
    py: Python<'py>,
    layout: &Layout,
    batch: &[&ObsData],
    part: Part,
) -> PyResult<Bound<'py, PyAny>> {
    let rows = batch.iter();
    match part {
        Part::Landmarks => stack(py, rows.map(|d| d.colors.clone()), layout.landmark_rays),
        Part::Rlpr | Part::NearRlpr => {
            stack(py, rows.map(|d| d.part_bits(part)), part.bits() as usize)
        }
        Part::Distances => stack(py, rows.map(|d| d.distances.clone()), layout.landmark_rays),
        Part::Lidar => {
            let width = batch.first().map_or(0, |d| d.lidar.len());
            stack(py, rows.map(|d| d.lidar.clone()), width)
        }
        Part::Pose => stack(py, rows.map(|d| d.pose.to_vec()), 3),
    }
}

/// The observations of a batch of environments, batched as Gymnasium's `batch_space` batches the
/// single space: each array gains a leading axis of length N.
pub fn batch_to_py<'py>(
    py: Python<'py>,
    layout: &Layout,
    batch: &[&ObsData],
) -> PyResult<Bound<'py, PyAny>> {
    Ok(match layout.form {
        Form::Dict => {
            let d = PyDict::new(py);
            for part in layout.dict_order() {
                d.set_item(part.py_name(py), batch_part(py, layout, batch, part)?)?;
            }
            d.into_any()
        }
        Form::Single => batch_part(py, layout, batch, layout.parts[0])?,
        Form::Flat => stack(py, batch.iter().map(|d| d.flat(layout)), layout.flat_len())?,
        Form::Key => {
            let keys: Vec<i64> = batch.iter().map(|d| d.key(layout) as i64).collect();
            vector(py, &keys)?
        }
    })
}

/// The part names, for Python to build the spaces from.
pub fn part_names<'py>(py: Python<'py>, layout: &Layout) -> PyResult<Bound<'py, PyList>> {
    PyList::new(py, layout.parts.iter().map(|p| p.name()))
}
