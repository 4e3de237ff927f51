//! The reproduction's figures: mean learning curves with 95 % bands over seeds (Fig. 5/6), and
//! Table 2's success against the junction angle, and the actions to the goal of Sec. 5.1's long
//! runs, per seed.

use super::curve::{AngleCurve, SeedShares};
use super::plan::{Plan, TABLE1, Which};
use super::results::Table2Row;
use crate::error::Result;
use crate::plot::curves::{Metric, mean_band, render_banded};
use crate::plot::png::save_svg_png;
use crate::repr::ReprKind;
use crate::run::curve::read_curve;
use std::path::{Path, PathBuf};

/// A mean curve and its band.
type Banded = (crate::plot::curves::Curve, Vec<(f64, f64)>);

/// The mean curve and band of a representation's runs under `prefix` in `metric`.
fn band(
    out: &Path,
    plan: &Plan,
    prefix: &str,
    metric: Metric,
    label: String,
) -> Result<Option<Banded>> {
    let curves: Vec<_> = plan
        .trainings
        .iter()
        .filter(|t| t.key.starts_with(prefix))
        .map(|t| read_curve(&t.dir(out), metric))
        .collect::<Result<_>>()?;
    Ok((!curves.is_empty()).then(|| mean_band(&curves, label)))
}

fn draw(
    out: &Path,
    plan: &Plan,
    kinds: &[ReprKind],
    metric: Metric,
    name: &str,
    title: &str,
) -> Result<PathBuf> {
    let (mut curves, mut bands) = (Vec::new(), Vec::new());
    for k in kinds {
        let prefix = format!("table1/{}/", k.name());
        let n = plan
            .trainings
            .iter()
            .filter(|t| t.key.starts_with(&prefix))
            .count();
        if let Some((c, b)) = band(
            out,
            plan,
            &prefix,
            metric,
            format!("{} ({n} seeds)", k.name()),
        )? {
            curves.push(c);
            bands.push(b);
        }
    }
    let path = out.join("figures").join(name);
    save_svg_png(&path, &render_banded(&curves, &bands, metric, title))?;
    Ok(path)
}

/// Fig. 5 (the metric representations against color-RLPR), Fig. 6 (the qualitative ones) and
/// the training collisions of all five, as mean curves with 95 % bands; their paths.
pub fn table1(out: &Path, plan: &Plan) -> Result<Vec<PathBuf>> {
    use ReprKind::*;
    Ok(vec![
        draw(
            out,
            plan,
            &[Coordinates, ColorDistance, ColorRlpr],
            Metric::Successes,
            "fig5-office-metric.svg",
            "Fig. 5: test runs reaching the goal in office (mean, 95 % band)",
        )?,
        draw(
            out,
            plan,
            &[ColorOnly, ColorRlpr, ColorGrlpr],
            Metric::Successes,
            "fig6-office-qualitative.svg",
            "Fig. 6: test runs reaching the goal in office (mean, 95 % band)",
        )?,
        draw(
            out,
            plan,
            &TABLE1,
            Metric::TrainCollisions,
            "table1-office-train-collisions.svg",
            "Training collisions so far in office (mean, 95 % band)",
        )?,
    ])
}

/// Table 2 as a curve: success of the best test's policies against the junction angle (90
/// degrees on the left), the mean per training seed with its 95 % t interval, the squeezed world
/// in a column at the side, and the paper's deformed-world figures as bands (Wilson for
/// `table2.paper_runs` runs; the paper gives no angle). Its path.
pub fn table2_angles(
    out: &Path,
    curve: &AngleCurve,
    rows: &[Table2Row],
    noise_seeds: u64,
) -> Result<PathBuf> {
    use crate::plot::intervals::{Band, Chart, Estimate, Series, render};
    // The mean of the per-seed shares in %, with its t interval where there are two seeds.
    let pct = |x: &SeedShares| {
        let seeds = &x.success_per_seed;
        (!seeds.is_empty()).then(|| Estimate {
            y: 100.0 * seeds.iter().sum::<f64>() / seeds.len() as f64,
            interval: x.success.map(|i| (100.0 * i.lo, 100.0 * i.hi)),
        })
    };
    let squeezed = super::plan::TABLE2_WORLDS[1];
    let (mut series, mut bands) = (Vec::new(), Vec::new());
    for (i, k) in super::plan::TABLE2.into_iter().enumerate() {
        let Some(row) = curve
            .rows
            .iter()
            .find(|r| r.repr == k && r.which == Which::Best)
        else {
            continue;
        };
        let seeds = row
            .points
            .first()
            .map_or(0, |p| p.seeds.success_per_seed.len());
        let side = rows
            .iter()
            .find(|r| r.repr == k && r.which == Which::Best)
            .and_then(|r| r.worlds.iter().find(|w| w.0 == squeezed))
            .and_then(|(_, p)| pct(&SeedShares::of(p, noise_seeds)));
        series.push(Series {
            label: format!("{} ({seeds} seeds)", k.name()),
            points: row
                .points
                .iter()
                .filter_map(|p| Some((p.angle_deg, pct(&p.seeds)?)))
                .collect(),
            side,
        });
        if let Some((_, angles_pct)) = super::results::paper_table2(k) {
            let n = curve.paper_runs;
            let w = crate::stats::wilson((angles_pct / 100.0 * n as f64).round() as u64, n);
            bands.push(Band {
                label: format!("{} paper, angle not given", k.name()),
                series: i,
                value: Estimate {
                    y: angles_pct,
                    interval: Some((100.0 * w.lo, 100.0 * w.hi)),
                },
            });
        }
    }
    let angles = curve.worlds.iter().map(|w| w.angle_deg);
    let (lo, hi) = angles.fold((f64::MAX, f64::MIN), |(a, b), x| (a.min(x), b.max(x)));
    let chart = Chart {
        title: "Table 2 over the junction angle: best test's policies (mean per seed, 95 % t)",
        x_label: "junction angle of office-transfer-angle-DEG (degrees)",
        y_label: "test runs reaching the goal (%)",
        x_range: (hi + 2.0, lo - 2.0),
        y_max: 100.0,
        side_label: "squeezed",
        series,
        bands,
    };
    let path = out.join("figures").join("table2-angles.svg");
    save_svg_png(&path, &render(&chart))?;
    Ok(path)
}

/// Sec. 5.1: the mean basic actions per test run at every test where all starts reached the goal,
/// against training episodes on a log axis, one line per long run (representation and seed);
/// its path, or `None` without long runs.
pub fn long(out: &Path, plan: &Plan) -> Result<Option<PathBuf>> {
    let mut curves = Vec::new();
    for t in plan.trainings.iter().filter(|t| t.key.starts_with("long/")) {
        let rows = crate::run::curve::read_rows(&t.dir(out).join(crate::run::curve::CURVE_FILE))?;
        curves.push(crate::plot::curves::Curve {
            label: format!("{} seed {}", t.config.spec.repr.kind.name(), t.config.seed),
            points: super::learning::full_success_actions(&rows)
                .into_iter()
                .map(|(episode, actions)| (episode as f64, actions))
                .collect(),
        });
    }
    if curves.is_empty() {
        return Ok(None);
    }
    let axes = crate::plot::curves::Axes {
        x: "training episodes (log scale)",
        y: "mean basic actions per test run, tests at 20/20",
        whole_numbers: false,
        log_x: true,
    };
    let path = out.join("figures").join("long-office-basic-actions.svg");
    save_svg_png(
        &path,
        &crate::plot::curves::render_xy(
            &curves,
            &[],
            &axes,
            "Sec. 5.1: basic actions to the goal at fully successful tests, per seed",
        ),
    )?;
    Ok(Some(path))
}
