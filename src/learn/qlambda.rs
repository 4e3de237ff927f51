//! Watkins's Q(lambda) with replacing traces (Sutton & Barto, 2nd ed., Sec. 12.10; 1st ed.,
//! Sec. 7.6 and 7.8), over binary features so that the tabular and the tile-coded case are one
//! algorithm. Read top to bottom, one transition:
//!
//! ```text
//! delta <- R - Q(S, A)
//! z(i)  <- 1 for every feature i of (S, A)              replacing traces
//! if S' is not terminal: delta <- delta + gamma max_a Q(S', a)     (truncation bootstraps too)
//! w     <- w + (alpha / n) delta z                      n = active features per state
//! A'    <- epsilon-greedy(S')
//! z     <- gamma lambda z   if A' is greedy (ties count as greedy)
//! z     <- 0                otherwise: Watkins cuts the traces after an exploratory action
//! ```
//!
//! Traces are sparse: only the non-zero ones are kept, and those that decay below `trace_min` are
//! dropped, so an update costs what the episode touched, not the size of the table.

use super::hash::WordMap;
use super::policy::{TieBreak, epsilon_greedy, greedy};
use super::value::{Features, ValueFunction};
use rand::Rng;
use serde::{Deserialize, Serialize};

/// Learning parameters; defaults from the paper (Sec. 5).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct QLambdaParams {
    /// Step size alpha (divided by the number of active features).
    pub alpha: f64,
    /// Discount gamma.
    pub gamma: f64,
    /// Trace decay lambda.
    pub lambda: f64,
    /// Exploration rate epsilon of the epsilon-greedy behaviour policy.
    pub epsilon: f64,
    /// Traces below this are dropped.
    pub trace_min: f64,
    /// How ties between equal action values are broken, in training and in greedy runs. Policy
    /// files without the field break them by the lowest index, as qnav did before.
    #[serde(default = "TieBreak::legacy")]
    pub ties: TieBreak,
}

impl Default for QLambdaParams {
    fn default() -> Self {
        Self {
            alpha: 0.2,
            gamma: 0.98,
            lambda: 0.9,
            epsilon: 0.15,
            trace_min: 1e-4,
            ties: TieBreak::Random,
        }
    }
}

impl QLambdaParams {
    /// Checks ranges; the message names the option.
    pub fn validate(&self) -> crate::Result<()> {
        for (opt, v, lo, hi) in [
            ("params.alpha", self.alpha, 0.0, 1.0),
            ("params.gamma", self.gamma, 0.0, 1.0),
            ("params.lambda", self.lambda, 0.0, 1.0),
            ("params.epsilon", self.epsilon, 0.0, 1.0),
            ("params.trace_min", self.trace_min, 0.0, 1.0),
        ] {
            if !(v.is_finite() && v >= lo && v <= hi) {
                return Err(crate::Error::config(
                    opt,
                    format!("{v}; expected a value in [{lo}, {hi}]"),
                ));
            }
        }
        if self.alpha == 0.0 {
            return Err(crate::Error::config(
                "params.alpha",
                "0; expected a positive step size",
            ));
        }
        Ok(())
    }
}

/// The learner's state within an episode: its eligibility traces.
#[derive(Debug, Clone, Default)]
pub struct QLambda {
    /// Parameters.
    pub params: QLambdaParams,
    /// z, keyed by weight index. Each weight's update is independent of the others, so the map's
    /// iteration order cannot change a result.
    traces: WordMap<usize, f64>,
}

impl QLambda {
    /// A learner with `params`.
    pub fn new(params: QLambdaParams) -> Self {
        Self {
            params,
            traces: WordMap::default(),
        }
    }

    /// Clears the traces at the start of an episode.
    pub fn begin_episode(&mut self) {
        self.traces.clear();
    }

    /// Number of non-zero traces.
    pub fn active_traces(&self) -> usize {
        self.traces.len()
    }

    /// The greedy action in `s`, ties broken by the learner's rule (a test run's choice).
    pub fn greedy<R: Rng + ?Sized>(&self, v: &ValueFunction, s: &Features, rng: &mut R) -> usize {
        super::policy::greedy_by(&v.q_values(s), self.params.ties, rng)
    }

    /// Chooses an action epsilon-greedily; returns it and whether it is greedy (ties count).
    pub fn choose<R: Rng + ?Sized>(
        &self,
        v: &ValueFunction,
        s: &Features,
        rng: &mut R,
    ) -> (usize, bool) {
        let q = v.q_values(s);
        let a = epsilon_greedy(&q, self.params.epsilon, self.params.ties, rng);
        (a, q[a] == q[greedy(&q)])
    }

    /// The update for one transition (S, A, R, S'); `next` is `None` when S' is terminal (no
    /// bootstrap). A truncated episode passes its last state: the time limit is not part of the
    /// task, so its value still counts.
    pub fn update(
        &mut self,
        v: &mut ValueFunction,
        s: &Features,
        a: usize,
        reward: f64,
        next: Option<&Features>,
    ) {
        // delta <- R - Q(S, A)
        let mut delta = reward - v.q(s, a);
        // z(i) <- 1 for the features of (S, A): replacing traces.
        for i in &s.0 {
            self.traces.insert(v.weight_index(*i, a), 1.0);
        }
        // delta <- delta + gamma max_a Q(S', a), unless S' is terminal.
        if let Some(next) = next {
            let q = v.q_values(next);
            delta += self.params.gamma * q[greedy(&q)];
        }
        // w <- w + (alpha / n) delta z
        let step = self.params.alpha / v.features_per_state() as f64 * delta;
        for (i, z) in &self.traces {
            v.add(*i, step * z);
        }
    }

    /// After choosing A' in S': decay the traces if A' was greedy, cut them if it explored.
    pub fn after_choice(&mut self, greedy: bool) {
        if greedy {
            let decay = self.params.gamma * self.params.lambda;
            let min = self.params.trace_min;
            self.traces.retain(|_, z| {
                *z *= decay;
                *z >= min
            });
        } else {
            self.traces.clear();
        }
    }
}
