//! What a policy's decisions are made of, along its greedy runs in a world: how many decisions
//! meet an observation the policy never trained on (a tabular key never seen; for tile codes, tiles
//! never trained), and, for tile-coded policies, what each tiling contributes: how often its tile
//! is trained, how large and how decisive (the spread between the best and worst action) its
//! weights are, and how often that tiling alone would choose what the whole sum chooses.
//!
//! This is how the landmark-off behaviour of GRLPR is read: with landmarks off every reading is the
//! unknown colour, so only the tilings that group the unknown colour with trained colours have
//! weights, and their balance decides what the robot does (see `repr`'s GRLPR offsets).

use super::eval::{EvalConfig, Evaluation};
use super::policy_file::PolicyFile;
use crate::env::{EpisodeObserver, Outcome, Snapshot, Step};
use crate::error::Result;
use crate::learn::ValueFunction;
use crate::learn::policy::greedy;
use crate::repr::Encoded;
use crate::sim::{ActionOutcome, BasicAction};
use serde::Serialize;

/// One tiling's share in the decisions.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TilingShare {
    /// Tiling index.
    pub tiling: usize,
    /// Share of decisions at which this tiling's tile was trained.
    pub trained: f64,
    /// Mean over decisions of the largest |weight| of the tile's actions.
    pub mean_abs_weight: f64,
    /// Mean over decisions of the tile's best minus worst action weight.
    pub mean_spread: f64,
    /// Share of decisions at which this tile alone prefers the action the policy took (ties in
    /// the tile count as disagreement).
    pub agrees: f64,
}

/// What the decisions of a policy's greedy runs were made of.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Inspection {
    /// Qualitative decisions over all runs.
    pub decisions: usize,
    /// Share of decisions at an observation with no trained feature at all.
    pub unseen: f64,
    /// Share of decisions with at least one untrained feature (tile-coded) or none trained
    /// (tabular; the same as `unseen`).
    pub partly_unseen: f64,
    /// Runs that met at least one unseen observation.
    pub runs_meeting_unseen: usize,
    /// Runs that ended in a collision on the action chosen at an unseen observation.
    pub collisions_after_unseen: usize,
    /// Runs, successes, collisions, truncations.
    pub runs: usize,
    /// Runs that reached the goal.
    pub successes: usize,
    /// Runs that ended in a collision.
    pub collisions: usize,
    /// Per tiling (empty for tabular policies).
    pub tilings: Vec<TilingShare>,
}

#[derive(Default)]
struct Sums {
    trained: usize,
    abs_weight: f64,
    spread: f64,
    agrees: usize,
}

/// Watches greedy runs and accounts each decision against the value function.
struct Inspector<'a> {
    value: &'a ValueFunction,
    current: Option<Encoded>,
    last_unseen: bool,
    met_unseen: bool,
    decisions: usize,
    unseen: usize,
    partly: usize,
    runs_meeting_unseen: usize,
    collisions_after_unseen: usize,
    tilings: Vec<Sums>,
}

impl Inspector<'_> {
    fn decide(&mut self, e: &Encoded, action: usize) {
        let v = self.value;
        let trained = v.features_readonly(e).0.len();
        let expected = match e {
            Encoded::Key(_) => 1,
            Encoded::Tiles(t) => t.len(),
        };
        self.decisions += 1;
        self.last_unseen = trained == 0;
        self.met_unseen |= trained == 0;
        self.unseen += usize::from(trained == 0);
        self.partly += usize::from(trained < expected);
        let Encoded::Tiles(tiles) = e else { return };
        if self.tilings.len() < tiles.len() {
            self.tilings.resize_with(tiles.len(), Sums::default);
        }
        for (t, tile) in tiles.iter().enumerate() {
            let f = v.features_readonly(&Encoded::Tiles(vec![*tile]));
            if f.0.is_empty() {
                continue;
            }
            let q = v.q_all(&f);
            let (lo, hi) = q
                .iter()
                .fold((f64::MAX, f64::MIN), |(lo, hi), x| (lo.min(*x), hi.max(*x)));
            let s = &mut self.tilings[t];
            s.trained += 1;
            s.abs_weight += q.iter().fold(0.0f64, |m, x| m.max(x.abs()));
            s.spread += hi - lo;
            let best = greedy(&q);
            let unique = q.iter().filter(|x| **x == q[best]).count() == 1;
            s.agrees += usize::from(unique && best == action);
        }
    }
}

impl EpisodeObserver for Inspector<'_> {
    fn begin_episode(&mut self, _episode: u64, now: Snapshot<'_>) {
        self.current = now.encoding.map(|e| e.encoded.clone());
        self.met_unseen = false;
    }

    fn basic_action(
        &mut self,
        _action: BasicAction,
        _outcome: &ActionOutcome,
        _ended: Option<Outcome>,
        _now: Snapshot<'_>,
    ) {
    }

    fn qualitative_action(&mut self, action: usize, _q: Option<&[f64]>, step: &Step) {
        if let Some(e) = self.current.take() {
            self.decide(&e, action);
        }
        self.current = Some(step.encoding.encoded.clone());
        if step.terminated || step.truncated {
            self.runs_meeting_unseen += usize::from(self.met_unseen);
            self.collisions_after_unseen +=
                usize::from(step.outcome == Outcome::Collision && self.last_unseen);
        }
    }
}

/// Runs `policy` greedily from every start of `config.world` and accounts every decision.
pub fn inspect(policy: &PolicyFile, config: &EvalConfig) -> Result<Inspection> {
    let mut evaluation = Evaluation::new(policy, config)?;
    let mut inspector = Inspector {
        value: &policy.value,
        current: None,
        last_unseen: false,
        met_unseen: false,
        decisions: 0,
        unseen: 0,
        partly: 0,
        runs_meeting_unseen: 0,
        collisions_after_unseen: 0,
        tilings: Vec::new(),
    };
    let r = evaluation.run(&mut inspector)?;
    let n = inspector.decisions.max(1) as f64;
    Ok(Inspection {
        decisions: inspector.decisions,
        unseen: inspector.unseen as f64 / n,
        partly_unseen: inspector.partly as f64 / n,
        runs_meeting_unseen: inspector.runs_meeting_unseen,
        collisions_after_unseen: inspector.collisions_after_unseen,
        runs: r.test.runs,
        successes: r.test.successes,
        collisions: r.test.collisions,
        tilings: inspector
            .tilings
            .iter()
            .enumerate()
            .map(|(t, s)| TilingShare {
                tiling: t,
                trained: s.trained as f64 / n,
                mean_abs_weight: s.abs_weight / n,
                mean_spread: s.spread / n,
                agrees: s.agrees as f64 / n,
            })
            .collect(),
    })
}
