//! Domain randomisation: a dynamics profile whose fields are drawn per training episode from
//! ranges, `FIELD=LO..HI`, so that a policy trained under varied dynamics can be compared with
//! one trained under fixed dynamics.

use super::DynamicsProfile;
use crate::error::{Error, Result};
use rand::Rng;
use serde::{Deserialize, Serialize};

/// One randomised field of a dynamics profile: drawn uniformly from `lo..=hi` per episode.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Randomize {
    /// A numeric field, like `wheel_slip_frac` or `physics.mass_scale`.
    pub field: String,
    /// Lowest value.
    pub lo: f64,
    /// Highest value.
    pub hi: f64,
}

impl Randomize {
    /// Parses `FIELD=LO..HI`; both ends must be valid settings of the field. Errors are on the
    /// config field `randomize`.
    pub fn parse(s: &str) -> Result<Self> {
        let bad = |m: String| Error::config("randomize", m);
        let form = || {
            bad(format!(
                "{s:?}; expected FIELD=LO..HI like wheel_slip_frac=0..0.2"
            ))
        };
        let (field, range) = s.split_once('=').ok_or_else(form)?;
        let (lo, hi) = range.split_once("..").ok_or_else(form)?;
        let num = |v: &str| {
            v.trim()
                .parse::<f64>()
                .map_err(|_| bad(format!("{v:?} in {s:?} is not a number")))
        };
        let r = Self {
            field: field.trim().to_owned(),
            lo: num(lo)?,
            hi: num(hi)?,
        };
        r.validate(&DynamicsProfile::paper())?;
        Ok(r)
    }

    /// Parses every `FIELD=LO..HI` of a command line; a field may be randomised once (a second
    /// range would silently replace the first's draw).
    pub fn parse_all<S: AsRef<str>>(specs: &[S]) -> Result<Vec<Self>> {
        let ranges = specs
            .iter()
            .map(|s| Self::parse(s.as_ref()))
            .collect::<Result<Vec<_>>>()?;
        distinct(&ranges)?;
        Ok(ranges)
    }

    /// Checks that `lo <= hi` and that both are valid settings of the field in `base`.
    pub fn validate(&self, base: &DynamicsProfile) -> Result<()> {
        let spec = format!(
            "{}={}..{}",
            self.field,
            crate::error::num(self.lo),
            crate::error::num(self.hi)
        );
        if self
            .lo
            .partial_cmp(&self.hi)
            .is_none_or(std::cmp::Ordering::is_gt)
        {
            return Err(Error::config(
                "randomize",
                format!("{spec}: not a range from low to high"),
            ));
        }
        for v in [self.lo, self.hi] {
            base.clone()
                .set(&format!("{}={v}", self.field))
                .map_err(|e| match e {
                    Error::Config { field, message } if field == self.field => {
                        Error::config("randomize", format!("{spec}: {message}"))
                    }
                    Error::Config { field, message } => {
                        Error::config("randomize", format!("{spec}: {field}: {message}"))
                    }
                    e => e,
                })?;
        }
        Ok(())
    }
}

/// Refuses a field that two ranges randomise.
pub fn distinct(ranges: &[Randomize]) -> Result<()> {
    for (i, r) in ranges.iter().enumerate() {
        if let Some(first) = ranges[..i].iter().find(|f| f.field == r.field) {
            return Err(Error::config(
                "randomize",
                format!(
                    "{} is randomised twice ({}..{} and {}..{}); give each field one range",
                    r.field,
                    crate::error::num(first.lo),
                    crate::error::num(first.hi),
                    crate::error::num(r.lo),
                    crate::error::num(r.hi)
                ),
            ));
        }
    }
    Ok(())
}

/// `base` with every field of `ranges` drawn from `rng`, named `base~randomized`. A field of
/// whole numbers (`physics.solver_iterations`) is drawn from the whole numbers of its range,
/// each as likely.
pub fn draw<R: Rng + ?Sized>(
    base: &DynamicsProfile,
    ranges: &[Randomize],
    rng: &mut R,
) -> Result<DynamicsProfile> {
    let mut p = base.clone();
    for r in ranges {
        let v = if r.hi <= r.lo {
            r.lo
        } else if base.takes_whole_number(&r.field)? {
            // Whole ends, checked when the range was parsed, within 0 to 1e9.
            rng.random_range(r.lo as u64..=r.hi as u64) as f64
        } else {
            rng.random_range(r.lo..=r.hi)
        };
        p.set(&format!("{}={v}", r.field))?;
    }
    p.name = format!("{}~randomized", base.name);
    Ok(p)
}
