//! A run's figures, `summary.json`: what a reader of the run directory or a caller of
//! [`super::train::train`] gets back.

use super::config::{TrainConfig, run_name};
use super::policy_file::{BestTest, TrainCounters};
use super::timing::Timing;
use crate::agent::episode::Agent;
use crate::env::Outcome;
use crate::geom::Pose2;
use serde::{Deserialize, Serialize};

/// The figures of a run (`summary.json`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    /// The configuration.
    pub config: TrainConfig,
    /// Run name, like `office_color-grlpr_seed3`.
    pub name: String,
    /// Training episodes done.
    pub episodes: u64,
    /// Successes in the last test.
    pub final_test_successes: usize,
    /// Number of test starts.
    pub test_starts: usize,
    /// Training collisions.
    pub train_collisions: u64,
    /// Training successes.
    pub train_successes: u64,
    /// Collisions over all test runs.
    pub test_collisions: u64,
    /// Wall-clock seconds. This and the two rates are the caller's, never written into
    /// `summary.json` (they are in `timing.json`, so that identical runs write identical
    /// summaries); read from the summaries of older versions, which carried them.
    #[serde(default, skip_serializing)]
    pub wall_time_s: f64,
    /// Training episodes per wall-clock second.
    #[serde(default, skip_serializing)]
    pub episodes_per_s: f64,
    /// Basic actions in training.
    pub basic_actions: u64,
    /// Basic actions per wall-clock second.
    #[serde(default, skip_serializing)]
    pub basic_actions_per_s: f64,
    /// Qualitative actions in training.
    pub qualitative_actions: u64,
    /// Distinct states seen (tabular) or non-zero tiles (tile-coded).
    pub states: usize,
    /// Distinct (observation, action) pairs taken in training since this process started the run
    /// (a resumed run counts only what it trained after resuming; the pairs are not kept).
    pub state_action_pairs_this_session: usize,
    /// Episode of the first test with every start successful.
    pub first_full_success: Option<u64>,
    /// Episode since which every test has been fully successful.
    pub full_success_since: Option<u64>,
    /// The best test (its policy is `best-policy.qnav`).
    pub best_test: Option<BestTest>,
    /// Stopped by a signal before `episodes` were done (everything done is committed).
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub interrupted: bool,
    /// The last test's runs as they went (each run's poses after every basic action, and its
    /// outcome), when this process ran that test: what the run's trajectory figure draws, so the
    /// figure shows the test the summary counts without running the policy again. In memory only.
    #[serde(skip)]
    pub final_test_runs: Option<Vec<(Vec<Pose2>, Outcome)>>,
}

/// The summary of a run after its counters `c`, its last test (`successes` of `starts`) and the
/// state-action pairs of this session.
pub(super) fn make_summary(
    config: &TrainConfig,
    c: &TrainCounters,
    agent: &Agent,
    (successes, starts): (usize, usize),
    pairs: usize,
) -> Summary {
    let mut s = Summary {
        config: config.clone(),
        name: run_name(config),
        episodes: c.episodes,
        final_test_successes: successes,
        test_starts: starts,
        train_collisions: c.train_collisions,
        train_successes: c.train_successes,
        test_collisions: c.test_collisions,
        wall_time_s: 0.0,
        episodes_per_s: 0.0,
        basic_actions: c.basic_actions,
        basic_actions_per_s: 0.0,
        qualitative_actions: c.qualitative_actions,
        states: agent.value.states(),
        state_action_pairs_this_session: pairs,
        first_full_success: c.first_full_success,
        full_success_since: c.full_success_since,
        best_test: c.best,
        interrupted: false,
        final_test_runs: None,
    };
    s.set_timing(&Timing::new(c.episodes, c.basic_actions, c.wall_time_s));
    s
}

impl Summary {
    /// Takes the run's time and rates from `t` (they are never in `summary.json`).
    pub fn set_timing(&mut self, t: &Timing) {
        self.wall_time_s = t.wall_time_s;
        self.episodes_per_s = t.episodes_per_s;
        self.basic_actions_per_s = t.basic_actions_per_s;
    }
}
