//! Table 2 as a curve: every Table 2 policy in every world of the angle family
//! ([`crate::world::angles`]), success and colliding shares per training seed with the 95 % t
//! interval over seeds at each junction angle, the pooled Wilson beside them (labelled pooled).

use super::plan::{Plan, TABLE2, Which};
use super::pooled::{Pooled, evals_of, pool, records, seed_shares};
use crate::error::Result;
use crate::repr::ReprKind;
use crate::stats::{Interval, t_interval};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// One world of the family.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FamilyWorld {
    /// Its junction angle, degrees.
    pub angle_deg: f64,
    /// Its name (`office-transfer-angle-75`).
    pub world: String,
    /// Its narrowest corridor ([`crate::world::angles::narrowest_corridor_m`]).
    pub narrowest_corridor_m: Option<f64>,
}

/// Per training seed, the share of one policy's runs in one world that reached the goal and that
/// collided, with their 95 % t intervals over the seeds.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct SeedShares {
    /// Success share per training seed, in seed order.
    pub success_per_seed: Vec<f64>,
    /// Colliding share per training seed.
    pub colliding_per_seed: Vec<f64>,
    /// The t interval of the mean success share (`None` with fewer than 2 seeds).
    pub success: Option<Interval>,
    /// The t interval of the mean colliding share.
    pub colliding: Option<Interval>,
}

impl SeedShares {
    /// The shares of `p` (cells seed-major, `noise_seeds` per training seed).
    pub fn of(p: &Pooled, noise_seeds: u64) -> Self {
        Self::from_seeds(
            seed_shares(p, &p.successes_per_cell, noise_seeds),
            seed_shares(p, &p.collisions_per_cell, noise_seeds),
        )
    }

    /// The shares given per seed, with their intervals.
    pub fn from_seeds(success_per_seed: Vec<f64>, colliding_per_seed: Vec<f64>) -> Self {
        Self {
            success: t_interval(&success_per_seed),
            colliding: t_interval(&colliding_per_seed),
            success_per_seed,
            colliding_per_seed,
        }
    }
}

/// One representation's and policy's point at one angle.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AnglePoint {
    /// Junction angle, degrees.
    pub angle_deg: f64,
    /// Per training seed, with t intervals: the verdicts' measure.
    pub seeds: SeedShares,
    /// Every run of every seed pooled, with Wilson intervals: descriptive only.
    pub pooled: Pooled,
}

/// One representation's and policy's curve.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AngleRow {
    /// Representation.
    pub repr: ReprKind,
    /// The best test's policy or the last one's.
    pub which: Which,
    /// One point per world of the family, in the family's order.
    pub points: Vec<AnglePoint>,
}

/// Table 2 over the angle family.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AngleCurve {
    /// The family's worlds, in the protocol's order (`table2.angles_deg`).
    pub worlds: Vec<FamilyWorld>,
    /// The angle the claims are judged at (`verdict.table2_angle_deg`, pre-registered).
    pub judged_deg: f64,
    /// The run count the paper's percentages are drawn with (`table2.paper_runs`).
    pub paper_runs: u64,
    /// One curve per representation and policy.
    pub rows: Vec<AngleRow>,
}

impl AngleCurve {
    /// The point of `repr`'s `which` policy at `angle_deg`.
    pub fn point(&self, repr: ReprKind, which: Which, angle_deg: f64) -> Option<&AnglePoint> {
        self.rows
            .iter()
            .find(|r| r.repr == repr && r.which == which)?
            .points
            .iter()
            .find(|p| p.angle_deg == angle_deg)
    }

    /// The world of the judging angle.
    pub fn judged_world(&self) -> String {
        crate::world::angles::name(self.judged_deg)
    }
}

/// The curve of the family's evaluations in `out`.
pub fn collect(
    out: &Path,
    plan: &Plan,
    protocol: &super::protocol::Protocol,
    noise_seeds: u64,
) -> Result<AngleCurve> {
    let angles = protocol.numbers(&[], "table2.angles_deg")?;
    let worlds = angles
        .iter()
        .map(|a| {
            let world = crate::world::angles::name(*a);
            Ok(FamilyWorld {
                angle_deg: *a,
                narrowest_corridor_m: crate::world::angles::narrowest_corridor_m(
                    &crate::bundled::world(&world)?,
                ),
                world,
            })
        })
        .collect::<Result<Vec<_>>>()?;
    let mut rows = Vec::new();
    for repr in TABLE2 {
        for which in [Which::Best, Which::Last] {
            let prefix = format!("table2/{}/", repr.name());
            let points = worlds
                .iter()
                .map(|w| {
                    let pooled = pool(&records(
                        out,
                        &evals_of(plan, &prefix, which, &w.world, true),
                    )?);
                    Ok(AnglePoint {
                        angle_deg: w.angle_deg,
                        seeds: SeedShares::of(&pooled, noise_seeds),
                        pooled,
                    })
                })
                .collect::<Result<_>>()?;
            rows.push(AngleRow {
                repr,
                which,
                points,
            });
        }
    }
    Ok(AngleCurve {
        worlds,
        judged_deg: protocol.number(&[], "verdict.table2_angle_deg")?,
        paper_runs: protocol.count(&[], "table2.paper_runs")?,
        rows,
    })
}
