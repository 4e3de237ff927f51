//! `--seeds` and `--train-seeds`, one syntax with one meaning in every command: `N` is the N
//! seeds 0 to N-1, `A..B` the seeds A to B-1 (so `3` and `0..3` are the same three seeds).
//! `train` runs any such list; `reproduce` and `transfer` number their seeds from 0, so they take
//! a list that starts there.

use crate::error::{Error, Result};

/// A list of consecutive seeds, `first` to `end - 1`; never empty.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Seeds {
    /// The first seed.
    pub first: u64,
    /// One past the last seed.
    pub end: u64,
}

impl Seeds {
    /// The seeds in order.
    pub fn list(self) -> Vec<u64> {
        (self.first..self.end).collect()
    }

    /// The count of a list that must start at seed 0, for a command that numbers its seeds from
    /// 0 (`reproduce`, `transfer`); `flag` and `command` name them in the error.
    pub fn count_from_zero(self, flag: &str, command: &str) -> Result<u64> {
        if self.first == 0 {
            return Ok(self.end);
        }
        Err(Error::usage(
            flag,
            format!(
                "{}..{} starts at seed {}; {command} runs the seeds from 0, so give a count \
                 (`{}` is the seeds 0 to {})",
                self.first,
                self.end,
                self.first,
                self.end,
                self.end - 1
            ),
        ))
    }
}

/// Parses `N` (N >= 1) or `A..B` (A < B), for clap.
pub fn parse(s: &str) -> std::result::Result<Seeds, String> {
    let number = |v: &str| {
        v.trim()
            .parse::<u64>()
            .map_err(|_| format!("{v:?} is not a whole number; expected N (the seeds 0 to N-1) or A..B (the seeds A to B-1), like 3 or 0..3"))
    };
    let seeds = match s.split_once("..") {
        Some((a, b)) => Seeds {
            first: number(a)?,
            end: number(b)?,
        },
        None => Seeds {
            first: 0,
            end: number(s)?,
        },
    };
    if seeds.end <= seeds.first {
        return Err(format!(
            "{s} is no seeds; expected N >= 1 (the seeds 0 to N-1) or A..B with A < B (the seeds A to B-1)"
        ));
    }
    Ok(seeds)
}
