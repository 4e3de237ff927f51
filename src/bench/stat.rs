//! The one statistic of repeated measurements the benchmark reports.

use serde::Serialize;

/// Median, minimum and maximum of repeated measurements.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Stat {
    /// Median (the mean of the middle two for an even count).
    pub median: f64,
    /// Smallest.
    pub min: f64,
    /// Largest.
    pub max: f64,
}

impl Stat {
    /// The statistic of a single measurement.
    pub fn of_one(x: f64) -> Stat {
        Stat {
            median: x,
            min: x,
            max: x,
        }
    }

    /// The statistic of `samples`; `None` when there are none.
    pub fn of(samples: &[f64]) -> Option<Stat> {
        if samples.is_empty() {
            return None;
        }
        let mut v = samples.to_vec();
        v.sort_by(f64::total_cmp);
        let n = v.len();
        let median = if n % 2 == 1 {
            v[n / 2]
        } else {
            0.5 * (v[n / 2 - 1] + v[n / 2])
        };
        Some(Stat {
            median,
            min: v[0],
            max: v[n - 1],
        })
    }
}
