//! The cells of a reproduction: every training run and every evaluation, each a pure function of
//! the reproduction's settings, in one canonical order. A cell owns one directory (training) or
//! one file (evaluation) named from its settings, so a finished cell is found and skipped.

pub use super::protocol::{LONG, Protocol, TABLE2_WORLDS, VARIANTS, Variant};
use super::{Part, Scale};
use crate::error::Result;
use crate::repr::ReprKind;
use crate::run::config::TrainConfig;
use crate::sweep::measures::MeasureSettings;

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
    /// The settings its runs' trajectories are measured with (the protocol's).
    pub measures: MeasureSettings,
}

/// Every cell of a reproduction, in canonical order.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Plan {
    /// Training runs.
    pub trainings: Vec<Training>,
    /// Evaluations (each of a training run in `trainings`).
    pub evals: Vec<EvalCell>,
    /// The settings every evaluation's trajectories are measured with.
    pub measures: MeasureSettings,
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

/// The ablation's representations in `corridors` (each pair tabular, generalising).
pub const ABLATION: [ReprKind; 4] = [
    ReprKind::NearRlpr,
    ReprKind::ColorRlpr,
    ReprKind::NearGrlpr,
    ReprKind::ColorGrlpr,
];

/// Builds plans: the settings every cell is a function of.
pub struct Planner {
    /// Training seeds, as their numbers (the sweep, the ablation and the long runs take the first
    /// [`Scale::sweep_seeds`], [`Scale::ablation_seeds`], [`Scale::long_seeds`]).
    pub seeds: Vec<u64>,
    /// Episode counts and evaluation sizes (the protocol's, or its `quick.` ones).
    pub scale: Scale,
    /// Every other value of every run.
    pub protocol: Protocol,
}

impl Planner {
    /// A run of `kind` with `seed` whose fields come from the protocol's entries under `scopes`
    /// (in order of precedence: `office`, `transfer`, `corridors`, `corridors-early` before
    /// `corridors`, a variant or `long` before `office`); the first experiment among them gives
    /// the episodes.
    fn training(
        &self,
        key: String,
        scopes: &[&str],
        kind: ReprKind,
        seed: u64,
    ) -> Result<Training> {
        let world = self.protocol.text(scopes, "world")?;
        let sc = &self.scale;
        let episodes = scopes
            .iter()
            .find_map(|s| match *s {
                "office" => Some(sc.office_episodes),
                "transfer" => Some(sc.transfer_episodes),
                "corridors-early" => Some(sc.early_episodes),
                "corridors" => Some(sc.corridors_episodes),
                "long" => Some(sc.long_episodes),
                _ => None,
            })
            .unwrap_or(sc.corridors_episodes);
        let mut config = TrainConfig::paper(&world, kind)?;
        self.protocol.apply(&mut config, scopes)?;
        config.episodes = episodes;
        config.test_every = sc.test_every.min(episodes);
        config.seed = seed;
        Ok(Training { key, config })
    }

    fn table1(&self, kind: ReprKind, seed: u64) -> Result<Training> {
        let key = format!("table1/{}/seed-{seed}", kind.name());
        self.training(key, &["office"], kind, seed)
    }

    fn corridors(&self, kind: ReprKind, seed: u64) -> Result<Training> {
        let key = format!("corridors/{}/seed-{seed}", kind.name());
        self.training(key, &["corridors"], kind, seed)
    }

    fn corridors_early(&self, seed: u64) -> Result<Training> {
        let kind = ReprKind::ColorGrlpr;
        let key = format!("corridors-early/{}/seed-{seed}", kind.name());
        self.training(key, &["corridors-early", "corridors"], kind, seed)
    }

    /// Whether the figures of training seed `seed` are drawn: the first two seeds'.
    fn drawn(&self, seed: u64) -> bool {
        self.seeds.iter().take(2).any(|s| *s == seed)
    }

    /// The landmark-free, goal-free runs of Fig. 8/9 of a policy in `world`; with `draw`, those
    /// of the first noise seed of the first two training seeds are drawn.
    fn wander(&self, run: &Training, which: Which, world: &str, draw: bool, plan: &mut Plan) {
        let measures = plan.measures;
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
                draw: draw && noise == 0 && self.drawn(run.config.seed),
                measures,
            });
        }
    }

    /// Table 2's angle family: the world of each of `table2.angles_deg`, and that of the judging
    /// angle `verdict.table2_angle_deg`, which must be one of them.
    pub fn angle_family(&self) -> Result<(Vec<String>, String)> {
        let angles = self.protocol.numbers(&[], "table2.angles_deg")?;
        let mut names = Vec::with_capacity(angles.len());
        for a in &angles {
            let a = crate::world::angles::checked(*a, "table2.angles_deg", "table2.angles_deg")?;
            let name = crate::world::angles::name(a);
            if names.contains(&name) {
                return Err(crate::error::Error::config(
                    "table2.angles_deg",
                    format!("{a} degrees is given twice; expected each angle once"),
                ));
            }
            names.push(name);
        }
        let judged = self.protocol.number(&[], "verdict.table2_angle_deg")?;
        if !angles.contains(&judged) {
            return Err(crate::error::Error::config(
                "verdict.table2_angle_deg",
                format!(
                    "{judged} degrees is not one of table2.angles_deg ({}); expected the judging \
                     angle to be an angle of the family",
                    angles
                        .iter()
                        .map(f64::to_string)
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            ));
        }
        Ok((names, crate::world::angles::name(judged)))
    }

    /// The first `n` of the block's seeds.
    fn first(&self, n: u64) -> impl Iterator<Item = u64> + Clone + '_ {
        let n = usize::try_from(n).unwrap_or(usize::MAX);
        self.seeds.iter().copied().take(n)
    }

    /// Every cell of `parts`, in canonical order: parts in their order, then representation,
    /// then seed; a training run that several parts need appears once, where first needed.
    pub fn plan(&self, parts: &[Part]) -> Result<Plan> {
        let mut plan = Plan {
            measures: self.protocol.measures()?,
            ..Plan::default()
        };
        let seeds = self.seeds.iter().copied();
        let sweep_seeds = self.first(self.scale.sweep_seeds);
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
                            let key = format!("baselines/{}/seed-{s}", v.name);
                            let variant = format!("variant.{}", v.name);
                            plan.add(self.training(key, &[&variant, "office"], v.kind, s)?);
                        }
                    }
                }
                Part::Table2 => {
                    let (family, judged) = self.angle_family()?;
                    // Drawn: the modified worlds' and the judging angle's, not the whole family.
                    let drawn = |w: &str| TABLE2_WORLDS[1..].contains(&w) || w == judged;
                    let worlds: Vec<String> = TABLE2_WORLDS
                        .iter()
                        .map(|w| (*w).to_owned())
                        .chain(family)
                        .collect();
                    for kind in TABLE2 {
                        for s in seeds.clone() {
                            let key = format!("table2/{}/seed-{s}", kind.name());
                            let run = self.training(key, &["transfer"], kind, s)?;
                            for which in [Which::Best, Which::Last] {
                                for world in &worlds {
                                    for noise in 0..self.scale.table2_noise_seeds {
                                        plan.evals.push(EvalCell {
                                            key: format!(
                                                "{}/{world}-{}-noise{noise}",
                                                run.key,
                                                which_name(which)
                                            ),
                                            run: run.key.clone(),
                                            which,
                                            world: world.clone(),
                                            landmarks: true,
                                            goal: true,
                                            max_basic_actions: None,
                                            noise_seed: noise,
                                            draw: noise == 0
                                                && self.seeds.first() == Some(&s)
                                                && which == Which::Best
                                                && drawn(world),
                                            measures: plan.measures,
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
                    let worlds = self.protocol.texts(&[], "ablation.worlds")?;
                    for kind in ABLATION {
                        for s in self.first(self.scale.ablation_seeds) {
                            let run = self.corridors(kind, s)?;
                            for (i, world) in worlds.iter().enumerate() {
                                self.wander(&run, Which::Best, world, i == 0, &mut plan);
                            }
                            plan.add(run);
                        }
                    }
                }
                Part::Long => {
                    for kind in LONG {
                        for s in self.first(self.scale.long_seeds) {
                            let key = format!("long/{}/seed-{s}", kind.name());
                            plan.add(self.training(key, &["long", "office"], kind, s)?);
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
