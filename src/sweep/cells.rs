//! The cells of a sweep on disk. A training cell is a run directory, finished when its policy and
//! its summary of every episode are there under the configuration asked for; it is trained where
//! other processes may train it too. An evaluation cell is one record of greedy runs from every
//! start: outcomes, path lengths and the share of the world explored.

use super::measures::{MeasureSettings, PathMeasures, dense, measure_path};
use crate::env::NullObserver;
use crate::env::Outcome;
use crate::error::{Error, Result, read_json, write_atomic};
use crate::geom::P2;
use crate::run::config::{CONFIG_FILE, POLICY_FILE, SUMMARY_FILE, TrainConfig};
use crate::run::eval::{EvalConfig, EvalResult, Evaluation};
use crate::run::policy_file::PolicyFile;
use crate::run::stop::StopToken;
use crate::run::summary::Summary;
use crate::run::train::{Progress, TrainOptions, train};
use crate::world::free_space::FreeSpace;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The summary of a finished run in `dir` with configuration `config`, if it is finished.
pub fn finished(dir: &Path, config: &TrainConfig) -> Result<Option<Summary>> {
    let (summary_path, config_path) = (dir.join(SUMMARY_FILE), dir.join(CONFIG_FILE));
    if !dir.join(POLICY_FILE).exists() || !summary_path.exists() {
        return Ok(None);
    }
    let have: TrainConfig = read_json(&config_path, "a training run's configuration")?;
    if &have != config {
        return Err(Error::invalid(
            &config_path,
            "-",
            "this run was trained with another configuration than the sweep's; move it away",
        ));
    }
    let mut s: Summary = read_json(&summary_path, "a training run's summary")?;
    if let Some(t) = crate::run::timing::Timing::read(dir)? {
        s.set_timing(&t);
    }
    check_summary(&summary_path, &s, config)?;
    Ok((s.episodes >= config.episodes && !s.interrupted).then_some(s))
}

/// Refuses a summary whose figures no run of `config` can have given (counts beyond the
/// episodes or the test starts, another configuration), before any table counts them.
fn check_summary(path: &Path, s: &Summary, config: &TrainConfig) -> Result<()> {
    let bad = |field: &str, m: String| Err(Error::invalid(path, field, m));
    if &s.config != config {
        return bad(
            "config",
            "another configuration than the run's config.json".into(),
        );
    }
    let episodes = s.episodes;
    for (field, n) in [
        ("train_collisions", s.train_collisions),
        ("train_successes", s.train_successes),
    ] {
        if n > episodes {
            return bad(field, format!("{n}, more than the {episodes} episodes"));
        }
    }
    if s.train_collisions + s.train_successes > episodes {
        return bad(
            "train_successes",
            format!(
                "{} successes and {} collisions in {episodes} episodes",
                s.train_successes, s.train_collisions
            ),
        );
    }
    if s.final_test_successes > s.test_starts {
        return bad(
            "final_test_successes",
            format!(
                "{}, more than the {} test starts",
                s.final_test_successes, s.test_starts
            ),
        );
    }
    // One test every `test_every` episodes and one at the end, each from every start.
    let tests = episodes / config.test_every.max(1) + 1;
    let most = tests.saturating_mul(s.test_starts as u64);
    if s.test_collisions > most {
        return bad(
            "test_collisions",
            format!("{}, more than the {most} test runs", s.test_collisions),
        );
    }
    for (field, at) in [
        ("first_full_success", s.first_full_success),
        ("full_success_since", s.full_success_since),
        ("best_test.episode", s.best_test.map(|b| b.episode)),
    ] {
        if let Some(at) = at.filter(|&e| e > episodes) {
            return bad(
                field,
                format!("episode {at}, after the {episodes} episodes"),
            );
        }
    }
    if !(s.wall_time_s.is_finite() && s.wall_time_s >= 0.0) {
        return bad(
            "wall_time_s",
            format!(
                "{}; expected seconds, 0 or more",
                crate::error::num(s.wall_time_s)
            ),
        );
    }
    Ok(())
}

/// Episodes the run in `dir` has committed (its summary's), 0 if none.
pub fn episodes_committed(dir: &Path) -> u64 {
    std::fs::read_to_string(dir.join(SUMMARY_FILE))
        .ok()
        .and_then(|t| serde_json::from_str::<serde_json::Value>(&t).ok())
        .and_then(|v| v["episodes"].as_u64())
        .filter(|_| dir.join(POLICY_FILE).exists())
        .unwrap_or(0)
}

/// Trains the run in `dir` where other processes may train it too (the shards of a sweep): a
/// finished run is left as it is, an interrupted one resumed, and one that another process holds
/// is left to it (`None`).
pub fn train_shared(
    config: &TrainConfig,
    dir: &Path,
    progress: Option<&(dyn Fn(Progress) + Sync)>,
    stop: &StopToken,
) -> Result<Option<Summary>> {
    if let Some(s) = finished(dir, config)? {
        return Ok(Some(s));
    }
    let options = TrainOptions {
        resume: dir.join(POLICY_FILE).exists(),
        progress,
        recorder: None,
        stop: stop.clone(),
    };
    match train(config, dir, &options) {
        Ok(s) => Ok(Some(s)),
        Err(Error::Busy { .. }) => Ok(None),
        // Finished by another process between the look and the lock.
        Err(e) => finished(dir, config)?.map_or(Err(e), |s| Ok(Some(s))),
    }
}

/// Grid cell of the explored-share measure, metres.
pub const COVERAGE_CELL_M: f64 = 0.25;

/// One greedy run of an evaluation.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunRecord {
    /// How it ended.
    pub outcome: Outcome,
    /// Basic actions.
    pub basic_actions: usize,
    /// Path length, metres.
    pub path_m: f64,
    /// Share of the world's free cells this run passed through.
    pub explored: f64,
    /// What its trajectory shows against the world and its regions.
    #[serde(flatten)]
    pub path: PathMeasures,
}

/// What an evaluation cell found.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EvalRecord {
    /// The cell's key.
    pub key: String,
    /// Runs (one per start).
    pub runs: Vec<RunRecord>,
    /// Share of the world's free cells that all runs together passed through.
    pub explored_all: f64,
    /// The settings its runs' trajectories were measured with.
    pub measures: MeasureSettings,
}

impl EvalRecord {
    /// Runs that ended as `o`.
    pub fn count(&self, o: Outcome) -> u64 {
        self.runs.iter().filter(|r| r.outcome == o).count() as u64
    }
}

/// The evaluation record of cell `key` at `path`, if it was finished before: one run from each
/// of `starts` starts (if given), every figure possible, or an error naming the file and field.
pub fn load_record(path: &Path, key: &str, starts: Option<usize>) -> Result<Option<EvalRecord>> {
    if !path.exists() {
        return Ok(None);
    }
    refuse_unmeasured(path)?;
    let record: EvalRecord = read_json(path, "an evaluation record")?;
    record.check(path, key, starts)?;
    Ok(Some(record))
}

/// Refuses an evaluation record written before runs' trajectories were measured (without
/// `measures` or a run's `wall_following`), instead of reading its missing figures as zero.
fn refuse_unmeasured(path: &Path) -> Result<()> {
    let Ok(v) = read_json::<serde_json::Value>(path, "an evaluation record") else {
        // What is not JSON at all is named by the typed read.
        return Ok(());
    };
    let old = |field: String| {
        Err(Error::invalid(
            path,
            field,
            "missing: an evaluation record from before qnav measured the runs' trajectories \
             (regions, wall following, spins, curves); delete it (or the whole evals/) and \
             resume to evaluate it again",
        ))
    };
    if v.get("measures").is_none() {
        return old("measures".into());
    }
    let runs = v.get("runs").and_then(|r| r.as_array());
    for (i, r) in runs.into_iter().flatten().enumerate() {
        if r.get("wall_following").is_none() {
            return old(format!("runs[{i}].wall_following"));
        }
    }
    Ok(())
}

impl EvalRecord {
    /// Refuses what no evaluation of cell `key` from `starts` starts can have found.
    fn check(&self, path: &Path, key: &str, starts: Option<usize>) -> Result<()> {
        let bad = |field: String, m: String| Err(Error::invalid(path, field, m));
        if self.key != key {
            return bad(
                "key".into(),
                format!("{:?}; expected the cell {key:?}", self.key),
            );
        }
        let want = starts.unwrap_or(self.runs.len().max(1));
        if self.runs.len() != want || self.runs.is_empty() {
            return bad(
                "runs".into(),
                format!(
                    "{} runs; expected one from each of the {want} starts",
                    self.runs.len()
                ),
            );
        }
        let share = |v: f64| (0.0..=1.0).contains(&v);
        for (i, r) in self.runs.iter().enumerate() {
            if !share(r.explored) {
                return bad(
                    format!("runs[{i}].explored"),
                    format!(
                        "{}; expected a share, 0 to 1",
                        crate::error::num(r.explored)
                    ),
                );
            }
            let p = &r.path;
            for (field, n) in [
                ("wall_following", p.wall_following),
                ("spin_actions", p.spin_actions),
            ] {
                if n > r.basic_actions {
                    return bad(
                        format!("runs[{i}].{field}"),
                        format!("{n}, more than the run's {} basic actions", r.basic_actions),
                    );
                }
            }
            for (k, c) in p.curve_passes.iter().enumerate() {
                if !(c.path_m.is_finite() && c.path_m >= 0.0 && c.path_m <= r.path_m + 1e-9) {
                    return bad(
                        format!("runs[{i}].curve_passes[{k}].path_m"),
                        format!(
                            "{}; expected metres, 0 up to the run's path",
                            crate::error::num(c.path_m)
                        ),
                    );
                }
            }
            if !(r.path_m.is_finite() && r.path_m >= 0.0) {
                return bad(
                    format!("runs[{i}].path_m"),
                    format!(
                        "{}; expected metres, 0 or more",
                        crate::error::num(r.path_m)
                    ),
                );
            }
        }
        // All runs together pass through at least what each one does.
        let most = self.runs.iter().map(|r| r.explored).fold(0.0, f64::max);
        if !share(self.explored_all) || self.explored_all + 1e-9 < most {
            return bad(
                "explored_all".into(),
                format!(
                    "{}; expected a share, 0 to 1, at least each run's ({})",
                    crate::error::num(self.explored_all),
                    crate::error::num(most)
                ),
            );
        }
        Ok(())
    }
}

/// Runs `policy` greedily under `config` from every start and measures the runs as `key` (their
/// trajectories against the world's regions with `settings`), with the runs' trajectories;
/// `None` if `stop` cut it short.
pub fn measure(
    key: &str,
    policy: &PolicyFile,
    config: &EvalConfig,
    settings: &MeasureSettings,
    stop: &StopToken,
) -> Result<Option<(EvalRecord, EvalResult)>> {
    let result = Evaluation::new(policy, config)?
        .stop_on(stop)
        .run(&mut NullObserver)?;
    if result.trajectories.len() < config.world.starts.len() {
        return Ok(None);
    }
    let robot = crate::bundled::robot_with_args(&config.robot, &config.xacro_args)?;
    let free = FreeSpace::new(&config.world, robot.radius_m(), COVERAGE_CELL_M);
    let points: Vec<Vec<P2>> = (result.trajectories.iter())
        .map(|t| dense(t, 0.5 * COVERAGE_CELL_M))
        .collect();
    let runs = result
        .test
        .per_run
        .iter()
        .zip(&result.trajectories)
        .zip(&points)
        .map(|((r, t), p)| RunRecord {
            outcome: r.outcome,
            basic_actions: r.basic_actions,
            path_m: t
                .windows(2)
                .map(|w| (w[1].position() - w[0].position()).norm())
                .sum(),
            explored: free.visited_share(p),
            path: measure_path(t, &config.world, &config.regions, robot.size_m(), settings),
        })
        .collect();
    let record = EvalRecord {
        key: key.to_owned(),
        runs,
        explored_all: free.visited_share(points.iter().flatten()),
        measures: *settings,
    };
    Ok(Some((record, result)))
}

/// Writes `record` to `path` atomically, creating its directory.
pub fn save(path: &Path, record: &EvalRecord) -> Result<()> {
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
    }
    let json = serde_json::to_string_pretty(record)
        .map_err(|e| Error::invalid(path, "-", e.to_string()))?;
    write_atomic(path, json.as_bytes())
}
