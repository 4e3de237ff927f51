//! What a sweep's directory says about the sweep: `sweep.json`, the whole configuration of the
//! last command that ran into it and the number of shards it was one of, so that a merge can
//! collect the cells without being told the arguments again. The studies own what the file
//! holds ([`crate::studies::SweepRecord`]); this is how it is kept.

use crate::error::{Error, Result, json_text, write_atomic};
use serde::Serialize;
use serde::de::DeserializeOwned;
use std::path::Path;

/// The file in a sweep's directory.
pub const SWEEP_FILE: &str = "sweep.json";

/// Records `record` in `out` (created). Every shard of one sweep writes the same bytes, so the
/// file is rewritten only when they differ.
pub fn save<T: Serialize>(out: &Path, record: &T) -> Result<()> {
    let path = out.join(SWEEP_FILE);
    let json = json_text(&path, record)?;
    if std::fs::read(&path).is_ok_and(|have| have == json.as_bytes()) {
        return Ok(());
    }
    std::fs::create_dir_all(out).map_err(|e| Error::io(out, e))?;
    write_atomic(&path, json.as_bytes())
}

/// The record in `out`.
pub fn load<T: DeserializeOwned>(out: &Path) -> Result<T> {
    let path = out.join(SWEEP_FILE);
    if !path.exists() {
        return Err(Error::config(
            "out",
            format!(
                "{} holds no sweep ({SWEEP_FILE} is missing); give the directory a sweep \
                 (a reproduction, a transfer study, the seeds of a training run) wrote into",
                out.display()
            ),
        ));
    }
    serde_json::from_str(&crate::error::read_to_string(&path)?)
        .map_err(|e| Error::invalid(&path, "-", e.to_string()))
}

/// Claims `out` for a study whose settings are `want`, kept in `out/file`: a directory that holds
/// a study with other settings is refused (its cells would be mixed into the tables), with the
/// message `other` makes from the settings found; an unclaimed one is created and claimed.
pub fn claim<T>(out: &Path, file: &str, want: &T, other: impl FnOnce(&T) -> String) -> Result<()>
where
    T: Serialize + DeserializeOwned + PartialEq,
{
    let path = out.join(file);
    if path.exists() {
        let text = crate::error::read_to_string(&path)?;
        let have: T =
            serde_json::from_str(&text).map_err(|e| Error::invalid(&path, "-", e.to_string()))?;
        if &have != want {
            return Err(Error::config("out", other(&have)));
        }
        return Ok(());
    }
    std::fs::create_dir_all(out).map_err(|e| Error::io(out, e))?;
    let json = serde_json::to_string_pretty(want)
        .map_err(|e| Error::invalid(&path, "-", e.to_string()))?;
    write_atomic(&path, json.as_bytes())
}
