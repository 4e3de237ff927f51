//! The reproduction's figures: mean learning curves with 95 % bands over seeds (Fig. 5/6), and
//! the actions to the goal of Sec. 5.1's long runs, per seed.

use super::plan::{Plan, TABLE1};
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
