//! `curve.csv`, a run's learning curve: one row per greedy test. [`CurveRow`] is the only writer
//! and reader of its lines, so the header, the columns and their precision live in one place.

use crate::error::{Error, Result};
use crate::plot::curves::{Curve, Metric};
use serde::{Deserialize, Serialize};
use std::io::Write;
use std::path::{Path, PathBuf};

/// The file name of a run's curve.
pub const CURVE_FILE: &str = "curve.csv";

/// One test of a run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CurveRow {
    /// Training episodes done before the test.
    pub episode: u64,
    /// Training collisions so far.
    pub train_collisions: u64,
    /// Training episodes that reached the goal so far.
    pub train_successes: u64,
    /// Test runs that reached the goal.
    pub test_successes: usize,
    /// Test runs (starts).
    pub test_starts: usize,
    /// Test runs that collided.
    pub test_collisions: usize,
    /// Test runs cut by the action cap.
    pub test_truncations: usize,
    /// Mean qualitative actions per test run (written to 2 decimals).
    pub mean_qualitative_actions: f64,
    /// Mean basic actions per test run (written to 2 decimals).
    pub mean_basic_actions: f64,
}

impl CurveRow {
    /// The header line.
    pub const HEADER: &str = "episode,train_collisions,train_successes,test_successes,test_starts,test_collisions,test_truncations,mean_qualitative_actions,mean_basic_actions";

    /// The row as a line (without the newline).
    pub fn to_line(&self) -> String {
        format!(
            "{},{},{},{},{},{},{},{:.2},{:.2}",
            self.episode,
            self.train_collisions,
            self.train_successes,
            self.test_successes,
            self.test_starts,
            self.test_collisions,
            self.test_truncations,
            self.mean_qualitative_actions,
            self.mean_basic_actions
        )
    }

    /// Parses a line; `None` if it is not a complete row.
    pub fn parse(line: &str) -> Option<Self> {
        let f: Vec<&str> = line.trim_end().split(',').collect();
        if f.len() != 9 {
            return None;
        }
        Some(Self {
            episode: f[0].parse().ok()?,
            train_collisions: f[1].parse().ok()?,
            train_successes: f[2].parse().ok()?,
            test_successes: f[3].parse().ok()?,
            test_starts: f[4].parse().ok()?,
            test_collisions: f[5].parse().ok()?,
            test_truncations: f[6].parse().ok()?,
            mean_qualitative_actions: f[7].parse().ok()?,
            mean_basic_actions: f[8].parse().ok()?,
        })
    }

    /// The value a figure of `metric` plots.
    pub fn value(&self, metric: Metric) -> f64 {
        match metric {
            Metric::Successes => self.test_successes as f64,
            Metric::TestCollisions => self.test_collisions as f64,
            Metric::TrainCollisions => self.train_collisions as f64,
            Metric::BasicActions => self.mean_basic_actions,
        }
    }
}

/// Starts an empty curve (its header) at `path`.
pub fn create(path: &Path) -> Result<()> {
    crate::error::write_atomic(path, format!("{}\n", CurveRow::HEADER).as_bytes())
}

/// Appends one row and flushes it to disk, so a killed run keeps every finished test.
pub fn append(path: &Path, row: &CurveRow) -> Result<()> {
    let mut f = std::fs::OpenOptions::new()
        .append(true)
        .open(path)
        .map_err(|e| Error::io(path, e))?;
    writeln!(f, "{}", row.to_line())
        .and_then(|()| f.sync_data())
        .map_err(|e| Error::io(path, e))
}

/// Every row of the curve at `path`; a line that is not a row is an error naming it.
pub fn read_rows(path: &Path) -> Result<Vec<CurveRow>> {
    let text = crate::error::read_to_string(path)?;
    let mut lines = text.lines();
    if lines.next() != Some(CurveRow::HEADER) {
        return Err(Error::invalid(
            path,
            "header",
            format!("expected {:?}; is this a qnav curve?", CurveRow::HEADER),
        ));
    }
    lines
        .enumerate()
        .map(|(i, line)| {
            CurveRow::parse(line).ok_or_else(|| {
                Error::invalid(
                    path,
                    format!("line {}", i + 2),
                    "expected 9 comma-separated numbers",
                )
            })
        })
        .collect()
}

/// Drops rows past `episodes` (written after the last saved policy by a killed run).
pub fn truncate(path: &Path, episodes: u64) -> Result<()> {
    let text = crate::error::read_to_string(path)?;
    let mut out = String::new();
    for (i, line) in text.lines().enumerate() {
        let keep = i == 0 || CurveRow::parse(line).is_some_and(|r| r.episode <= episodes);
        if keep {
            out.push_str(line);
            out.push('\n');
        }
    }
    crate::error::write_atomic(path, out.as_bytes())
}

/// One metric of the run in `dir`, labelled with the directory's name.
pub fn read_curve(dir: &Path, metric: Metric) -> Result<Curve> {
    let rows = read_rows(&dir.join(CURVE_FILE))?;
    let label = dir.file_name().map_or_else(
        || dir.display().to_string(),
        |n| n.to_string_lossy().into_owned(),
    );
    Ok(Curve {
        label,
        points: rows
            .iter()
            .map(|r| (r.episode as f64, r.value(metric)))
            .collect(),
    })
}

/// The run directories under `dir`: itself if it holds a `curve.csv`, else its `seed-*` children
/// (any child with a curve), sorted by name.
pub fn run_dirs(dir: &Path) -> Result<Vec<PathBuf>> {
    if dir.join(CURVE_FILE).is_file() {
        return Ok(vec![dir.to_path_buf()]);
    }
    let mut out: Vec<PathBuf> = std::fs::read_dir(dir)
        .map_err(|e| Error::io(dir, e))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.join(CURVE_FILE).is_file())
        .collect();
    out.sort();
    if out.is_empty() {
        return Err(Error::invalid(
            dir,
            "-",
            "no curve.csv and no run directories with one",
        ));
    }
    Ok(out)
}
