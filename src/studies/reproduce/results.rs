//! `results.json`: every figure of a reproduction, computed from the cells on disk alone (run
//! directories and evaluation records), in the plan's canonical order, without wall-clock times,
//! so that the same cells always give the same file.

use super::learning::{ActionsSlope, PairCount, Sustained, actions_slope};
use super::paths::{Paths, paths};
use super::plan::{
    ABLATION, EvalCell, Plan, TABLE1, TABLE2, TABLE2_WORLDS, Training, VARIANTS, Which,
};
pub use super::pooled::{Pooled, evals_of, pool, records, seed_shares};
use super::{Part, ReproduceConfig, Scale};
use crate::error::{Error, Result};
use crate::repr::ReprKind;
use crate::run::curve::read_rows;
use crate::stats::{MeanCi, Verdict, mean_ci};
use crate::sweep::cells::finished;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The paper's Table 1: training and test collisions summed over its two seeds.
pub fn paper_table1(kind: ReprKind) -> Option<(u64, u64)> {
    match kind {
        ReprKind::Coordinates => Some((9_635, 2_095)),
        ReprKind::ColorDistance => Some((10_586, 1_800)),
        ReprKind::ColorOnly => Some((21_388, 2_385)),
        ReprKind::ColorRlpr => Some((8_513, 1_095)),
        ReprKind::ColorGrlpr => Some((3_986, 424)),
        _ => None,
    }
}

/// The paper's Table 2, success in % with other dimensions and other angles.
pub fn paper_table2(kind: ReprKind) -> Option<(f64, f64)> {
    match kind {
        ReprKind::ColorRlpr => Some((94.0, 88.0)),
        ReprKind::ColorGrlpr => Some((100.0, 98.0)),
        _ => None,
    }
}

/// One training run's figures.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunFigures {
    /// Its key.
    pub key: String,
    /// Seed.
    pub seed: u64,
    /// Episode of the first test with every start successful.
    pub first_full_success: Option<u64>,
    /// Episode since which every test was fully successful.
    pub full_success_since: Option<u64>,
    /// Successes in the last test.
    pub final_successes: usize,
    /// Starts of a test.
    pub test_starts: usize,
    /// Share of the tests after the first full one that were full.
    pub full_share_after_first: Option<f64>,
    /// Training collisions.
    pub train_collisions: u64,
    /// Collisions over all tests.
    pub test_collisions: u64,
    /// Mean absolute change of successes between consecutive tests after episode 2,000 (Fig. 5's
    /// "unstable"); `None` without two tests after it.
    pub instability: Option<f64>,
    /// Mean successes of the last 10 tests.
    pub plateau: f64,
    /// Mean successes of the tests up to episode 2,000 (Fig. 6's "in the beginning": the area
    /// under the test curve over the first 2,000 episodes, per test).
    pub early_auc: f64,
    /// Episode of the first test of the first sustained success ([`Sustained`]).
    #[serde(default)]
    pub sustained_since: Option<u64>,
    /// The slope of mean basic actions at fully successful tests against ln(episode).
    #[serde(default)]
    pub actions_slope: Option<ActionsSlope>,
}

/// Episodes after which a run's tests count for its instability, and up to which for its early
/// area (the pre-registration's 2,000).
const EARLY_EPISODES: u64 = 2_000;

/// Tests at the end of a run whose mean is its plateau (the pre-registration's 10).
const PLATEAU_TESTS: usize = 10;

fn run_figures(out: &Path, t: &Training, sustained: Sustained) -> Result<RunFigures> {
    let dir = t.dir(out);
    let s = finished(&dir, &t.config)?.ok_or_else(|| {
        Error::config(
            "reproduce.runs",
            format!("{} is not finished", dir.display()),
        )
    })?;
    let rows = read_rows(&dir.join(crate::run::curve::CURVE_FILE))?;
    let full_share_after_first = s.first_full_success.map(|first| {
        let after: Vec<_> = rows.iter().filter(|r| r.episode >= first).collect();
        let full = after
            .iter()
            .filter(|r| r.test_successes == r.test_starts)
            .count();
        full as f64 / after.len().max(1) as f64
    });
    let successes = |rows: &[&crate::run::curve::CurveRow]| {
        rows.iter()
            .map(|r| r.test_successes as f64)
            .collect::<Vec<_>>()
    };
    let late: Vec<_> = rows.iter().filter(|r| r.episode > EARLY_EPISODES).collect();
    let late = successes(&late);
    let instability = (late.len() >= 2).then(|| {
        late.windows(2).map(|w| (w[1] - w[0]).abs()).sum::<f64>() / (late.len() - 1) as f64
    });
    let mean = |xs: &[f64]| xs.iter().sum::<f64>() / xs.len().max(1) as f64;
    let all: Vec<_> = rows.iter().collect();
    let all = successes(&all);
    let plateau = mean(&all[all.len().saturating_sub(PLATEAU_TESTS)..]);
    let early: Vec<_> = rows
        .iter()
        .filter(|r| r.episode <= EARLY_EPISODES)
        .collect();
    Ok(RunFigures {
        instability,
        plateau,
        early_auc: mean(&successes(&early)),
        sustained_since: sustained.since(&rows),
        actions_slope: Some(actions_slope(&rows)),
        key: t.key.clone(),
        seed: t.config.seed,
        first_full_success: s.first_full_success,
        full_success_since: s.full_success_since,
        final_successes: s.final_test_successes,
        test_starts: s.test_starts,
        full_share_after_first,
        train_collisions: s.train_collisions,
        test_collisions: s.test_collisions,
    })
}

/// A set of runs of one set-up (a representation or a sweep variant) over seeds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunSet {
    /// The set-up's name.
    pub name: String,
    /// The representation.
    pub repr: ReprKind,
    /// Each seed's figures.
    pub runs: Vec<RunFigures>,
    /// Training collisions per seed.
    pub train_collisions: Option<MeanCi>,
    /// Test collisions per seed.
    pub test_collisions: Option<MeanCi>,
    /// Final successes per seed.
    pub final_successes: Option<MeanCi>,
    /// Training and test collisions of the first two seeds summed, as the paper's Table 1 counts
    /// (it ran two).
    pub first_two: Option<TwoSeeds>,
    /// The paper's Table 1 figures.
    pub paper: Option<(u64, u64)>,
}

/// Two seeds' collisions summed, as the paper's Table 1 gives them.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TwoSeeds {
    /// The seeds.
    pub seeds: [u64; 2],
    /// Training collisions of both.
    pub train_collisions: u64,
    /// Test collisions of both.
    pub test_collisions: u64,
}

fn run_set(
    out: &Path,
    name: &str,
    repr: ReprKind,
    runs: &[&Training],
    sustained: Sustained,
) -> Result<RunSet> {
    let runs: Vec<RunFigures> = runs
        .iter()
        .map(|t| run_figures(out, t, sustained))
        .collect::<Result<_>>()?;
    let f = |g: fn(&RunFigures) -> f64| mean_ci(&runs.iter().map(g).collect::<Vec<_>>());
    let first_two = match runs.as_slice() {
        [a, b, ..] => Some(TwoSeeds {
            seeds: [a.seed, b.seed],
            train_collisions: a.train_collisions + b.train_collisions,
            test_collisions: a.test_collisions + b.test_collisions,
        }),
        _ => None,
    };
    Ok(RunSet {
        name: name.to_owned(),
        repr,
        train_collisions: f(|r| r.train_collisions as f64),
        test_collisions: f(|r| r.test_collisions as f64),
        final_successes: f(|r| r.final_successes as f64),
        first_two,
        paper: if name == repr.name() {
            paper_table1(repr)
        } else {
            None
        },
        runs,
    })
}

/// The runs of `plan` whose keys start with `prefix`, in plan order.
fn runs_under<'a>(plan: &'a Plan, prefix: &str) -> Vec<&'a Training> {
    plan.trainings
        .iter()
        .filter(|t| t.key.starts_with(prefix))
        .collect()
}

/// Table 2: one row per representation and policy.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Table2Row {
    /// Representation.
    pub repr: ReprKind,
    /// The best test's policy or the last one's.
    pub which: Which,
    /// One entry per world of [`TABLE2_WORLDS`].
    pub worlds: Vec<(String, Pooled)>,
    /// The paper's (dimensions, angles) in %.
    pub paper: Option<(f64, f64)>,
}

/// Fig. 8 or 9: goal-free, landmark-free runs of the corridor policies.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Wander {
    /// The world the runs are in.
    pub world: String,
    /// After the full training, the best test's policy (the paper's protocol).
    pub trained: Pooled,
    /// After the full training, the last test's policy.
    pub last: Pooled,
    /// After the early episodes, the last test's policy.
    pub early: Pooled,
    /// Training seeds.
    pub seeds: Vec<u64>,
    /// Noise seeds per training seed.
    pub noise_seeds: u64,
    /// Whether every (training seed, noise seed) has at most one colliding start (the issue's
    /// bar for "collision-free"; the paper shows 0 of 20).
    pub at_most_one_per_cell: bool,
    /// The trajectory measures per training seed, the best test's policy.
    pub paths: Paths,
    /// The same of the last test's policy.
    pub paths_last: Paths,
}

/// The ablation in `corridors`: the goal task and the landmark-free runs per representation.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AblationRow {
    /// Representation.
    pub repr: ReprKind,
    /// Its training runs in `corridors`.
    pub training: RunSet,
    /// Their episodes.
    pub training_episodes: u64,
    /// Its landmark-free, goal-free runs.
    pub landmarks_off: Pooled,
    /// Their trajectory measures per training seed, in each of the ablation's worlds.
    pub landmark_free: Vec<Paths>,
}

/// A tabular policy's value table at the end of its training run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ValueTable {
    /// The run's key.
    pub key: String,
    /// Its seed.
    pub seed: u64,
    /// Training episodes done when the policy was saved.
    pub episodes: u64,
    /// What it holds.
    pub pairs: PairCount,
}

/// The value tables of the tabular runs under `prefix`, from each run's last policy.
fn value_tables(out: &Path, plan: &Plan, prefix: &str) -> Result<Vec<ValueTable>> {
    runs_under(plan, prefix)
        .into_iter()
        .map(|t| {
            let path = t.dir(out).join(crate::run::config::POLICY_FILE);
            let policy = crate::run::policy_file::PolicyFile::load(&path)?;
            let pairs = PairCount::of(&policy.value).ok_or_else(|| {
                Error::invalid(
                    &path,
                    "value",
                    "a tile-coded value function; expected a table of states",
                )
            })?;
            Ok(ValueTable {
                key: t.key.clone(),
                seed: t.config.seed,
                episodes: policy.counters.episodes,
                pairs,
            })
        })
        .collect()
}

/// One claim of the paper as measured.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Claim {
    /// Stable name, the same in every reproduction (`table1.grlpr-below-rlpr-training`).
    pub id: String,
    /// The claim, its measure and its interval, as REPORT.md states it.
    pub text: String,
    /// Holds, fails or inconclusive.
    pub verdict: Verdict,
}

/// Everything a reproduction measured.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Results {
    /// The settings.
    pub settings: ReproduceConfig,
    /// Which pre-registered block its seeds are.
    pub block: super::blocks::Block,
    /// The protocol it ran: its name, SHA-256 and overrides.
    pub protocol: super::protocol::Record,
    /// Episode counts and evaluation sizes.
    pub scale: Scale,
    /// Table 1, one set per representation.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub table1: Option<Vec<RunSet>>,
    /// The baselines' sweep, Table 1's set-ups first (the sweep's seeds only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub baselines: Option<Vec<RunSet>>,
    /// Table 2.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub table2: Option<Vec<Table2Row>>,
    /// Table 2 over the angle family, the curve the Table 2 claims are judged on.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub table2_angles: Option<super::curve::AngleCurve>,
    /// Fig. 8.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub fig8: Option<Wander>,
    /// Fig. 9.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub fig9: Option<Wander>,
    /// The ablation.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub ablation: Option<Vec<AblationRow>>,
    /// The value tables of Table 1's color-RLPR runs after their episodes (Sec. 4.2's
    /// state-action pairs), in seed order.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub value_tables: Option<Vec<ValueTable>>,
    /// Sec. 5.1's long runs, one set per representation.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub long: Option<Vec<RunSet>>,
    /// Every claim of the parts run, decided from the figures above, in report order.
    #[serde(default)]
    pub claims: Vec<Claim>,
}

fn wander(
    out: &Path,
    plan: &Plan,
    config: &ReproduceConfig,
    sc: &Scale,
    world: &str,
) -> Result<Wander> {
    let best_cells = evals_of(plan, "corridors/color-grlpr/", Which::Best, world, false);
    let last_cells = evals_of(plan, "corridors/color-grlpr/", Which::Last, world, false);
    let trained = records(out, &best_cells)?;
    let last = records(out, &last_cells)?;
    let early = records(
        out,
        &evals_of(plan, "corridors-early/", Which::Last, world, false),
    )?;
    let pooled = pool(&trained);
    Ok(Wander {
        world: world.to_owned(),
        at_most_one_per_cell: pooled.collisions_per_cell.iter().all(|c| *c <= 1),
        trained: pooled,
        last: pool(&last),
        early: pool(&early),
        seeds: config.seeds.clone(),
        noise_seeds: sc.wander_noise_seeds,
        paths: paths(out, plan, world, &best_cells)?,
        paths_last: paths(out, plan, world, &last_cells)?,
    })
}

/// Computes the results of `config`'s plan under `protocol` from the cells in `out`.
pub fn collect(
    config: &ReproduceConfig,
    protocol: &super::protocol::Protocol,
    plan: &Plan,
    out: &Path,
) -> Result<Results> {
    let has = |p: Part| config.parts.contains(&p);
    let sc = protocol.scale(config.quick)?;
    let mut r = Results {
        settings: config.clone(),
        protocol: protocol.record.clone(),
        block: config.block(),
        scale: sc,
        table1: None,
        baselines: None,
        table2: None,
        table2_angles: None,
        fig8: None,
        fig9: None,
        ablation: None,
        value_tables: None,
        long: None,
        claims: Vec::new(),
    };
    let sustained = Sustained::of(protocol)?;
    if has(Part::Table1) {
        r.table1 = Some(
            TABLE1
                .iter()
                .map(|k| {
                    run_set(
                        out,
                        k.name(),
                        *k,
                        &runs_under(plan, &format!("table1/{}/", k.name())),
                        sustained,
                    )
                })
                .collect::<Result<_>>()?,
        );
        r.value_tables = Some(value_tables(
            out,
            plan,
            &format!("table1/{}/", ReprKind::ColorRlpr.name()),
        )?);
    }
    if has(Part::Baselines) {
        let sweep = config.first_seeds(sc.sweep_seeds);
        let mut sets = Vec::new();
        for k in [
            ReprKind::Coordinates,
            ReprKind::ColorDistance,
            ReprKind::ColorRlpr,
        ] {
            let runs: Vec<_> = runs_under(plan, &format!("table1/{}/", k.name()))
                .into_iter()
                .filter(|t| sweep.contains(&t.config.seed))
                .collect();
            sets.push(run_set(out, k.name(), k, &runs, sustained)?);
        }
        for v in VARIANTS {
            sets.push(run_set(
                out,
                v.name,
                v.kind,
                &runs_under(plan, &format!("baselines/{}/", v.name)),
                sustained,
            )?);
        }
        r.baselines = Some(sets);
    }
    if has(Part::Table2) {
        let mut rows = Vec::new();
        for k in TABLE2 {
            for which in [Which::Best, Which::Last] {
                let prefix = format!("table2/{}/", k.name());
                let worlds = TABLE2_WORLDS
                    .iter()
                    .map(|w| {
                        Ok((
                            (*w).to_owned(),
                            pool(&records(out, &evals_of(plan, &prefix, which, w, true))?),
                        ))
                    })
                    .collect::<Result<_>>()?;
                rows.push(Table2Row {
                    repr: k,
                    which,
                    worlds,
                    paper: paper_table2(k),
                });
            }
        }
        r.table2 = Some(rows);
        r.table2_angles = Some(super::curve::collect(
            out,
            plan,
            protocol,
            sc.table2_noise_seeds,
        )?);
    }
    if has(Part::Fig8) {
        r.fig8 = Some(wander(out, plan, config, &sc, "corridors")?);
    }
    if has(Part::Fig9) {
        r.fig9 = Some(wander(out, plan, config, &sc, "unknown")?);
    }
    if has(Part::Ablation) {
        let sweep = config.first_seeds(sc.ablation_seeds);
        let worlds = protocol.texts(&[], "ablation.worlds")?;
        let mut rows = Vec::new();
        for k in ABLATION {
            let prefix = format!("corridors/{}/", k.name());
            let runs: Vec<_> = runs_under(plan, &prefix)
                .into_iter()
                .filter(|t| sweep.contains(&t.config.seed))
                .collect();
            let cells = |world: &str| -> Vec<&EvalCell> {
                evals_of(plan, &prefix, Which::Best, world, false)
                    .into_iter()
                    .filter(|e| {
                        plan.training(&e.run)
                            .is_some_and(|t| sweep.contains(&t.config.seed))
                    })
                    .collect()
            };
            let landmark_free = worlds
                .iter()
                .map(|w| paths(out, plan, w, &cells(w)))
                .collect::<Result<_>>()?;
            rows.push(AblationRow {
                repr: k,
                training: run_set(out, k.name(), k, &runs, sustained)?,
                training_episodes: sc.corridors_episodes,
                landmarks_off: pool(&records(out, &cells("corridors"))?),
                landmark_free,
            });
        }
        r.ablation = Some(rows);
    }
    if has(Part::Long) {
        r.long = Some(
            super::plan::LONG
                .iter()
                .map(|k| {
                    let runs = runs_under(plan, &format!("long/{}/", k.name()));
                    run_set(out, k.name(), *k, &runs, sustained)
                })
                .collect::<Result<_>>()?,
        );
    }
    Ok(r)
}

/// Writes `out/results.json`.
pub fn save(r: &Results, out: &Path) -> Result<()> {
    let path = out.join("results.json");
    crate::error::write_json(&path, r)
}
