//! Action selection: greedy with a fixed tie-break, and epsilon-greedy with an explicit RNG.

use rand::Rng;

/// The greedy action: the highest value, the lowest index among ties (deterministic).
pub fn greedy(q: &[f64]) -> usize {
    let mut best = 0;
    for (a, v) in q.iter().enumerate() {
        if *v > q[best] {
            best = a;
        }
    }
    best
}

/// With probability `epsilon` a uniformly random action, else the greedy one.
pub fn epsilon_greedy<R: Rng + ?Sized>(q: &[f64], epsilon: f64, rng: &mut R) -> usize {
    if epsilon > 0.0 && rng.random_bool(epsilon.clamp(0.0, 1.0)) {
        rng.random_range(0..q.len())
    } else {
        greedy(q)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ties_go_to_the_lowest_index() {
        assert_eq!(greedy(&[0.0, 0.0, 0.0]), 0);
        assert_eq!(greedy(&[0.1, 0.3, 0.3]), 1);
        assert_eq!(greedy(&[-1.0, -2.0, -0.5]), 2);
    }

    #[test]
    fn epsilon_explores_at_the_expected_rate() {
        let mut rng = crate::rng::stream(1, crate::rng::Stream::Policy);
        let q = [1.0, 0.0, 0.0];
        let n = 30_000;
        let off = (0..n)
            .filter(|_| epsilon_greedy(&q, 0.15, &mut rng) != 0)
            .count();
        // Random actions are non-greedy 2/3 of the time: expected 0.1 of draws.
        let rate = off as f64 / n as f64;
        assert!((rate - 0.1).abs() < 0.01, "non-greedy rate {rate}");
    }
}
