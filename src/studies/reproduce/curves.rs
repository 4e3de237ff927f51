//! `curves/EXPERIMENT.csv`: every training run's learning curve in one file per experiment (the
//! first part of its key: `table1`, `corridors`, `long`, ...), each row its run's key and seed
//! beside the row of its `curve.csv`, runs in the plan's canonical order; small enough to commit
//! beside REPORT.md, so that a reader can check every seed's stability without the run
//! directories.

use super::plan::Plan;
use crate::error::{Result, write_atomic};
use crate::run::curve::{CURVE_FILE, CurveRow, read_rows};
use std::path::{Path, PathBuf};

/// The directory of the files under a reproduction's directory.
pub const DIR: &str = "curves";

/// One experiment's file.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct CurveTable {
    /// The experiment (its runs' keys start with it).
    pub experiment: String,
    /// The file.
    pub path: PathBuf,
    /// Runs in it.
    pub runs: usize,
    /// Rows (tests) in it.
    pub rows: usize,
}

/// The file's header.
pub fn header() -> String {
    format!("key,seed,{}", CurveRow::HEADER)
}

/// Writes one file per experiment of `plan`'s training runs under `out/curves/`, in plan order.
pub fn write(out: &Path, plan: &Plan) -> Result<Vec<CurveTable>> {
    let mut tables: Vec<(String, String, usize, usize)> = Vec::new();
    for t in &plan.trainings {
        let experiment = t.key.split('/').next().unwrap_or(&t.key).to_owned();
        let rows = read_rows(&t.dir(out).join(CURVE_FILE))?;
        let i = match tables.iter().position(|x| x.0 == experiment) {
            Some(i) => i,
            None => {
                tables.push((experiment, format!("{}\n", header()), 0, 0));
                tables.len() - 1
            }
        };
        let table = &mut tables[i];
        for r in &rows {
            table
                .1
                .push_str(&format!("{},{},{}\n", t.key, t.config.seed, r.to_line()));
        }
        table.2 += 1;
        table.3 += rows.len();
    }
    let dir = out.join(DIR);
    if !tables.is_empty() {
        std::fs::create_dir_all(&dir).map_err(|e| crate::error::Error::io(&dir, e))?;
    }
    tables
        .into_iter()
        .map(|(experiment, text, runs, rows)| {
            let path = dir.join(format!("{experiment}.csv"));
            write_atomic(&path, text.as_bytes())?;
            Ok(CurveTable {
                experiment,
                path,
                runs,
                rows,
            })
        })
        .collect()
}
