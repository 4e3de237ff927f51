//! Running one evaluation cell and its record, `evals/KEY.json`: outcomes, path lengths and the
//! share of the world explored, with the trajectory figure when the report shows it.

use super::plan::{EvalCell, Training};
use crate::env::Outcome;
use crate::error::{Error, Result, write_atomic};
use crate::geom::{P2, Pose2};
use crate::run::eval::{EvalConfig, evaluate};
use crate::run::policy_file::PolicyFile;
use crate::world::free_space::FreeSpace;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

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
}

impl EvalRecord {
    /// Runs that ended as `o`.
    pub fn count(&self, o: Outcome) -> u64 {
        self.runs.iter().filter(|r| r.outcome == o).count() as u64
    }
}

/// Where the record of `cell` lives under the reproduction's directory.
pub fn record_path(out: &Path, cell: &EvalCell) -> PathBuf {
    out.join("evals").join(format!("{}.json", cell.key))
}

/// Where the figure of `cell` lives.
pub fn figure_path(out: &Path, cell: &EvalCell) -> PathBuf {
    out.join("figures")
        .join(format!("{}.svg", cell.key.replace('/', "_")))
}

/// The record of `cell` if it was finished before.
pub fn load(out: &Path, cell: &EvalCell) -> Result<Option<EvalRecord>> {
    let path = record_path(out, cell);
    if !path.exists() {
        return Ok(None);
    }
    let text = crate::error::read_to_string(&path)?;
    let r: EvalRecord =
        serde_json::from_str(&text).map_err(|e| Error::invalid(&path, "-", e.to_string()))?;
    Ok(Some(r))
}

/// Points along a path at most half a coverage cell apart.
fn dense(path: &[Pose2]) -> Vec<P2> {
    let mut pts = Vec::with_capacity(path.len());
    for w in path.windows(2) {
        let (a, b) = (w[0].position(), w[1].position());
        let steps = ((b - a).norm() / (0.5 * COVERAGE_CELL_M)).ceil().max(1.0) as usize;
        for k in 0..steps {
            pts.push(a + (b - a) * (k as f64 / steps as f64));
        }
    }
    if let Some(p) = path.last() {
        pts.push(p.position());
    }
    pts
}

/// Runs `policy` greedily under `config` from every start and measures the runs as `key`, with
/// the runs' trajectories; `None` if a stop request cut it short.
pub fn measure(
    key: &str,
    policy: &PolicyFile,
    config: &EvalConfig,
) -> Result<Option<(EvalRecord, crate::run::eval::EvalResult)>> {
    let result = evaluate(policy, config)?;
    if result.trajectories.len() < config.world.starts.len() {
        return Ok(None);
    }
    let robot = crate::bundled::robot_with_args(&config.robot, &config.xacro_args)?;
    let free = FreeSpace::new(&config.world, robot.radius_m(), COVERAGE_CELL_M);
    let points: Vec<Vec<P2>> = result.trajectories.iter().map(|t| dense(t)).collect();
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
        })
        .collect();
    let record = EvalRecord {
        key: key.to_owned(),
        runs,
        explored_all: free.visited_share(points.iter().flatten()),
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

/// Runs `cell` (its run must be trained) and writes its record, and its figure when drawn. An
/// evaluation cut short by a stop request writes nothing and returns `None`.
pub fn run(
    out: &Path,
    runs_dir: &Path,
    cell: &EvalCell,
    training: &Training,
) -> Result<Option<EvalRecord>> {
    let policy_path = runs_dir.join(&training.key).join(cell.which.file());
    let policy = PolicyFile::load(&policy_path)?;
    let mut config = EvalConfig::for_run(&training.config)?;
    config.world = crate::bundled::world(&cell.world)?;
    config.landmarks = cell.landmarks;
    config.goal = cell.goal;
    config.max_basic_actions = cell.max_basic_actions;
    config.seed = cell.noise_seed;
    let Some((record, result)) = measure(&cell.key, &policy, &config)? else {
        return Ok(None);
    };
    if cell.draw {
        let traj: Vec<_> = result
            .trajectories
            .into_iter()
            .zip(result.test.per_run.iter().map(|r| r.outcome))
            .collect();
        let caption = format!(
            "{}: {} of {} collide, {:.0} % of the world explored",
            cell.key,
            record.count(Outcome::Collision),
            record.runs.len(),
            100.0 * record.explored_all
        );
        let svg = crate::plot::trajectories::render_trajectories(&config.world, &traj, &caption);
        super::figures::save(&figure_path(out, cell), &svg)?;
    }
    save(&record_path(out, cell), &record)?;
    Ok(Some(record))
}
