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
    /// Parses `FIELD=LO..HI`; both ends must be valid settings of the field.
    pub fn parse(s: &str) -> Result<Self> {
        let bad = |m: String| Error::config("randomize", m);
        let (field, range) = s.split_once('=').ok_or_else(|| {
            bad(format!(
                "{s:?}; expected FIELD=LO..HI like wheel_slip_frac=0..0.2"
            ))
        })?;
        let (lo, hi) = range.split_once("..").ok_or_else(|| {
            bad(format!(
                "{s:?}; expected FIELD=LO..HI like wheel_slip_frac=0..0.2"
            ))
        })?;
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

    /// Checks that `lo <= hi` and that both are valid settings of the field in `base`.
    pub fn validate(&self, base: &DynamicsProfile) -> Result<()> {
        if self
            .lo
            .partial_cmp(&self.hi)
            .is_none_or(std::cmp::Ordering::is_gt)
        {
            return Err(Error::config(
                "randomize",
                format!(
                    "{}: {}..{} is not a range from low to high",
                    self.field, self.lo, self.hi
                ),
            ));
        }
        for v in [self.lo, self.hi] {
            base.clone().set(&format!("{}={v}", self.field))?;
        }
        Ok(())
    }
}

/// `base` with every field of `ranges` drawn from `rng`, named `base~randomized`.
pub fn draw<R: Rng + ?Sized>(
    base: &DynamicsProfile,
    ranges: &[Randomize],
    rng: &mut R,
) -> Result<DynamicsProfile> {
    let mut p = base.clone();
    for r in ranges {
        let v = if r.hi > r.lo {
            rng.random_range(r.lo..=r.hi)
        } else {
            r.lo
        };
        p.set(&format!("{}={v}", r.field))?;
    }
    p.name = format!("{}~randomized", base.name);
    Ok(p)
}
