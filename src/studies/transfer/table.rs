//! A transfer study's tables: `transfer.csv` (one row per cell) and `summary.json` (one group per
//! representation and setting, pooled over policies and noise seeds, with intervals).

use super::{Cell, TransferConfig, label, stem, training_dynamics};
use crate::env::Outcome;
use crate::error::{Result, write_atomic};
use crate::repr::ReprKind;
use crate::run::policy_file::PolicyFile;
use crate::sim::BackendKind;
use crate::stats::{MeanCi, Rate, mean_ci, wilson};
use crate::sweep::cells::EvalRecord;
use serde::{Deserialize, Serialize};
use std::fmt::Write as _;
use std::path::Path;

/// What a group of cells shares: everything but the policy's seed and the noise seed.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Setting {
    /// Representation.
    pub repr: ReprKind,
    /// The dynamics the policies were trained under.
    pub trained_under: String,
    /// World.
    pub world: String,
    /// Backend.
    pub backend: BackendKind,
    /// Robot.
    pub robot: String,
    /// Test profile.
    pub profile: String,
    /// The swept fields' values.
    pub values: Vec<f64>,
}

/// One cell's row.
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    /// The group it belongs to.
    pub setting: Setting,
    /// The policy file.
    pub policy: String,
    /// Its training seed.
    pub training_seed: u64,
    /// Noise seed.
    pub noise_seed: u64,
    /// Runs (starts).
    pub runs: u64,
    /// Runs that reached the goal.
    pub successes: u64,
    /// Runs that collided.
    pub collisions: u64,
    /// Runs cut by the action cap.
    pub truncations: u64,
    /// Mean path length per run, metres.
    pub mean_path_m: f64,
    /// Mean basic actions of the runs that reached the goal.
    pub basic_actions_to_goal: Option<f64>,
    /// The same in seconds of simulated time.
    pub time_to_goal_s: Option<f64>,
    /// Share of the world's free cells the cell's runs passed through together.
    pub explored: f64,
}

/// The rows of every cell, in the cells' order.
pub fn rows(
    config: &TransferConfig,
    policies: &[PolicyFile],
    cells: &[Cell],
    records: &[EvalRecord],
) -> Vec<Row> {
    cells
        .iter()
        .zip(records)
        .map(|(c, r)| {
            let p = &policies[c.policy];
            let goal: Vec<f64> = r
                .runs
                .iter()
                .filter(|x| x.outcome == Outcome::Goal)
                .map(|x| x.basic_actions as f64)
                .collect();
            let to_goal = (!goal.is_empty()).then(|| goal.iter().sum::<f64>() / goal.len() as f64);
            Row {
                setting: Setting {
                    repr: p.spec.repr.kind,
                    trained_under: training_dynamics(&config.policies[c.policy]),
                    world: (c.world.as_deref())
                        .map_or_else(|| stem(&p.world), |w| label(&config.worlds, w)),
                    backend: c.backend,
                    robot: (c.robot.as_deref())
                        .map_or_else(|| stem(&p.robot), |r| label(&config.robots, r)),
                    profile: label(&config.profiles, &c.profile),
                    values: c.values.clone(),
                },
                policy: config.policies[c.policy].display().to_string(),
                training_seed: p.seed,
                noise_seed: c.noise_seed,
                runs: r.runs.len() as u64,
                successes: r.count(Outcome::Goal),
                collisions: r.count(Outcome::Collision),
                truncations: r.count(Outcome::Truncated),
                mean_path_m: r.runs.iter().map(|x| x.path_m).sum::<f64>()
                    / r.runs.len().max(1) as f64,
                basic_actions_to_goal: to_goal,
                time_to_goal_s: to_goal.map(|n| n * p.spec.actions.control_period_s),
                explored: r.explored_all,
            }
        })
        .collect()
}

fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_owned()
    }
}

fn opt(x: Option<f64>) -> String {
    x.map_or_else(String::new, |v| format!("{v:.3}"))
}

/// Writes `transfer.csv`: a header, then one row per cell.
pub fn write_csv(path: &Path, config: &TransferConfig, rows: &[Row]) -> Result<()> {
    let mut s = String::from("policy,repr,training_seed,trained_under,world,backend,robot,profile");
    for sw in &config.sweeps {
        let _ = write!(s, ",{}", csv_field(&sw.field));
    }
    s.push_str(",noise_seed,runs,successes,collisions,truncations,mean_path_m,mean_basic_actions_to_goal,mean_time_to_goal_s,explored\n");
    for r in rows {
        let st = &r.setting;
        let _ = write!(
            s,
            "{},{},{},{},{},{},{},{}",
            csv_field(&r.policy),
            st.repr.name(),
            r.training_seed,
            csv_field(&st.trained_under),
            csv_field(&st.world),
            st.backend.name(),
            csv_field(&st.robot),
            csv_field(&st.profile)
        );
        for v in &st.values {
            let _ = write!(s, ",{v}");
        }
        let _ = writeln!(
            s,
            ",{},{},{},{},{},{:.3},{},{},{:.4}",
            r.noise_seed,
            r.runs,
            r.successes,
            r.collisions,
            r.truncations,
            r.mean_path_m,
            opt(r.basic_actions_to_goal),
            opt(r.time_to_goal_s),
            r.explored
        );
    }
    write_atomic(path, s.as_bytes())
}

/// One setting's figures over its policies and noise seeds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Group {
    /// The setting.
    pub setting: Setting,
    /// Policies (training seeds).
    pub policies: usize,
    /// Success over every run, with its 95 % interval.
    pub success: Rate,
    /// Each policy's success rate (over its noise seeds): mean and 95 % interval over policies.
    pub success_over_policies: Option<MeanCi>,
    /// Collisions over every run.
    pub collision: Rate,
    /// Each policy's colliding share (over its cells): mean and 95 % interval over policies.
    #[serde(default)]
    pub collision_over_policies: Option<MeanCi>,
    /// Each policy's mean explored share (over its cells): mean and 95 % interval over policies.
    #[serde(default)]
    pub explored_over_policies: Option<MeanCi>,
    /// Mean path length per run, metres.
    pub mean_path_m: f64,
    /// Mean time to the goal of successful runs, seconds.
    pub mean_time_to_goal_s: Option<f64>,
}

/// `summary.json`: the study's settings and one group per setting, in the cells' order.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    /// The study.
    pub config: TransferConfig,
    /// Groups.
    pub groups: Vec<Group>,
    /// With several test worlds: the groups again with every world pooled (world "all N
    /// worlds"), each policy's figures taken over all its worlds, so that the intervals are
    /// over training seeds.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub over_worlds: Vec<Group>,
}

/// Pools the rows by setting.
pub fn summarize(config: &TransferConfig, rows: &[Row]) -> Summary {
    let worlds = {
        let mut w: Vec<&str> = rows.iter().map(|r| r.setting.world.as_str()).collect();
        w.sort_unstable();
        w.dedup();
        w.len()
    };
    let pooled: Vec<Row> = rows
        .iter()
        .map(|r| {
            let mut r = r.clone();
            r.setting.world = format!("all {worlds} worlds");
            r
        })
        .collect();
    Summary {
        config: config.clone(),
        groups: groups(rows),
        over_worlds: if worlds > 1 {
            groups(&pooled)
        } else {
            Vec::new()
        },
    }
}

/// One group per setting of `rows`, in their order.
fn groups(rows: &[Row]) -> Vec<Group> {
    let mut settings: Vec<&Setting> = Vec::new();
    for r in rows {
        if !settings.contains(&&r.setting) {
            settings.push(&r.setting);
        }
    }
    settings
        .into_iter()
        .map(|st| {
            let of: Vec<&Row> = rows.iter().filter(|r| &r.setting == st).collect();
            let mut policies: Vec<&str> = of.iter().map(|r| r.policy.as_str()).collect();
            policies.sort_unstable();
            policies.dedup();
            // Each policy's share of its runs (or mean over its cells), for intervals over
            // policies: a policy's runs are not independent of each other.
            let per_policy = |f: &dyn Fn(&[&Row]) -> f64| -> Option<MeanCi> {
                let v: Vec<f64> = (policies.iter())
                    .map(|p| {
                        let mine: Vec<&Row> =
                            of.iter().copied().filter(|r| r.policy == *p).collect();
                        f(&mine)
                    })
                    .collect();
                mean_ci(&v)
            };
            let share = |count: fn(&Row) -> u64| {
                move |mine: &[&Row]| {
                    let (k, n) = (mine.iter()).fold((0, 0), |(k, n), r| (k + count(r), n + r.runs));
                    k as f64 / n.max(1) as f64
                }
            };
            let sum = |f: fn(&Row) -> u64| of.iter().map(|r| f(r)).sum::<u64>();
            let runs = sum(|r| r.runs);
            let times: Vec<f64> = of.iter().filter_map(|r| r.time_to_goal_s).collect();
            Group {
                setting: st.clone(),
                policies: policies.len(),
                success: wilson(sum(|r| r.successes), runs),
                success_over_policies: per_policy(&share(|r| r.successes)),
                collision: wilson(sum(|r| r.collisions), runs),
                collision_over_policies: per_policy(&share(|r| r.collisions)),
                explored_over_policies: per_policy(&|mine: &[&Row]| {
                    mine.iter().map(|r| r.explored).sum::<f64>() / mine.len().max(1) as f64
                }),
                mean_path_m: of.iter().map(|r| r.mean_path_m).sum::<f64>() / of.len().max(1) as f64,
                mean_time_to_goal_s: (!times.is_empty())
                    .then(|| times.iter().sum::<f64>() / times.len() as f64),
            }
        })
        .collect()
}

/// Writes `summary.json`.
pub fn save_summary(path: &Path, s: &Summary) -> Result<()> {
    crate::error::write_json(path, s)
}
