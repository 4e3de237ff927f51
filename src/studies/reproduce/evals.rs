//! A reproduction's evaluation cells: where each record (`evals/KEY.json`) and figure lives, and
//! running one, with the trajectory figure when the report shows it.

use super::plan::{EvalCell, Training};
use crate::env::Outcome;
use crate::error::Result;
use crate::run::eval::EvalConfig;
use crate::run::policy_file::PolicyFile;
use crate::run::stop::StopToken;
use crate::sweep::cells::{EvalRecord, load_record, measure, save};
use std::path::{Path, PathBuf};

/// Where the record of `cell` lives under the reproduction's directory.
pub fn record_path(out: &Path, cell: &EvalCell) -> PathBuf {
    out.join("evals").join(format!("{}.json", cell.key))
}

/// Where the figure of `cell` lives.
pub fn figure_path(out: &Path, cell: &EvalCell) -> PathBuf {
    out.join("figures")
        .join(format!("{}.svg", cell.key.replace('/', "_")))
}

/// The record of `cell` if it was finished before (one run from each of its world's starts).
pub fn load(out: &Path, cell: &EvalCell) -> Result<Option<EvalRecord>> {
    let path = record_path(out, cell);
    if !path.exists() {
        return Ok(None);
    }
    let starts = crate::bundled::world(&cell.world)?.starts.len();
    let record = load_record(&path, &cell.key, Some(starts))?;
    if let Some(r) = &record
        && r.measures != cell.measures
    {
        return Err(crate::Error::invalid(
            &path,
            "measures",
            format!(
                "{:?}; this reproduction measures with {:?} (its protocol's): delete the record \
                 and resume to evaluate it again",
                r.measures, cell.measures
            ),
        ));
    }
    Ok(record)
}

/// Runs `cell` (its run must be trained) and writes its record, and its figure when drawn. An
/// evaluation cut short by a stop request writes nothing and returns `None`.
pub fn run(
    out: &Path,
    runs_dir: &Path,
    cell: &EvalCell,
    training: &Training,
    stop: &StopToken,
) -> Result<Option<EvalRecord>> {
    let policy_path = runs_dir.join(&training.key).join(cell.which.file());
    let policy = PolicyFile::load(&policy_path)?;
    let mut config = EvalConfig::for_run(&training.config)?;
    (config.world, config.regions) = crate::bundled::world_annotated(&cell.world)?;
    config.landmarks = cell.landmarks;
    config.goal = cell.goal;
    config.max_basic_actions = cell.max_basic_actions;
    // Noise of its own per policy and world (docs/preregistration.md), never a training stream.
    config.seed =
        crate::rng::evaluation_seed(&cell.run, cell.which.file(), &cell.world, cell.noise_seed);
    let Some((record, result)) = measure(&cell.key, &policy, &config, &cell.measures, stop)? else {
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
        crate::plot::png::save_svg_png(&figure_path(out, cell), &svg)?;
    }
    save(&record_path(out, cell), &record)?;
    Ok(Some(record))
}
