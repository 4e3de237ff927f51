//! `qnav transfer`: how learned policies hold up under other dynamics, robots, backends and
//! sensing. A study is a grid of cells (policy x world x backend x robot x test profile x swept
//! field values x noise seed), each one greedy evaluation from every start, kept in its own file
//! so that a study resumes; `transfer.csv`, `summary.json` and the figures are written from the
//! cells alone ([`table`], [`figures`]).

pub mod figures;
mod run;
pub mod table;
pub mod train_grid;

pub use run::{merge, transfer};

use crate::error::{Error, Result};
use crate::run::eval::EvalConfig;
use crate::run::policy_file::PolicyFile;
use crate::sim::{BackendKind, DynamicsProfile};
use crate::sweep::cells::EvalRecord;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// One swept field of the dynamics profile and its values, as `FIELD=V1,V2,...`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Sweep {
    /// A numeric field of a dynamics profile, like `wheel_slip_frac` or `sensor.range_sigma_m`.
    pub field: String,
    /// Its values, in the order given.
    pub values: Vec<f64>,
}

impl Sweep {
    /// Parses `FIELD=V1,V2,...`, checking that every value is a valid setting of the field.
    pub fn parse(s: &str) -> Result<Self> {
        let bad = |m: String| Error::config("transfer.sweep", m);
        let (field, values) = s.split_once('=').ok_or_else(|| {
            bad(format!(
                "{s:?}; expected FIELD=V1,V2 like wheel_slip_frac=0,0.1,0.2"
            ))
        })?;
        let values: Vec<f64> = values
            .split(',')
            .map(|v| {
                v.trim()
                    .parse::<f64>()
                    .map_err(|_| bad(format!("{v:?} in {s:?} is not a number")))
            })
            .collect::<Result<_>>()?;
        if values.is_empty() || values.len() > 100 {
            return Err(bad(format!("{s:?}: expected 1 to 100 values")));
        }
        let field = field.trim().to_owned();
        for v in &values {
            DynamicsProfile::paper().set(&format!("{field}={v}"))?;
        }
        Ok(Self { field, values })
    }
}

/// A transfer study.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TransferConfig {
    /// Policy files (several training seeds and representations).
    pub policies: Vec<PathBuf>,
    /// Worlds (empty: each policy's own).
    pub worlds: Vec<String>,
    /// Test profiles the swept fields are set on (names or files).
    pub profiles: Vec<String>,
    /// Swept fields, a grid.
    pub sweeps: Vec<Sweep>,
    /// Backends.
    pub backends: Vec<BackendKind>,
    /// Robots (empty: each policy's own).
    pub robots: Vec<String>,
    /// Noise seeds of every cell, as their numbers.
    #[serde(deserialize_with = "crate::studies::seed_numbers::deserialize")]
    pub noise_seeds: Vec<u64>,
    /// Landmarks seen.
    pub landmarks: bool,
    /// The goal ends a run; without it a run ends by collision or at the action cap, and the
    /// study measures collisions and the share of the world explored (the paper's Fig. 8/9).
    #[serde(default = "yes", skip_serializing_if = "is_yes")]
    pub goal: bool,
    /// Basic actions per run at most (default: each policy's episode cap).
    pub max_basic_actions: Option<usize>,
    /// Policies to train first, under each of several profiles (a train-under/test-under
    /// matrix); their best policies join `policies`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub train: Option<train_grid::TrainGrid>,
}

fn yes() -> bool {
    true
}

fn is_yes(b: &bool) -> bool {
    *b
}

/// The most worlds one entry of a world list may stand for.
pub const MAX_WORLDS_PER_ENTRY: u64 = 10_000;

/// A study's world list as its cells take it: `generated:KIND:K` stands for the K generated
/// worlds `generated-KIND-0` to `generated-KIND-(K-1)` ([`crate::worldgen::generate::name`]), a
/// directory for every `.toml` file in it (sorted by name), anything else for itself. The
/// study records the expanded list, so that a directory that changed later is a study with
/// other settings, not silently another one.
pub fn expand_worlds(entries: &[String]) -> Result<Vec<String>> {
    use crate::worldgen::generate::{KINDS, Kind};
    let mut out = Vec::new();
    for e in entries {
        if let Some(rest) = e.strip_prefix("generated:") {
            let kinds = KINDS;
            let bad = || {
                Error::config(
                    "transfer.worlds",
                    format!(
                        "{e:?}; expected generated:KIND:K with KIND one of {} and K from 1 to \
                         {MAX_WORLDS_PER_ENTRY}",
                        kinds.map(Kind::name).join(", ")
                    ),
                )
            };
            let (kind, count) = rest.split_once(':').ok_or_else(bad)?;
            let kind = (kinds.into_iter().find(|k| k.name() == kind)).ok_or_else(bad)?;
            let count = (count.parse::<u64>().ok())
                .filter(|k| (1..=MAX_WORLDS_PER_ENTRY).contains(k))
                .ok_or_else(bad)?;
            out.extend((0..count).map(|seed| crate::worldgen::generate::name(kind, seed)));
        } else if Path::new(e).is_dir() {
            let read = std::fs::read_dir(e).map_err(|err| Error::io(Path::new(e), err))?;
            let mut files = Vec::new();
            for entry in read {
                let path = entry.map_err(|err| Error::io(Path::new(e), err))?.path();
                if path.is_file() && path.extension().is_some_and(|x| x == "toml") {
                    files.push(path.display().to_string());
                }
            }
            if files.is_empty() {
                return Err(Error::config(
                    "transfer.worlds",
                    format!("{e}: a directory with no world (.toml) files"),
                ));
            }
            files.sort();
            out.extend(files);
        } else {
            out.push(e.clone());
        }
    }
    Ok(out)
}

/// One evaluation of a study.
#[derive(Debug, Clone, PartialEq)]
pub struct Cell {
    /// Index into the study's policies.
    pub policy: usize,
    /// World (`None`: the policy's own).
    pub world: Option<String>,
    /// Backend.
    pub backend: BackendKind,
    /// Robot (`None`: the policy's own).
    pub robot: Option<String>,
    /// Test profile.
    pub profile: String,
    /// The swept fields' values, one per sweep.
    pub values: Vec<f64>,
    /// Noise seed.
    pub noise_seed: u64,
}

/// A name's last path component without extension, for keys and labels.
pub fn stem(s: &str) -> String {
    Path::new(s)
        .file_stem()
        .map_or_else(|| s.to_owned(), |x| x.to_string_lossy().into_owned())
}

/// How `name`, one of `names` (a study's profiles, worlds or robots, each given once), is
/// written in cell keys and tables: its stem (`noisy`), unless another of `names` has the same
/// stem (the bundled `noisy` and a file `./noisy.toml`), when it is the whole name with its path
/// written into one word (`noisy.toml`, `lab_noisy.toml`), so that two settings never share a
/// cell or a row.
pub fn label(names: &[String], name: &str) -> String {
    let own = stem(name);
    if names.iter().filter(|n| stem(n) == own).count() < 2 {
        return own;
    }
    let mut whole = name;
    while let Some(rest) = whole.strip_prefix("./") {
        whole = rest;
    }
    whole.replace(['/', '\\'], "_")
}

/// Refuses a list (`what`, under config field `field`) that names one thing twice: its cells
/// would be run once and counted twice.
fn once<T: PartialEq + std::fmt::Debug>(field: &str, what: &str, list: &[T]) -> Result<()> {
    for (i, x) in list.iter().enumerate() {
        if list[..i].contains(x) {
            return Err(Error::config(
                field,
                format!("{what} {x:?} is given twice; give each once"),
            ));
        }
    }
    Ok(())
}

impl Cell {
    /// Its key, also its file under `cells/`.
    pub fn key(&self, config: &TransferConfig) -> String {
        let sweep: Vec<String> = config
            .sweeps
            .iter()
            .zip(&self.values)
            .map(|(s, v)| format!("{}={v}", s.field))
            .collect();
        format!(
            "policy{}/{}/{}/{}/{}/{}/noise{}",
            self.policy,
            (self.world.as_deref()).map_or_else(|| "own".into(), |w| label(&config.worlds, w)),
            self.backend.name(),
            (self.robot.as_deref()).map_or_else(|| "own".into(), |r| label(&config.robots, r)),
            label(&config.profiles, &self.profile),
            if sweep.is_empty() {
                "-".into()
            } else {
                sweep.join(",")
            },
            self.noise_seed
        )
    }
}

/// Every combination of the swept fields' values, the first field varying slowest.
fn grid(sweeps: &[Sweep]) -> Vec<Vec<f64>> {
    sweeps.iter().fold(vec![vec![]], |acc, s| {
        acc.iter()
            .flat_map(|prefix| {
                s.values.iter().map(move |v| {
                    let mut p = prefix.clone();
                    p.push(*v);
                    p
                })
            })
            .collect()
    })
}

impl TransferConfig {
    /// A study of `policies` as `qnav transfer` runs it without options: each policy in its own
    /// world and robot under the `paper` test dynamics, planar, 3 noise seeds, landmarks seen,
    /// each policy's episode cap, nothing swept or trained.
    pub fn new(policies: Vec<PathBuf>) -> Self {
        Self {
            policies,
            worlds: vec![],
            profiles: vec!["paper".into()],
            sweeps: vec![],
            backends: vec![BackendKind::Planar],
            robots: vec![],
            noise_seeds: vec![0, 1, 2],
            landmarks: true,
            goal: true,
            max_basic_actions: None,
            train: None,
        }
    }

    /// Checks the settings.
    pub fn validate(&self) -> Result<()> {
        let bad = |f: &str, m: &str| Err(Error::config(f, m));
        if let Some(g) = &self.train {
            if g.profiles.is_empty() || g.reprs.is_empty() || g.seeds.is_empty() || g.episodes == 0
            {
                return bad(
                    "transfer.train",
                    "expected training profiles, representations, seeds and episodes",
                );
            }
            for p in &g.profiles {
                let base = DynamicsProfile::resolve(p)?;
                for r in &g.randomize {
                    r.validate(&base)?;
                }
            }
        }
        if self.policies.is_empty() && self.train.is_none() {
            return bad("transfer.policies", "no policy given");
        }
        if self.profiles.is_empty() || self.backends.is_empty() {
            return bad("transfer.profiles", "no test profile or backend");
        }
        crate::studies::check_seeds("transfer.noise_seeds", &self.noise_seeds, 1000)?;
        if let Some(g) = &self.train {
            crate::studies::check_seeds("transfer.train.seeds", &g.seeds, 1000)?;
        }
        for p in &self.profiles {
            DynamicsProfile::resolve(p)?;
        }
        self.given_once()?;
        // Counted, not built: a grid too large to hold would take the memory before the check.
        let cells = self.cell_count();
        if cells > MAX_CELLS {
            return Err(Error::config(
                "transfer.sweep",
                format!(
                    "{} cells; at most 1,000,000",
                    if cells == u64::MAX {
                        "more than 1e19".to_owned()
                    } else {
                        cells.to_string()
                    }
                ),
            ));
        }
        Ok(())
    }

    /// Refuses a policy, world, robot, profile, backend, swept field or value given twice (and
    /// the same in the matrix's training side): one cell, counted as two.
    fn given_once(&self) -> Result<()> {
        once("transfer.policies", "the policy", &self.policies)?;
        once("transfer.worlds", "the world", &self.worlds)?;
        once("transfer.robots", "the robot", &self.robots)?;
        once("transfer.profiles", "the test profile", &self.profiles)?;
        once("transfer.profiles", "the backend", &self.backends)?;
        let fields: Vec<&str> = self.sweeps.iter().map(|s| s.field.as_str()).collect();
        once("transfer.sweep", "the swept field", &fields)?;
        for s in &self.sweeps {
            // By value: 0 and -0 are one setting.
            for (i, v) in s.values.iter().enumerate() {
                if s.values[..i].contains(v) {
                    return Err(Error::config(
                        "transfer.sweep",
                        format!(
                            "{}={} is given twice; give each value once",
                            s.field,
                            crate::error::num(*v)
                        ),
                    ));
                }
            }
        }
        if let Some(g) = &self.train {
            once(
                "transfer.train.profiles",
                "the training profile",
                &g.profiles,
            )?;
            once("transfer.train.reprs", "the representation", &g.reprs)?;
            crate::sim::randomize::distinct(&g.randomize)?;
        }
        Ok(())
    }

    /// The number of cells [`Self::cells`] gives, counted without building them (`u64::MAX`
    /// beyond).
    pub fn cell_count(&self) -> u64 {
        let trained = self.train.as_ref().map_or(0, |g| {
            let variants = if g.randomize.is_empty() { 1 } else { 2 };
            (g.profiles.len() as u64)
                .saturating_mul(variants)
                .saturating_mul(g.reprs.len() as u64)
                .saturating_mul(g.seeds.len() as u64)
        });
        let policies = (self.policies.len() as u64).saturating_add(trained);
        [
            policies,
            self.worlds.len().max(1) as u64,
            self.backends.len() as u64,
            self.robots.len().max(1) as u64,
            self.profiles.len() as u64,
            self.noise_seeds.len() as u64,
        ]
        .into_iter()
        .chain(self.sweeps.iter().map(|s| s.values.len() as u64))
        .fold(1u64, u64::saturating_mul)
    }

    /// Every cell, in canonical order: policy, world, backend, robot, profile, grid point, noise.
    pub fn cells(&self) -> Vec<Cell> {
        let worlds: Vec<Option<String>> = if self.worlds.is_empty() {
            vec![None]
        } else {
            self.worlds.iter().cloned().map(Some).collect()
        };
        let robots: Vec<Option<String>> = if self.robots.is_empty() {
            vec![None]
        } else {
            self.robots.iter().cloned().map(Some).collect()
        };
        let grid = grid(&self.sweeps);
        let mut out = Vec::new();
        for policy in 0..self.policies.len() {
            for world in &worlds {
                for &backend in &self.backends {
                    for robot in &robots {
                        for profile in &self.profiles {
                            for values in &grid {
                                for &noise_seed in &self.noise_seeds {
                                    out.push(Cell {
                                        policy,
                                        world: world.clone(),
                                        backend,
                                        robot: robot.clone(),
                                        profile: profile.clone(),
                                        values: values.clone(),
                                        noise_seed,
                                    });
                                }
                            }
                        }
                    }
                }
            }
        }
        out
    }

    /// Loads what the study names before anything is written: its worlds and robots, and the
    /// policies it is given (the matrix's own are trained by it).
    pub fn resolve_inputs(&self) -> Result<()> {
        for w in &self.worlds {
            crate::worldgen::generate::world(w)?;
        }
        for r in &self.robots {
            crate::bundled::robot_with_args(r, &crate::robot::urdf::XacroArgs::new())?;
        }
        if let Some(g) = &self.train {
            crate::bundled::world(&g.world)?;
        }
        for p in &self.policies {
            PolicyFile::load(p)?;
        }
        Ok(())
    }

    /// The test dynamics of `cell`: its profile with the swept values set.
    pub fn dynamics(&self, cell: &Cell) -> Result<DynamicsProfile> {
        let mut p = DynamicsProfile::resolve(&cell.profile)?;
        for (s, v) in self.sweeps.iter().zip(&cell.values) {
            p.set(&format!("{}={v}", s.field))?;
        }
        Ok(p)
    }

    /// The evaluation of `cell` with `policy`.
    pub fn eval_config(&self, cell: &Cell, policy: &PolicyFile) -> Result<EvalConfig> {
        let world_name = cell.world.clone().unwrap_or_else(|| policy.world.clone());
        let (world, regions) = crate::worldgen::generate::world_annotated(&world_name)?;
        Ok(EvalConfig {
            world,
            regions,
            robot: cell.robot.clone().unwrap_or_else(|| policy.robot.clone()),
            xacro_args: if cell.robot.is_none() {
                policy.xacro_args.clone()
            } else {
                crate::robot::urdf::XacroArgs::new()
            },
            backend: cell.backend,
            dynamics: self.dynamics(cell)?,
            landmarks: self.landmarks,
            goal: self.goal,
            max_basic_actions: self.max_basic_actions,
            seed: cell.noise_seed,
        })
    }
}

/// The training dynamics of the run a policy file belongs to (its directory's `config.json`), or
/// `unknown` without one.
pub fn training_dynamics(policy: &Path) -> String {
    policy
        .parent()
        .map(|d| d.join(crate::run::config::CONFIG_FILE))
        .and_then(|p| std::fs::read_to_string(p).ok())
        .and_then(|t| serde_json::from_str::<serde_json::Value>(&t).ok())
        .and_then(|v| {
            let name = v["dynamics"]["name"].as_str()?.to_owned();
            let randomized = v["randomize"].as_array().is_some_and(|r| !r.is_empty());
            Some(if randomized {
                name + "~randomized"
            } else {
                name
            })
        })
        .unwrap_or_else(|| "unknown".into())
}

pub(crate) fn record_path(out: &Path, key: &str) -> PathBuf {
    out.join("cells").join(format!("{key}.json"))
}

/// The record of the cell `key` if it was finished before, one run from each of `starts`
/// starts.
pub fn load_record(out: &Path, key: &str, starts: usize) -> Result<Option<EvalRecord>> {
    crate::sweep::cells::load_record(&record_path(out, key), key, Some(starts))
}

pub(crate) const DIR_SETTINGS: &str = "transfer.json";

/// The most cells a study may have: a million evaluations is weeks of a cluster's time, and
/// their keys alone take hundreds of megabytes.
pub const MAX_CELLS: u64 = 1_000_000;

/// Refuses a directory that holds a study with other settings; records them otherwise.
pub(crate) fn claim_dir(out: &Path, config: &TransferConfig) -> Result<()> {
    crate::sweep::record::claim(out, DIR_SETTINGS, config, |_| {
        format!(
            "{} holds a transfer study with other settings; use another `out`",
            out.display()
        )
    })
}
