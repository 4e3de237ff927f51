//! `qnav reproduce`: the paper's Section 5 as one resumable job. It plans every training run and
//! evaluation ([`plan`]), runs the missing ones in parallel ([`cells`]), and writes `REPORT.md`,
//! `results.json` and the figures from what is on disk ([`results`], [`report`]).
//!
//! Layout of the output directory:
//! - `reproduce.json`: the settings (a later run on the directory must use the same);
//! - `sweep.json`: the last invocation's whole configuration, for `qnav merge DIR` ([`crate::studies::SweepRecord`]);
//! - `runs/KEY/`: one training run directory per cell (`table1/color-rlpr/seed-3`, ...);
//! - `evals/KEY.json`: one record per evaluation cell;
//! - `figures/`: learning curves and trajectory figures (SVG, with PNG beside them);
//! - `results.json`, `REPORT.md`: written last, from the cells alone.

pub mod blocks;
pub mod cells;
pub mod claims;
pub mod curve;
pub mod curves;
pub mod evals;
pub mod figures;
pub mod learning;
pub mod paths;
pub mod plan;
pub mod pooled;
pub mod protocol;
pub mod report;
pub mod results;

use crate::error::{Error, Result};
use serde::{Deserialize, Serialize};
use std::path::Path;

pub use crate::sweep::Work;
use crate::sweep::shard::Missing;
use crate::sweep::{self, Outcome, Study, SweepOptions};
pub use results::Results;

/// The experiments of the paper's Section 5 that a reproduction can run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Part {
    /// Table 1 and Fig. 5/6: five representations in `office`.
    Table1,
    /// The metric baselines over a sweep of their tilings, and from random start poses.
    Baselines,
    /// Table 2 and Fig. 7: transfer to worlds with other dimensions and angles.
    Table2,
    /// Fig. 8: landmarks off, no goal, in the training world `corridors`.
    Fig8,
    /// Fig. 9: the same policies in the unknown world.
    Fig9,
    /// Sec. 5.2's last paragraph: only the immediate surroundings (R9..R13) against full RLPR.
    Ablation,
    /// Sec. 5.1: color-RLPR and color-GRLPR in `office` over 250,000 episodes.
    Long,
}

impl Part {
    /// Every part, in report order.
    pub const ALL: [Part; 7] = [
        Part::Table1,
        Part::Baselines,
        Part::Table2,
        Part::Fig8,
        Part::Fig9,
        Part::Ablation,
        Part::Long,
    ];

    /// Lower-case name.
    pub fn name(self) -> &'static str {
        match self {
            Part::Table1 => "table1",
            Part::Baselines => "baselines",
            Part::Table2 => "table2",
            Part::Fig8 => "fig8",
            Part::Fig9 => "fig9",
            Part::Ablation => "ablation",
            Part::Long => "long",
        }
    }
}

/// Episode counts and evaluation sizes, from the protocol ([`protocol::Protocol::scale`]): the
/// paper's where it gives them (15,000 and 40,000 episodes, 200 for the early test, a test every
/// 100) and qnav's where it does not (noise seeds, the action cap of a goal-free run, sweep seeds).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Scale {
    /// Table 1's episodes in `office`.
    pub office_episodes: u64,
    /// Table 2's episodes in `office-transfer`.
    pub transfer_episodes: u64,
    /// Fig. 8's and the ablation's episodes in `corridors`.
    pub corridors_episodes: u64,
    /// Fig. 8's early test after this many episodes.
    pub early_episodes: u64,
    /// A greedy test every this many episodes.
    pub test_every: u64,
    /// Basic actions of a goal-free run at most (qnav's choice).
    pub wander_actions: usize,
    /// Noise seeds per Table 2 cell (qnav's choice).
    pub table2_noise_seeds: u64,
    /// Noise seeds per Fig. 8/9 run (qnav's choice).
    pub wander_noise_seeds: u64,
    /// Training seeds of the baseline sweep at most (qnav's choice).
    pub sweep_seeds: u64,
    /// Training seeds of the ablation at most (qnav's choice, pre-registered).
    pub ablation_seeds: u64,
    /// Episodes of Sec. 5.1's long runs in `office` (the paper's 250,000).
    pub long_episodes: u64,
    /// Training seeds of the long runs at most (qnav's choice, pre-registered).
    pub long_seeds: u64,
}

/// A reproduction's settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ReproduceConfig {
    /// Training seeds of every representation, as their numbers (the baseline sweep and the
    /// ablation and the long runs take their first ones).
    #[serde(deserialize_with = "crate::studies::seed_numbers::deserialize")]
    pub seeds: Vec<u64>,
    /// The experiments, in report order.
    pub parts: Vec<Part>,
    /// Small episode counts (the protocol's `quick.` entries).
    pub quick: bool,
    /// The protocol: a bundled name (`paper`) or a TOML file.
    pub protocol: String,
    /// Entries of the protocol replaced (`--set KEY=VALUE`), in order.
    #[serde(default)]
    pub overrides: Vec<protocol::Override>,
}

impl ReproduceConfig {
    /// The default reproduction: every experiment of the `paper` protocol at the paper's episode
    /// counts, on the pre-registered confirmation block of training seeds
    /// ([`blocks::CONFIRMATION`], 10 seeds per representation).
    pub fn paper() -> Self {
        Self {
            seeds: blocks::CONFIRMATION.collect(),
            parts: Part::ALL.to_vec(),
            quick: false,
            protocol: "paper".into(),
            overrides: Vec::new(),
        }
    }

    /// [`Self::paper`] at the protocol's small episode counts with the confirmation block's
    /// first 2 seeds: to try it, and for CI.
    pub fn quick() -> Self {
        Self {
            seeds: blocks::CONFIRMATION.take(2).collect(),
            quick: true,
            ..Self::paper()
        }
    }

    /// Checks the settings (the protocol is checked when it is read).
    pub fn validate(&self) -> Result<()> {
        crate::studies::check_seeds("reproduce.seeds", &self.seeds, 100)?;
        if self.parts.is_empty() {
            return Err(Error::config("reproduce.parts", "no experiment chosen"));
        }
        // In report order, each once: a part twice would be run and reported twice.
        if let Some(w) = self.parts.windows(2).find(|w| w[0] >= w[1]) {
            return Err(Error::config(
                "reproduce.parts",
                format!(
                    "{} before {}; expected each experiment once, in report order ({})",
                    w[0].name(),
                    w[1].name(),
                    Part::ALL.map(Part::name).join(", ")
                ),
            ));
        }
        Ok(())
    }

    /// Its protocol, read, with the overrides applied.
    pub fn protocol(&self) -> Result<protocol::Protocol> {
        protocol::Protocol::load(&self.protocol, &self.overrides)
    }

    /// The first `n` seeds: the baseline sweep's ([`Scale::sweep_seeds`]), the ablation's, the
    /// long runs'.
    pub fn first_seeds(&self, n: u64) -> Vec<u64> {
        let n = usize::try_from(n).unwrap_or(usize::MAX);
        self.seeds.iter().copied().take(n).collect()
    }

    /// Which pre-registered block its seeds are.
    pub fn block(&self) -> blocks::Block {
        blocks::Block::of(&self.seeds)
    }

    /// Every cell.
    pub fn plan(&self) -> Result<plan::Plan> {
        let protocol = self.protocol()?;
        plan::Planner {
            seeds: self.seeds.clone(),
            scale: protocol.scale(self.quick)?,
            protocol,
        }
        .plan(&self.parts)
    }
}

/// What a directory's reproductions must share: cells of another protocol, override or scale
/// would be mixed into the tables otherwise.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct DirSettings {
    quick: bool,
    protocol: protocol::Record,
    scale: Scale,
}

/// Refuses a directory that holds a reproduction with other settings; records them otherwise.
fn claim_dir(out: &Path, config: &ReproduceConfig, p: &protocol::Protocol) -> Result<()> {
    let want = DirSettings {
        quick: config.quick,
        protocol: p.record.clone(),
        scale: p.scale(config.quick)?,
    };
    let overrides = |r: &protocol::Record| {
        let v: Vec<String> = r.overrides.iter().map(protocol::Override::text).collect();
        if v.is_empty() {
            "none".to_owned()
        } else {
            v.join(" ")
        }
    };
    crate::sweep::record::claim(out, DIR_SETTINGS, &want, |have| {
        // Only what differs, as the directory has it and as asked: listing the fields that agree
        // too read as if the user's own settings were refused.
        let mut differ = Vec::new();
        if have.quick != want.quick {
            differ.push(format!("quick {} (asked: {})", have.quick, want.quick));
        }
        let (h, w) = (&have.protocol, &want.protocol);
        if h.origin != w.origin || h.sha256 != w.sha256 {
            differ.push(format!(
                "protocol {} sha256 {} (asked: {} sha256 {})",
                h.origin, h.sha256, w.origin, w.sha256
            ));
        }
        let (ho, wo) = (overrides(h), overrides(w));
        if ho != wo {
            differ.push(format!("overrides {ho} (asked: {wo})"));
        }
        if differ.is_empty() {
            differ.push("the episode counts of another qnav version".into());
        }
        format!(
            "{} holds a reproduction with other settings: {}; use another `out`",
            out.display(),
            differ.join(", ")
        )
    })
}

/// A finished reproduction of the calibration block with the same settings but the seeds (or,
/// as a sensitivity variant, but the seeds and some protocol entries), whose verdicts a report
/// shows beside its own, labelled and never counted as evidence.
#[derive(Debug, Clone)]
pub struct Calibration {
    /// Its directory.
    pub dir: std::path::PathBuf,
    /// Its `results.json`.
    pub results: Results,
    /// The protocol entries it set that this reproduction does not, as `KEY=VALUE` (empty for
    /// the calibration block itself).
    pub variant: Vec<String>,
}

impl Calibration {
    /// Reads the reproduction in `dir` as the calibration block of `config`: refused unless its
    /// seeds are the calibration block's and its settings, but the seeds, are `config`'s.
    pub fn load(dir: &Path, config: &ReproduceConfig) -> Result<Self> {
        Self::read(dir, config, "reproduce.calibration", false)
    }

    /// Reads the reproduction in `dir` as a sensitivity variant of `config` on the calibration
    /// block: as [`Self::load`], but its `--set` entries may differ from `config`'s (one
    /// calibrated parameter at another value); the entries it differs in are its label.
    pub fn load_variant(dir: &Path, config: &ReproduceConfig) -> Result<Self> {
        let mut me = Self::read(dir, config, "reproduce.sensitivity", true)?;
        if me.variant.is_empty() {
            return Err(Error::config(
                "reproduce.sensitivity",
                format!(
                    "{} ran this reproduction's own settings: it is the calibration block \
                     itself, not a variant of it",
                    dir.display()
                ),
            ));
        }
        me.variant.sort();
        Ok(me)
    }

    fn read(
        dir: &Path,
        config: &ReproduceConfig,
        field: &'static str,
        variant: bool,
    ) -> Result<Self> {
        let path = dir.join("results.json");
        if !path.exists() {
            return Err(Error::config(
                field,
                format!(
                    "{} holds no finished reproduction (results.json is missing)",
                    dir.display()
                ),
            ));
        }
        let results: Results = serde_json::from_str(&crate::error::read_to_string(&path)?)
            .map_err(|e| Error::invalid(&path, "-", e.to_string()))?;
        let seeds = &results.settings.seeds;
        if blocks::Block::of(seeds) != blocks::Block::Calibration {
            return Err(Error::config(
                field,
                format!(
                    "{} ran seeds {}; expected seeds of the calibration block {}",
                    dir.display(),
                    blocks::describe(seeds),
                    blocks::describe(&blocks::CALIBRATION.collect::<Vec<_>>())
                ),
            ));
        }
        // Fewer experiments are allowed (their claims then read "not measured" beside this
        // run's): the 250,000-episode runs alone cost more than the rest of a reproduction, and
        // no calibration ever used them.
        let theirs = &results.settings.parts;
        if let Some(extra) = theirs.iter().find(|p| !config.parts.contains(p)) {
            return Err(Error::config(
                field,
                format!(
                    "{} ran the experiment {}, which this reproduction does not; a calibration \
                     block may run fewer experiments, never others",
                    dir.display(),
                    extra.name()
                ),
            ));
        }
        let as_mine = ReproduceConfig {
            seeds: config.seeds.clone(),
            parts: config.parts.clone(),
            overrides: if variant {
                config.overrides.clone()
            } else {
                results.settings.overrides.clone()
            },
            ..results.settings.clone()
        };
        if &as_mine != config {
            return Err(Error::config(
                field,
                format!(
                    "{} ran other settings than this reproduction (only the seeds{}, and the \
                     experiments left out, may differ)",
                    dir.display(),
                    if variant {
                        ", the protocol entries set"
                    } else {
                        ""
                    }
                ),
            ));
        }
        if let Some(lost) = config.overrides.iter().find(|o| {
            !results
                .settings
                .overrides
                .iter()
                .any(|theirs| theirs.key == o.key)
        }) {
            return Err(Error::config(
                field,
                format!(
                    "{} does not set {}, which this reproduction sets: a variant sets every entry \
                     this reproduction does, some of them to other values",
                    dir.display(),
                    lost.text()
                ),
            ));
        }
        let extra: Vec<String> = results
            .settings
            .overrides
            .iter()
            .filter(|o| !config.overrides.contains(o))
            .map(protocol::Override::text)
            .collect();
        let mine = config.protocol()?.record;
        if results.protocol.sha256 != mine.sha256 {
            return Err(Error::config(
                field,
                format!(
                    "{} ran the protocol of sha256 {}, this reproduction {}; a calibration block \
                     runs the same protocol file",
                    dir.display(),
                    results.protocol.sha256,
                    mine.sha256
                ),
            ));
        }
        Ok(Self {
            dir: dir.to_owned(),
            results,
            variant: extra,
        })
    }
}

/// A reproduction as a sweep: its settings, every cell of its plan, and how REPORT.md names the
/// command that runs it again.
pub struct Reproduction {
    config: ReproduceConfig,
    protocol: protocol::Protocol,
    plan: plan::Plan,
    command: Option<String>,
    calibration: Option<Calibration>,
    sensitivity: Vec<Calibration>,
    started: std::time::Instant,
}

impl Reproduction {
    /// The reproduction of `config`, planned.
    pub fn new(config: &ReproduceConfig) -> Result<Self> {
        config.validate()?;
        let protocol = config.protocol()?;
        let plan = plan::Planner {
            seeds: config.seeds.clone(),
            scale: protocol.scale(config.quick)?,
            protocol: protocol.clone(),
        }
        .plan(&config.parts)?;
        Ok(Self {
            plan,
            protocol,
            config: config.clone(),
            command: None,
            calibration: None,
            sensitivity: Vec::new(),
            started: std::time::Instant::now(),
        })
    }

    /// With `command` as the way to run it again, the report's first words.
    pub fn with_command(mut self, command: impl Into<String>) -> Self {
        self.command = Some(command.into());
        self
    }

    /// With the calibration block's verdicts beside its own in REPORT.md.
    pub fn with_calibration(mut self, calibration: Calibration) -> Self {
        self.calibration = Some(calibration);
        self
    }

    /// With the verdicts of `variants` (the calibration block run with one calibrated parameter
    /// at another value each, [`Calibration::load_variant`]) in REPORT.md's sensitivity table.
    pub fn with_sensitivity(mut self, variants: Vec<Calibration>) -> Self {
        self.sensitivity = variants;
        self
    }
}

impl Study for Reproduction {
    type Ran = ();
    type Results = Box<Results>;
    const CELLS_FIELD: &'static str = "reproduce.cells";

    fn validate(&self) -> Result<()> {
        self.config.validate()
    }

    fn claim(&self, out: &Path, shards: usize) -> Result<()> {
        claim_dir(out, &self.config, &self.protocol)?;
        super::record(
            out,
            &super::StudyConfig::Reproduce(self.config.clone()),
            shards,
        )
    }

    fn claimed(&self, out: &Path) -> Result<()> {
        if !out.join(DIR_SETTINGS).exists() {
            return Err(Error::config(
                "out",
                format!("{} holds no reproduction ({DIR_SETTINGS})", out.display()),
            ));
        }
        claim_dir(out, &self.config, &self.protocol)
    }

    fn run_owned(&self, out: &Path, options: &SweepOptions<'_>, threads: usize) -> Result<()> {
        cells::run_all(&self.plan, out, options, threads)
    }

    fn missing(&self, out: &Path) -> Result<(Vec<Missing>, usize)> {
        let cells = self.plan.trainings.len() + self.plan.evals.len();
        Ok((cells::missing(&self.plan, out)?, cells))
    }

    fn write_results(&self, out: &Path) -> Result<Box<Results>> {
        let mut results = results::collect(&self.config, &self.protocol, &self.plan, out)?;
        results.claims = claims::all(&results, &claims::Bars::of(&self.protocol)?);
        results::save(&results, out)?;
        report::write(
            &results,
            &self.protocol,
            &self.plan,
            out,
            self.started.elapsed().as_secs_f64(),
            self.command.as_deref(),
            report::Beside {
                calibration: self.calibration.as_ref(),
                sensitivity: &self.sensitivity,
            },
        )?;
        Ok(Box::new(results))
    }
}

/// Runs the cells of `config` that `options.shard` owns into `out`; finished cells are skipped
/// and interrupted ones resumed, so the same call continues a reproduction. When every cell of
/// the plan is finished (always, unsharded) it writes `results.json`, `REPORT.md` and the
/// figures, from the cells on disk alone: the results do not depend on how many shards ran them.
pub fn reproduce(
    config: &ReproduceConfig,
    out: &Path,
    options: &SweepOptions<'_>,
) -> Result<Outcome<Box<Results>>> {
    Ok(sweep::run(&Reproduction::new(config)?, out, options)?.outcome)
}

/// Writes the results of a reproduction whose cells are all in `out` (by any number of shards),
/// or fails listing the missing ones with the shards of `shards` that own them.
pub fn merge(config: &ReproduceConfig, out: &Path, shards: usize) -> Result<Box<Results>> {
    sweep::merge(&Reproduction::new(config)?, out, shards)
}

const DIR_SETTINGS: &str = "reproduce.json";
