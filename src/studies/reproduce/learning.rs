//! The measures a reproduction takes from learning curves and value tables
//! (`docs/preregistration.md`): episodes to a sustained success, the slope of the actions to the
//! goal against log(episode), Fig. 5's stability classes, and the distinct state-action pairs of a
//! tabular policy. Each is a pure function of a run's `curve.csv` rows or its policy file, so that
//! tests can give them hand-made curves.

use super::protocol::Protocol;
use crate::error::{Error, Result};
use crate::learn::ValueFunction;
use crate::run::curve::CurveRow;
use serde::{Deserialize, Serialize};

/// A sustained success (the protocol's `verdict.sustained_successes` and
/// `verdict.sustained_tests`): at least `successes` of a test's starts reach the goal in each of
/// `tests` consecutive tests.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Sustained {
    /// Successes a test needs at least.
    pub successes: usize,
    /// Consecutive tests.
    pub tests: usize,
}

impl Sustained {
    /// The protocol's; a count of 0 is refused naming its entry.
    pub fn of(p: &Protocol) -> Result<Self> {
        let n = |key: &str| -> Result<usize> {
            let v = p.count(&[], key)?;
            usize::try_from(v)
                .ok()
                .filter(|v| *v >= 1)
                .ok_or_else(|| Error::config(key, format!("{v}; expected at least 1")))
        };
        Ok(Self {
            successes: n("verdict.sustained_successes")?,
            tests: n("verdict.sustained_tests")?,
        })
    }

    /// The episode of the first test of the first streak of `tests` consecutive tests with at
    /// least `successes` each; `None` if the run never had one.
    pub fn since(&self, rows: &[CurveRow]) -> Option<u64> {
        let mut streak = 0;
        for (i, r) in rows.iter().enumerate() {
            if r.test_successes >= self.successes {
                streak += 1;
                if streak == self.tests {
                    return Some(rows[i + 1 - self.tests].episode);
                }
            } else {
                streak = 0;
            }
        }
        None
    }
}

/// The least-squares slope of the mean basic actions per test run against ln(episode), over the
/// tests at which every start reached the goal (so that the mean is over successful runs), from
/// the first such test on.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ActionsSlope {
    /// Basic actions per unit of ln(episode) (per factor e of episodes); `None` with fewer than
    /// two such tests at distinct episodes.
    pub per_ln_episode: Option<f64>,
    /// The tests it was fitted to.
    pub tests: usize,
}

/// (episode, mean basic actions per test run) of every test at which every start reached the
/// goal, episode above 0: the points [`actions_slope`] fits against ln(episode).
pub fn full_success_actions(rows: &[CurveRow]) -> Vec<(u64, f64)> {
    rows.iter()
        .filter(|r| r.test_starts > 0 && r.test_successes == r.test_starts && r.episode > 0)
        .map(|r| (r.episode, r.mean_basic_actions))
        .collect()
}

/// See [`ActionsSlope`].
pub fn actions_slope(rows: &[CurveRow]) -> ActionsSlope {
    let points: Vec<(f64, f64)> = full_success_actions(rows)
        .into_iter()
        .map(|(e, a)| ((e as f64).ln(), a))
        .collect();
    ActionsSlope {
        per_ln_episode: least_squares_slope(&points),
        tests: points.len(),
    }
}

/// The slope of the least-squares line through `points`; `None` unless two of their x differ.
pub fn least_squares_slope(points: &[(f64, f64)]) -> Option<f64> {
    let n = points.len() as f64;
    if points.len() < 2 {
        return None;
    }
    let mx = points.iter().map(|p| p.0).sum::<f64>() / n;
    let my = points.iter().map(|p| p.1).sum::<f64>() / n;
    let sxx: f64 = points.iter().map(|p| (p.0 - mx).powi(2)).sum();
    let sxy: f64 = points.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    (sxx > 0.0).then(|| sxy / sxx)
}

/// Fig. 5's classes of a run (Sec. 5.1: "the results are either unstable, or stable, but
/// unsuccessful").
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Stability {
    /// Instability above the bar (`verdict.instability`): "extremely unstable".
    Unstable,
    /// Instability at most the bar, and the last tests' mean below [`SUCCESSFUL_SHARE`] of the
    /// starts: "stable, but unsuccessful".
    StableUnsuccessful,
    /// Instability at most the bar, and the last tests' mean at least that share.
    StableSuccessful,
    /// Fewer than two tests after episode 2,000: no instability to judge.
    Undetermined,
}

/// The share of a test's starts the last 10 tests' mean must reach for a stable run to count as
/// successful: the pre-registration's 19 of 20.
pub const SUCCESSFUL_SHARE: f64 = 0.95;

impl Stability {
    /// Every class, in the report's order.
    pub const ALL: [Stability; 4] = [
        Stability::Unstable,
        Stability::StableUnsuccessful,
        Stability::StableSuccessful,
        Stability::Undetermined,
    ];

    /// The class of a run with `instability` (`None` without two tests after episode 2,000) and
    /// the mean successes `plateau` of its last tests of `starts`, against the bar `bar`.
    pub fn of(instability: Option<f64>, plateau: f64, starts: usize, bar: f64) -> Self {
        match instability {
            None => Stability::Undetermined,
            Some(i) if i > bar => Stability::Unstable,
            Some(_) if plateau < SUCCESSFUL_SHARE * starts as f64 => Stability::StableUnsuccessful,
            Some(_) => Stability::StableSuccessful,
        }
    }

    /// As REPORT.md names it.
    pub fn name(self) -> &'static str {
        match self {
            Stability::Unstable => "extremely unstable",
            Stability::StableUnsuccessful => "stable, but unsuccessful",
            Stability::StableSuccessful => "stable and successful",
            Stability::Undetermined => "too few tests after episode 2,000",
        }
    }
}

/// What a tabular policy file lets one count of its state-action pairs. The table holds one row of
/// action values per distinct state the learner met in training (terminal states included, in
/// which no action was taken); a pair's value moves from 0 only when the action was taken in the
/// state (replacing traces mark only taken pairs) and a temporal-difference error reached it. The
/// file does not record which pairs were taken: `updated` is a lower bound on them, `states x
/// actions` an upper bound.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct PairCount {
    /// Distinct states in the table.
    pub states: usize,
    /// Actions per state.
    pub actions: usize,
    /// Pairs whose value is not 0: taken and moved by an update.
    pub updated: usize,
}

impl PairCount {
    /// The count of a tabular value function; `None` for a tile-coded one (its features are tiles,
    /// not states).
    pub fn of(v: &ValueFunction) -> Option<Self> {
        v.is_tabular().then(|| Self {
            states: v.states(),
            actions: v.actions(),
            updated: v.weights().iter().filter(|w| **w != 0.0).count(),
        })
    }

    /// Every pair the table can hold.
    pub fn table(&self) -> usize {
        self.states * self.actions
    }
}

/// Per-seed values with those that never got there (`None`) counted at `end` (a lower bound on
/// their episode), and how many they are.
pub fn censored(xs: impl Iterator<Item = Option<u64>>, end: u64) -> (Vec<f64>, usize) {
    let xs: Vec<Option<u64>> = xs.collect();
    let never = xs.iter().filter(|x| x.is_none()).count();
    (xs.iter().map(|x| x.unwrap_or(end) as f64).collect(), never)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rows(successes: &[usize]) -> Vec<CurveRow> {
        successes
            .iter()
            .enumerate()
            .map(|(i, s)| CurveRow {
                episode: 100 * (i as u64 + 1),
                train_collisions: 0,
                train_successes: 0,
                test_successes: *s,
                test_starts: 20,
                test_collisions: 0,
                test_truncations: 0,
                mean_qualitative_actions: 0.0,
                mean_basic_actions: 0.0,
            })
            .collect()
    }

    #[test]
    fn a_streak_counts_from_its_first_test() {
        let s = Sustained {
            successes: 19,
            tests: 3,
        };
        // Two short streaks, then one of three from the 6th test (episode 600).
        let r = rows(&[19, 20, 5, 20, 3, 19, 20, 19, 20]);
        assert_eq!(s.since(&r), Some(600));
        assert_eq!(s.since(&rows(&[19, 20, 18, 20, 20])), None);
        assert_eq!(s.since(&rows(&[20, 20, 20])), Some(100));
    }

    #[test]
    fn the_slope_of_a_known_line() {
        let p: Vec<(f64, f64)> = [1.0, 2.0, 3.0, 4.0, 5.0]
            .map(|x| (x, 7.0 - 2.5 * x))
            .to_vec();
        assert!((least_squares_slope(&p).unwrap() + 2.5).abs() < 1e-12);
        assert_eq!(least_squares_slope(&[(1.0, 2.0), (1.0, 3.0)]), None);
        assert_eq!(least_squares_slope(&[(1.0, 2.0)]), None);
    }

    #[test]
    fn the_classes_change_at_their_bars() {
        use Stability::*;
        let c = |i: Option<f64>, plateau: f64| Stability::of(i, plateau, 20, 2.0);
        assert_eq!(c(Some(2.01), 20.0), Unstable);
        assert_eq!(
            c(Some(2.0), 18.99),
            StableUnsuccessful,
            "at the bar is stable"
        );
        assert_eq!(
            c(Some(2.0), 19.0),
            StableSuccessful,
            "19 of 20 is successful"
        );
        assert_eq!(c(Some(0.0), 12.0), StableUnsuccessful);
        assert_eq!(c(None, 20.0), Undetermined);
    }

    #[test]
    fn the_slope_is_fitted_to_the_fully_successful_tests_against_ln_episode() {
        // Actions 300 - 40 ln(episode) at the full tests; other tests (and episode 0) ignored.
        let mut r = rows(&[20, 12, 20, 20, 19, 20]);
        for x in &mut r {
            x.mean_basic_actions = 300.0 - 40.0 * (x.episode as f64).ln();
        }
        r[1].mean_basic_actions = 1e6;
        r[4].mean_basic_actions = -1e6;
        let s = actions_slope(&r);
        assert_eq!(s.tests, 4);
        assert!((s.per_ln_episode.unwrap() + 40.0).abs() < 1e-9, "{s:?}");
        assert_eq!(actions_slope(&rows(&[19, 20, 18])).per_ln_episode, None);
    }

    #[test]
    fn a_seed_that_never_gets_there_counts_at_the_run_s_end() {
        let (xs, never) = censored([Some(500), None, Some(40_000)].into_iter(), 40_000);
        assert_eq!((xs, never), (vec![500.0, 40_000.0, 40_000.0], 1));
    }
}
