//! Action selection: greedy and epsilon-greedy with an explicit RNG, and how ties between equal
//! action values are broken.

use rand::Rng;
use serde::{Deserialize, Serialize};

/// How the greedy action is chosen among actions of equal value. Ties are common where values
/// are untouched (a tabular state never seen, a tile never trained: every action is 0), and there
/// the rule decides what the robot does.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum TieBreak {
    /// Uniformly at random among the best, from the episode's policy stream (Sutton & Barto's
    /// convention). Deterministic per seed: a draw is made only when there is a tie.
    #[default]
    Random,
    /// The lowest action index among the best: `forward` wins every tie. The rule of policies
    /// written before tie-breaking was a parameter.
    Lowest,
}

impl TieBreak {
    /// Both rules.
    pub const ALL: [TieBreak; 2] = [TieBreak::Random, TieBreak::Lowest];

    /// Lower-case name.
    pub fn name(self) -> &'static str {
        match self {
            TieBreak::Random => "random",
            TieBreak::Lowest => "lowest",
        }
    }

    /// The rule of policy files that do not name one.
    pub fn legacy() -> Self {
        TieBreak::Lowest
    }
}

/// The greedy action with the lowest index among ties.
pub fn greedy(q: &[f64]) -> usize {
    let mut best = 0;
    for (a, v) in q.iter().enumerate() {
        if *v > q[best] {
            best = a;
        }
    }
    best
}

/// The greedy action, ties broken by `ties`.
pub fn greedy_by<R: Rng + ?Sized>(q: &[f64], ties: TieBreak, rng: &mut R) -> usize {
    let first = greedy(q);
    if ties == TieBreak::Lowest {
        return first;
    }
    let best = q[first];
    let n = q.iter().filter(|v| **v == best).count();
    if n == 1 {
        return first;
    }
    let k = rng.random_range(0..n);
    q.iter()
        .enumerate()
        .filter(|(_, v)| **v == best)
        .nth(k)
        .map_or(first, |(a, _)| a)
}

/// With probability `epsilon` a uniformly random action, else the greedy one.
pub fn epsilon_greedy<R: Rng + ?Sized>(
    q: &[f64],
    epsilon: f64,
    ties: TieBreak,
    rng: &mut R,
) -> usize {
    if epsilon > 0.0 && rng.random_bool(epsilon.clamp(0.0, 1.0)) {
        rng.random_range(0..q.len())
    } else {
        greedy_by(q, ties, rng)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lowest_ties_go_to_the_lowest_index() {
        let mut rng = crate::rng::stream(1, crate::rng::Stream::Policy);
        assert_eq!(greedy(&[0.0, 0.0, 0.0]), 0);
        assert_eq!(greedy(&[0.1, 0.3, 0.3]), 1);
        assert_eq!(greedy(&[-1.0, -2.0, -0.5]), 2);
        assert_eq!(greedy_by(&[0.1, 0.3, 0.3], TieBreak::Lowest, &mut rng), 1);
    }

    /// Random ties pick each of the tied actions about equally often, never an untied one, and
    /// draw nothing when there is no tie.
    #[test]
    fn random_ties_are_uniform_among_the_best() {
        let mut rng = crate::rng::stream(2, crate::rng::Stream::Policy);
        let mut counts = [0usize; 3];
        for _ in 0..9000 {
            counts[greedy_by(&[0.5, 0.2, 0.5], TieBreak::Random, &mut rng)] += 1;
        }
        assert_eq!(counts[1], 0);
        assert!((counts[0] as f64 / 4500.0 - 1.0).abs() < 0.05, "{counts:?}");
        let mut a = crate::rng::stream(3, crate::rng::Stream::Policy);
        let mut b = crate::rng::stream(3, crate::rng::Stream::Policy);
        assert_eq!(greedy_by(&[0.1, 0.7, 0.2], TieBreak::Random, &mut a), 1);
        assert_eq!(a.random::<u64>(), b.random::<u64>(), "a draw without a tie");
    }

    #[test]
    fn epsilon_explores_at_the_expected_rate() {
        let mut rng = crate::rng::stream(1, crate::rng::Stream::Policy);
        let q = [1.0, 0.0, 0.0];
        let n = 30_000;
        let off = (0..n)
            .filter(|_| epsilon_greedy(&q, 0.15, TieBreak::Random, &mut rng) != 0)
            .count();
        // Random actions are non-greedy 2/3 of the time: expected 0.1 of draws.
        let rate = off as f64 / f64::from(n);
        assert!((rate - 0.1).abs() < 0.01, "non-greedy rate {rate}");
    }
}
