//! Recording every K-th training episode of a run to its own MCAP file.

use super::train::EpisodeRecorder;
use crate::env::{ClosingObserver, NavEnv};
use crate::error::{Error, Result};
use crate::record::{Recorder, RecordingSetup, RunKind};
use std::path::{Path, PathBuf};

/// Records training episodes 0, K, 2K, ... of every run to `DIR/RUN_episode-NNNNNN.mcap`.
#[derive(Debug, Clone)]
pub struct RecordEvery {
    every: u64,
    dir: PathBuf,
}

impl RecordEvery {
    /// Checks K and makes the directory, so that a bad one fails before training.
    pub fn new(every: u64, dir: &Path) -> Result<Self> {
        if every == 0 {
            return Err(Error::config("record.every", "0; expected at least 1"));
        }
        if dir.exists() && !dir.is_dir() {
            return Err(Error::io(
                dir,
                std::io::Error::new(
                    std::io::ErrorKind::NotADirectory,
                    "is not a directory; recordings go into a directory",
                ),
            ));
        }
        std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
        Ok(Self {
            every,
            dir: dir.to_path_buf(),
        })
    }

    /// Where episode `episode` of run `run` is recorded.
    pub fn path(&self, run: &str, episode: u64) -> PathBuf {
        self.dir.join(format!("{run}_episode-{episode:06}.mcap"))
    }
}

impl EpisodeRecorder for RecordEvery {
    fn open(
        &self,
        env: &NavEnv,
        run: &str,
        episode: u64,
    ) -> Result<Option<Box<dyn ClosingObserver>>> {
        if !episode.is_multiple_of(self.every) {
            return Ok(None);
        }
        let setup = RecordingSetup::for_env(env, RunKind::Training);
        let recorder = Recorder::to_file(setup, &self.path(run, episode))?;
        Ok(Some(Box::new(recorder)))
    }
}
