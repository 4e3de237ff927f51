//! Running a study's cells, all of them or one shard's, and writing its table, summary and
//! figures once every cell is on disk.

use super::{
    Cell, DIR_SETTINGS, TransferConfig, claim_dir, figures, load_record, record_path, table,
};
use crate::error::{Error, Result};
use crate::run::policy_file::PolicyFile;
use crate::sweep::cells::EvalRecord;
use crate::sweep::shard::Missing;
use crate::sweep::{self, Outcome, Study, SweepOptions, Work};
use std::path::Path;
use std::sync::atomic::{AtomicUsize, Ordering};

/// A study's cells with the unit of the sharded order each belongs to. Units are the matrix's
/// training runs (each with the evaluations of its policy, which need its file), then the
/// evaluations of the given policies, one unit each.
struct Units {
    config: TransferConfig,
    cells: Vec<Cell>,
    keys: Vec<String>,
    unit: Vec<usize>,
    trainings: usize,
    given: usize,
}

impl Units {
    fn new(config: &TransferConfig, out: &Path) -> Result<Self> {
        let given = config.policies.len();
        let mut config = config.clone();
        let trained = match &config.train {
            Some(grid) => grid
                .runs(out)?
                .into_iter()
                .map(|(_, dir)| dir.join(crate::run::config::BEST_POLICY))
                .collect(),
            None => Vec::new(),
        };
        let trainings = trained.len();
        config.policies.extend(trained);
        let cells = config.cells();
        let keys = cells.iter().map(|c| c.key(&config)).collect();
        let mut next = trainings;
        let unit = cells
            .iter()
            .map(|c| {
                if c.policy >= given {
                    c.policy - given
                } else {
                    next += 1;
                    next - 1
                }
            })
            .collect();
        Ok(Self {
            config,
            cells,
            keys,
            unit,
            trainings,
            given,
        })
    }

    fn missing(&self, out: &Path) -> Result<Vec<Missing>> {
        let mut missing = match &self.config.train {
            Some(grid) => grid.missing(out)?,
            None => Vec::new(),
        };
        for (i, key) in self.keys.iter().enumerate() {
            if !record_path(out, key).exists() {
                missing.push(Missing {
                    key: format!("cells/{key}"),
                    index: self.unit[i],
                });
            }
        }
        Ok(missing)
    }

    fn total(&self) -> usize {
        self.trainings + self.cells.len()
    }
}

impl Study for TransferConfig {
    type Ran = ();
    type Results = Box<table::Summary>;
    const CELLS_FIELD: &'static str = "transfer.cells";

    fn validate(&self) -> Result<()> {
        TransferConfig::validate(self)
    }

    fn claim(&self, out: &Path, shards: usize) -> Result<()> {
        // What a typo makes fail, found before the directory is claimed for these settings.
        self.resolve_inputs()?;
        claim_dir(out, self)?;
        crate::studies::record(
            out,
            &crate::studies::StudyConfig::Transfer(Box::new(self.clone())),
            shards,
        )
    }

    fn claimed(&self, out: &Path) -> Result<()> {
        if !out.join(DIR_SETTINGS).exists() {
            return Err(Error::config(
                "out",
                format!("{} holds no transfer study ({DIR_SETTINGS})", out.display()),
            ));
        }
        claim_dir(out, self)
    }

    fn run_owned(&self, out: &Path, options: &SweepOptions<'_>, threads: usize) -> Result<()> {
        let (shard, stop) = (options.shard, &options.stop);
        // The matrix's training runs first: their policies are cells' policies like the others.
        if let Some(grid) = &self.train {
            grid.train_all(out, threads, shard, stop)?;
            if stop.requested() {
                return Ok(());
            }
        }
        let units = Units::new(self, out)?;
        let (cells, keys) = (&units.cells, &units.keys);
        let owned: Vec<usize> = (0..cells.len())
            .filter(|&i| shard.owns(units.unit[i]))
            .collect();
        let pending: Vec<usize> = owned
            .iter()
            .copied()
            .filter(|&i| !record_path(out, &keys[i]).exists())
            .collect();
        // Only the policies this shard evaluates: another shard's may not be trained yet.
        let mut policies: Vec<Option<PolicyFile>> = vec![None; units.config.policies.len()];
        for &i in &pending {
            let p = cells[i].policy;
            if policies[p].is_none() {
                let path = &units.config.policies[p];
                if p >= units.given && !path.exists() {
                    // Its training run is another process's now (its lock): left to it.
                    continue;
                }
                policies[p] = Some(PolicyFile::load(path)?);
            }
        }
        let work = |done: usize| Work {
            done: done as u64,
            total: owned.len() as u64,
            trained: 0,
            trainings: 0,
            evaluated: done,
            evals: owned.len(),
        };
        let done = AtomicUsize::new(owned.len() - pending.len());
        options.report(work(done.load(Ordering::Relaxed)));
        let evaluate = |i: usize| -> Result<()> {
            let cell = &cells[i];
            let Some(policy) = &policies[cell.policy] else {
                return Ok(());
            };
            let eval = units.config.eval_config(cell, policy)?;
            if let Some((record, _)) = sweep::cells::measure(
                &keys[i],
                policy,
                &eval,
                &sweep::measures::MeasureSettings::PRE_REGISTERED,
                stop,
            )? {
                sweep::cells::save(&record_path(out, &keys[i]), &record)?;
                options.report(work(done.fetch_add(1, Ordering::Relaxed) + 1));
            }
            Ok(())
        };
        let failures = sweep::pool::pool(&pending, threads, stop, &evaluate);
        if stop.requested() {
            return Ok(());
        }
        match failures.into_iter().next() {
            Some((_, e)) => Err(e),
            None => Ok(()),
        }
    }

    fn missing(&self, out: &Path) -> Result<(Vec<Missing>, usize)> {
        let units = Units::new(self, out)?;
        Ok((units.missing(out)?, units.total()))
    }

    fn write_results(&self, out: &Path) -> Result<Box<table::Summary>> {
        let units = Units::new(self, out)?;
        let config = &units.config;
        let policies: Vec<PolicyFile> = config
            .policies
            .iter()
            .map(|p| PolicyFile::load(p))
            .collect::<Result<_>>()?;
        // Each record holds one run from each start of the cell's world.
        let mut starts = std::collections::BTreeMap::new();
        let records: Vec<EvalRecord> = (units.keys.iter().zip(&units.cells))
            .map(|(k, cell)| {
                let world = (cell.world.as_ref()).unwrap_or(&policies[cell.policy].world);
                let n = match starts.get(world) {
                    Some(&n) => n,
                    None => {
                        let n = crate::worldgen::generate::world(world)?.starts.len();
                        starts.insert(world.clone(), n);
                        n
                    }
                };
                load_record(out, k, n)?
                    .ok_or_else(|| Error::config("transfer.cells", format!("{k} missing")))
            })
            .collect::<Result<_>>()?;
        let rows = table::rows(config, &policies, &units.cells, &records);
        table::write_csv(&out.join("transfer.csv"), config, &rows)?;
        let summary = table::summarize(config, &rows);
        table::save_summary(&out.join("summary.json"), &summary)?;
        figures::draw(out, config, &summary)?;
        Ok(Box::new(summary))
    }
}

/// Runs the cells of `config` that `options.shard` owns into `out`. When every cell is finished
/// (always, unsharded) it writes `transfer.csv`, `summary.json` and the figures, from the cells
/// alone.
pub fn transfer(
    config: &TransferConfig,
    out: &Path,
    options: &SweepOptions<'_>,
) -> Result<Outcome<Box<table::Summary>>> {
    let fresh = !out.join(DIR_SETTINGS).exists();
    let run = sweep::run(config, out, options);
    if run.is_err() && fresh {
        unclaim_if_nothing_done(out);
    }
    Ok(run?.outcome)
}

/// Removes the claim of a study that failed before any of its work was kept (no cell, no
/// training run), so that the corrected command may use the directory: a claim that outlived
/// its typo refused it as "a study with other settings".
fn unclaim_if_nothing_done(out: &Path) {
    if out.join("cells").exists() || out.join("train").exists() {
        return;
    }
    for file in [DIR_SETTINGS, crate::sweep::record::SWEEP_FILE] {
        let _ = std::fs::remove_file(out.join(file));
    }
    // Only if empty: it may hold job files, or be the user's own.
    let _ = std::fs::remove_dir(out);
}

/// Writes the table, summary and figures of a study whose cells are all in `out` (by any number
/// of shards), or fails listing the missing ones with the shards of `shards` that own them.
pub fn merge(config: &TransferConfig, out: &Path, shards: usize) -> Result<Box<table::Summary>> {
    sweep::merge(config, out, shards)
}
