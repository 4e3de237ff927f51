//! The few statistics a results table needs: a mean with its 95 % confidence interval over
//! seeds (Student's t), and a 95 % interval for a success rate over runs (Wilson score).

use serde::{Deserialize, Serialize};

/// A mean over independent samples (training seeds) with its 95 % confidence interval.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct MeanCi {
    /// Samples.
    pub n: usize,
    /// Mean.
    pub mean: f64,
    /// Lower end of the 95 % interval (the mean itself for one sample).
    pub lo: f64,
    /// Upper end.
    pub hi: f64,
}

/// Student's t at 97.5 % for `df` degrees of freedom (two-sided 95 %).
fn t_975(df: usize) -> f64 {
    const TABLE: [f64; 30] = [
        12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228, 2.201, 2.179, 2.160,
        2.145, 2.131, 2.120, 2.110, 2.101, 2.093, 2.086, 2.080, 2.074, 2.069, 2.064, 2.060, 2.056,
        2.052, 2.048, 2.045, 2.042,
    ];
    match df {
        0 => f64::NAN,
        1..=30 => TABLE[df - 1],
        31..=60 => 2.000,
        61..=120 => 1.980,
        _ => 1.960,
    }
}

/// The mean of `xs` with a t interval; `None` without samples.
pub fn mean_ci(xs: &[f64]) -> Option<MeanCi> {
    let n = xs.len();
    if n == 0 {
        return None;
    }
    let mean = xs.iter().sum::<f64>() / n as f64;
    if n == 1 {
        return Some(MeanCi {
            n,
            mean,
            lo: mean,
            hi: mean,
        });
    }
    let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1) as f64;
    let half = t_975(n - 1) * (var / n as f64).sqrt();
    Some(MeanCi {
        n,
        mean,
        lo: mean - half,
        hi: mean + half,
    })
}

/// A success rate over runs with its 95 % Wilson score interval, all as fractions.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Rate {
    /// Successes.
    pub k: u64,
    /// Runs.
    pub n: u64,
    /// k / n.
    pub rate: f64,
    /// Lower end of the 95 % interval.
    pub lo: f64,
    /// Upper end.
    pub hi: f64,
}

/// `k` of `n` with Wilson's interval, which stays inside [0, 1] and is sensible at 0 and n.
pub fn wilson(k: u64, n: u64) -> Rate {
    if n == 0 {
        return Rate {
            k,
            n,
            rate: 0.0,
            lo: 0.0,
            hi: 1.0,
        };
    }
    let z = 1.959_963_984_540_054_f64;
    let (kf, nf) = (k as f64, n as f64);
    let p = kf / nf;
    let denom = 1.0 + z * z / nf;
    let center = (p + z * z / (2.0 * nf)) / denom;
    let half = z * (p * (1.0 - p) / nf + z * z / (4.0 * nf * nf)).sqrt() / denom;
    Rate {
        k,
        n,
        rate: p,
        lo: (center - half).max(0.0),
        hi: (center + half).min(1.0),
    }
}

impl std::fmt::Display for Rate {
    /// `96.7 % [94.1, 98.2]`.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{:.1} % [{:.1}, {:.1}]",
            100.0 * self.rate,
            100.0 * self.lo,
            100.0 * self.hi
        )
    }
}
