//! The cells of a reproduction: every training run and every evaluation, each a pure function of
//! the reproduction's settings, in one canonical order. A cell owns one directory (training) or
//! one file (evaluation) named from its settings, so a finished cell is found and skipped.

use super::{Part, Scale};
use crate::error::Result;
use crate::repr::ReprKind;
use crate::run::config::TrainConfig;
use crate::sim::BackendKind;

/// One training run.
#[derive(Debug, Clone, PartialEq)]
pub struct Training {
    /// Its name, also its directory under `runs/`: `table1/color-rlpr/seed-3`.
    pub key: String,
    /// Its configuration.
    pub config: TrainConfig,
}

impl Training {
    /// Its run directory in the reproduction's directory `out`.
    pub fn dir(&self, out: &std::path::Path) -> std::path::PathBuf {
        out.join("runs").join(&self.key)
    }
}

/// Which of a run's policies an evaluation uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Which {
    /// `best-policy.qnav`: the best test's, as the paper evaluated (Sec. 5.2).
    Best,
    /// `policy.qnav`: the last test's.
    Last,
}

impl Which {
    /// The policy file's name in a run directory.
    pub fn file(self) -> &'static str {
        match self {
            Which::Best => crate::run::config::BEST_POLICY,
            Which::Last => crate::run::config::POLICY_FILE,
        }
    }
}

/// One evaluation: greedy runs from every start of a world with one noise seed.
#[derive(Debug, Clone, PartialEq)]
pub struct EvalCell {
    /// Its name, also its file under `evals/`: `fig8/seed-0/corridors-off-nogoal-best-noise1`.
    pub key: String,
    /// The training run whose policy it runs.
    pub run: String,
    /// Which policy.
    pub which: Which,
    /// World (a bundled name).
    pub world: String,
    /// Landmarks seen.
    pub landmarks: bool,
    /// The goal ends a run.
    pub goal: bool,
    /// Basic actions per run at most (default: the policy's).
    pub max_basic_actions: Option<usize>,
    /// Noise seed.
    pub noise_seed: u64,
    /// Whether its trajectories are drawn for the report.
    pub draw: bool,
}

/// Every cell of a reproduction, in canonical order.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Plan {
    /// Training runs.
    pub trainings: Vec<Training>,
    /// Evaluations (each of a training run in `trainings`).
    pub evals: Vec<EvalCell>,
}

/// Table 1's representations, in the paper's order.
pub const TABLE1: [ReprKind; 5] = [
    ReprKind::Coordinates,
    ReprKind::ColorDistance,
    ReprKind::ColorOnly,
    ReprKind::ColorRlpr,
    ReprKind::ColorGrlpr,
];

/// Table 2's representations.
pub const TABLE2: [ReprKind; 2] = [ReprKind::ColorRlpr, ReprKind::ColorGrlpr];

/// Table 2's worlds: the training world, then the modified ones.
pub const TABLE2_WORLDS: [&str; 4] = [
    "office-transfer",
    "office-transfer-squeezed",
    "office-transfer-skewed-mild",
    "office-transfer-skewed",
];

/// The ablation's representations in `corridors` (each pair tabular, generalising).
pub const ABLATION: [ReprKind; 4] = [
    ReprKind::NearRlpr,
    ReprKind::ColorRlpr,
    ReprKind::NearGrlpr,
    ReprKind::ColorGrlpr,
];

/// A variant of a metric baseline's set-up in the parameter sweep.
#[derive(Debug, Clone, Copy)]
pub struct Variant {
    /// Its name in keys and tables.
    pub name: &'static str,
    /// The representation.
    pub kind: ReprKind,
    /// What it changes from [`TrainConfig::paper`].
    pub apply: fn(&mut TrainConfig),
}

/// Value-table capacity of the sweep's variants that outgrow the default 4M tiles (memory grows
/// with the tiles trained, not with this).
const WIDE_TABLE: usize = 1 << 25;

/// The sweep of the metric baselines (the paper reports their best over a sweep it does not
/// give), beside Table 1's set-up, and three set-ups trained from random start poses.
pub const VARIANTS: [Variant; 9] = [
    Variant {
        name: "coordinates-tile-0.25m",
        kind: ReprKind::Coordinates,
        apply: |c| c.spec.repr.coordinates.tile_m = 0.25,
    },
    Variant {
        name: "coordinates-tile-1m",
        kind: ReprKind::Coordinates,
        apply: |c| c.spec.repr.coordinates.tile_m = 1.0,
    },
    Variant {
        name: "coordinates-16-tilings",
        kind: ReprKind::Coordinates,
        apply: |c| c.spec.repr.coordinates.tilings = 16,
    },
    Variant {
        name: "color-distance-tile-0.25m",
        kind: ReprKind::ColorDistance,
        // With 20-degree turns seed 1 filled the default 4M tiles at episode 14,897.
        apply: |c| {
            c.spec.repr.distance.tile_m = 0.25;
            c.spec.repr.table_size = WIDE_TABLE;
        },
    },
    Variant {
        name: "color-distance-tile-1m",
        kind: ReprKind::ColorDistance,
        apply: |c| c.spec.repr.distance.tile_m = 1.0,
    },
    Variant {
        name: "color-distance-18-rays",
        kind: ReprKind::ColorDistance,
        // 18 distances make far more distinct tiles than 7: 4M (the default capacity) filled
        // after about 10,000 episodes.
        apply: |c| {
            c.spec.repr.distance.rays = 18;
            c.spec.repr.table_size = WIDE_TABLE;
        },
    },
    Variant {
        name: "coordinates-random-starts",
        kind: ReprKind::Coordinates,
        apply: |c| c.random_starts = true,
    },
    Variant {
        name: "color-distance-random-starts",
        kind: ReprKind::ColorDistance,
        apply: |c| c.random_starts = true,
    },
    Variant {
        name: "color-rlpr-random-starts",
        kind: ReprKind::ColorRlpr,
        apply: |c| c.random_starts = true,
    },
];

/// Builds plans: the settings every cell is a function of.
pub struct Planner {
    /// Training seeds 0..seeds.
    pub seeds: u64,
    /// Episode counts and evaluation sizes.
    pub scale: Scale,
    /// Backend of every run.
    pub backend: BackendKind,
    /// Where RLPR's segments come from.
    pub segments: crate::repr::SegmentSource,
}

impl Planner {
    fn training(
        &self,
        key: String,
        world: &str,
        kind: ReprKind,
        episodes: u64,
        seed: u64,
    ) -> Result<Training> {
        let mut config = TrainConfig::paper(world, kind)?;
        config.episodes = episodes;
        config.test_every = self.scale.test_every.min(episodes);
        config.seed = seed;
        config.backend = self.backend;
        config.spec.repr.segments = self.segments;
        Ok(Training { key, config })
    }

    fn table1(&self, kind: ReprKind, seed: u64) -> Result<Training> {
        let key = format!("table1/{}/seed-{seed}", kind.name());
        self.training(key, "office", kind, self.scale.office_episodes, seed)
    }

    fn corridors(&self, kind: ReprKind, seed: u64) -> Result<Training> {
        let key = format!("corridors/{}/seed-{seed}", kind.name());
        self.training(key, "corridors", kind, self.scale.transfer_episodes, seed)
    }

    fn corridors_early(&self, seed: u64) -> Result<Training> {
        let kind = ReprKind::ColorGrlpr;
        let key = format!("corridors-early/{}/seed-{seed}", kind.name());
        self.training(key, "corridors", kind, self.scale.early_episodes, seed)
    }

    /// The landmark-free, goal-free runs of Fig. 8/9 of a policy in `world`; with `draw`, those
    /// of the first noise seed of training seeds 0 and 1 are drawn.
    fn wander(&self, run: &Training, which: Which, world: &str, draw: bool, plan: &mut Plan) {
        for noise in 0..self.scale.wander_noise_seeds {
            plan.evals.push(EvalCell {
                key: format!(
                    "{}/{world}-off-nogoal-{}-noise{noise}",
                    run.key,
                    which_name(which)
                ),
                run: run.key.clone(),
                which,
                world: world.to_owned(),
                landmarks: false,
                goal: false,
                max_basic_actions: Some(self.scale.wander_actions),
                noise_seed: noise,
                draw: draw && noise == 0 && run.config.seed < 2,
            });
        }
    }

    /// Every cell of `parts`, in canonical order: parts in their order, then representation,
    /// then seed; a training run that several parts need appears once, where first needed.
    pub fn plan(&self, parts: &[Part]) -> Result<Plan> {
        let mut plan = Plan::default();
        let seeds = 0..self.seeds;
        let sweep_seeds = 0..self.seeds.min(self.scale.sweep_seeds);
        for part in parts {
            match part {
                Part::Table1 => {
                    for kind in TABLE1 {
                        for s in seeds.clone() {
                            plan.add(self.table1(kind, s)?);
                        }
                    }
                }
                Part::Baselines => {
                    for kind in [
                        ReprKind::Coordinates,
                        ReprKind::ColorDistance,
                        ReprKind::ColorRlpr,
                    ] {
                        for s in sweep_seeds.clone() {
                            plan.add(self.table1(kind, s)?);
                        }
                    }
                    for v in VARIANTS {
                        for s in sweep_seeds.clone() {
                            let mut t = self.table1(v.kind, s)?;
                            t.key = format!("baselines/{}/seed-{s}", v.name);
                            (v.apply)(&mut t.config);
                            plan.add(t);
                        }
                    }
                }
                Part::Table2 => {
                    for kind in TABLE2 {
                        for s in seeds.clone() {
                            let key = format!("table2/{}/seed-{s}", kind.name());
                            let run = self.training(
                                key,
                                "office-transfer",
                                kind,
                                self.scale.transfer_episodes,
                                s,
                            )?;
                            for which in [Which::Best, Which::Last] {
                                for world in TABLE2_WORLDS {
                                    for noise in 0..self.scale.table2_noise_seeds {
                                        plan.evals.push(EvalCell {
                                            key: format!(
                                                "{}/{world}-{}-noise{noise}",
                                                run.key,
                                                which_name(which)
                                            ),
                                            run: run.key.clone(),
                                            which,
                                            world: world.to_owned(),
                                            landmarks: true,
                                            goal: true,
                                            max_basic_actions: None,
                                            noise_seed: noise,
                                            draw: noise == 0
                                                && s == 0
                                                && which == Which::Best
                                                && world != TABLE2_WORLDS[0],
                                        });
                                    }
                                }
                            }
                            plan.add(run);
                        }
                    }
                }
                Part::Fig8 | Part::Fig9 => {
                    let world = if *part == Part::Fig8 {
                        "corridors"
                    } else {
                        "unknown"
                    };
                    for s in seeds.clone() {
                        let run = self.corridors(ReprKind::ColorGrlpr, s)?;
                        self.wander(&run, Which::Best, world, true, &mut plan);
                        // The paper's protocol takes the best test's policy, and the best test
                        // can come early in a run: the last policy shows what the rest added.
                        self.wander(&run, Which::Last, world, false, &mut plan);
                        plan.add(run);
                        let early = self.corridors_early(s)?;
                        self.wander(&early, Which::Last, world, true, &mut plan);
                        plan.add(early);
                    }
                }
                Part::Ablation => {
                    for kind in ABLATION {
                        for s in sweep_seeds.clone() {
                            let run = self.corridors(kind, s)?;
                            self.wander(&run, Which::Best, "corridors", true, &mut plan);
                            plan.add(run);
                        }
                    }
                }
            }
        }
        plan.evals.dedup_by(|a, b| a.key == b.key);
        let mut seen = std::collections::BTreeSet::new();
        plan.evals.retain(|e| seen.insert(e.key.clone()));
        Ok(plan)
    }
}

fn which_name(w: Which) -> &'static str {
    match w {
        Which::Best => "best",
        Which::Last => "last",
    }
}

impl Plan {
    /// Adds a training run unless a run of that name is already planned.
    fn add(&mut self, t: Training) {
        if !self.trainings.iter().any(|x| x.key == t.key) {
            self.trainings.push(t);
        }
    }

    /// The training run of `key`.
    pub fn training(&self, key: &str) -> Option<&Training> {
        self.trainings.iter().find(|t| t.key == key)
    }
}
