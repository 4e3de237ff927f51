//! Running a study's cells, all of them or one shard's, and writing its table, summary and
//! figures once every cell is on disk.

use super::{
    Cell, DIR_SETTINGS, TransferConfig, claim_dir, figures, load_record, record_path, table,
};
use crate::error::{Error, Result};
use crate::run::policy_file::PolicyFile;
use crate::sweep::cells::{self, EvalRecord};
use crate::sweep::shard::{Missing, Shard};
use std::path::Path;

/// Progress: cells done of all.
pub type Progress<'a> = &'a (dyn Fn(usize, usize) + Sync);

/// What a (possibly sharded) study left in its directory.
#[derive(Debug, Clone, PartialEq)]
pub enum Outcome {
    /// Every cell is finished; the table, summary and figures are written.
    Complete(Box<table::Summary>),
    /// This shard's cells are finished, these of other shards not yet; nothing is merged.
    Waiting {
        /// The cells not finished.
        missing: Vec<Missing>,
        /// Cells in all (training runs and evaluations).
        cells: usize,
    },
}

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

/// Runs every missing cell of `config` that `shard` owns into `out` on `threads` threads. When
/// every cell is finished (always, unsharded) it writes `transfer.csv`, `summary.json` and the
/// figures, from the cells alone.
pub fn transfer(
    config: &TransferConfig,
    out: &Path,
    threads: usize,
    shard: Shard,
    progress: Progress<'_>,
) -> Result<Outcome> {
    config.validate()?;
    claim_dir(out, config)?;
    crate::studies::record(
        out,
        &crate::studies::StudyConfig::Transfer(Box::new(config.clone())),
        shard.count,
    )?;
    // The matrix's training runs first: their policies are cells' policies like the others.
    if let Some(grid) = &config.train {
        grid.train_all(out, threads, shard)?;
    }
    let units = Units::new(config, out)?;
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
    let done = std::sync::atomic::AtomicUsize::new(owned.len() - pending.len());
    progress(done.load(std::sync::atomic::Ordering::Relaxed), owned.len());
    let work = |i: usize| -> Result<()> {
        let cell = &cells[i];
        let Some(policy) = &policies[cell.policy] else {
            return Ok(());
        };
        let eval = units.config.eval_config(cell, policy)?;
        if let Some((record, _)) = cells::measure(&keys[i], policy, &eval)? {
            cells::save(&record_path(out, &keys[i]), &record)?;
            let n = done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
            progress(n, owned.len());
        }
        Ok(())
    };
    let failures = crate::sweep::pool::pool(&pending, threads, &work);
    if crate::run::stop::requested() {
        return Err(Error::Interrupted {
            message: "every finished cell is kept; run the same command again to continue".into(),
        });
    }
    if let Some((_, e)) = failures.into_iter().next() {
        return Err(e);
    }
    let missing = units.missing(out)?;
    if !missing.is_empty() && shard.is_partial() {
        return Ok(Outcome::Waiting {
            missing,
            cells: units.total(),
        });
    }
    write_results(&units, out, &missing, shard.count).map(|s| Outcome::Complete(Box::new(s)))
}

/// Writes the table, summary and figures of a study whose cells are all in `out` (by any number
/// of shards), or fails listing the missing ones with the shards of `shards` that own them.
pub fn merge(config: &TransferConfig, out: &Path, shards: usize) -> Result<table::Summary> {
    config.validate()?;
    if !out.join(DIR_SETTINGS).exists() {
        return Err(Error::config(
            "out",
            format!("{} holds no transfer study ({DIR_SETTINGS})", out.display()),
        ));
    }
    claim_dir(out, config)?;
    let units = Units::new(config, out)?;
    let missing = units.missing(out)?;
    write_results(&units, out, &missing, shards)
}

fn write_results(
    units: &Units,
    out: &Path,
    missing: &[Missing],
    shards: usize,
) -> Result<table::Summary> {
    if !missing.is_empty() {
        return Err(Error::config(
            "transfer.cells",
            crate::sweep::shard::missing_message(missing, units.total(), shards),
        ));
    }
    let config = &units.config;
    let policies: Vec<PolicyFile> = config
        .policies
        .iter()
        .map(|p| PolicyFile::load(p))
        .collect::<Result<_>>()?;
    let records: Vec<EvalRecord> = units
        .keys
        .iter()
        .map(|k| {
            load_record(out, k)?
                .ok_or_else(|| Error::config("transfer.cells", format!("{k} missing")))
        })
        .collect::<Result<_>>()?;
    let rows = table::rows(config, &policies, &units.cells, &records);
    table::write_csv(&out.join("transfer.csv"), config, &rows)?;
    let summary = table::summarize(config, &rows);
    table::save_summary(&out.join("summary.json"), &summary)?;
    figures::draw(out, config, &summary)?;
    Ok(summary)
}
