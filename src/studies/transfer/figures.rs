//! A transfer study's figures (SVG with PNG beside): success against each swept field with 95 %
//! bands over policies, one curve per representation (and backend and profile where several); a
//! heat map per representation for two-field grids; and success by training and test profile.

use super::TransferConfig;
use super::table::{Group, Summary};
use crate::error::Result;
use crate::plot::curves::{Axes, Curve, render_xy};
use crate::plot::heatmap::render_heatmap;
use crate::plot::png::save_svg_png;
use std::path::Path;

/// Mean success (%) over `groups` and the mean of their 95 % intervals over policies.
fn pooled(groups: &[&Group]) -> (f64, f64, f64) {
    let n = groups.len().max(1) as f64;
    let get = |f: fn(&Group) -> f64| groups.iter().map(|g| f(g)).sum::<f64>() / n * 100.0;
    (
        get(|g| g.success_over_policies.map_or(g.success.rate, |m| m.mean)),
        get(|g| {
            g.success_over_policies
                .map_or(g.success.lo, |m| m.lo.max(0.0))
        }),
        get(|g| {
            g.success_over_policies
                .map_or(g.success.hi, |m| m.hi.min(1.0))
        }),
    )
}

/// The label of a group's curve: its representation, and its backend, profile and training
/// dynamics where the study has several.
fn label(g: &Group, c: &TransferConfig, trained: usize) -> String {
    let mut l = g.setting.repr.name().to_owned();
    if c.backends.len() > 1 {
        l += &format!(" {}", g.setting.backend.name());
    }
    if c.profiles.len() > 1 {
        l += &format!(" {}", g.setting.profile);
    }
    if trained > 1 {
        l += &format!(" (trained {})", g.setting.trained_under);
    }
    l
}

fn distinct<T: PartialEq + Clone>(xs: impl Iterator<Item = T>) -> Vec<T> {
    let mut out = Vec::new();
    for x in xs {
        if !out.contains(&x) {
            out.push(x);
        }
    }
    out
}

/// Draws every figure of `summary` into `out/figures`.
pub fn draw(out: &Path, c: &TransferConfig, summary: &Summary) -> Result<()> {
    let groups = &summary.groups;
    let trained = distinct(groups.iter().map(|g| g.setting.trained_under.clone())).len();
    for (i, sweep) in c.sweeps.iter().enumerate() {
        let labels = distinct(groups.iter().map(|g| label(g, c, trained)));
        let (mut curves, mut bands) = (Vec::new(), Vec::new());
        for l in &labels {
            let mine: Vec<&Group> = groups
                .iter()
                .filter(|g| &label(g, c, trained) == l)
                .collect();
            let mut points = Vec::new();
            let mut band = Vec::new();
            for v in &sweep.values {
                let at: Vec<&Group> = mine
                    .iter()
                    .copied()
                    .filter(|g| g.setting.values[i] == *v)
                    .collect();
                let (m, lo, hi) = pooled(&at);
                points.push((*v, m));
                band.push((lo, hi));
            }
            curves.push(Curve {
                label: l.clone(),
                points,
            });
            bands.push(band);
        }
        let others = if c.sweeps.len() > 1 {
            ", mean over the others"
        } else {
            ""
        };
        let title = format!(
            "Success against {}{others} (95 % band over policies)",
            sweep.field
        );
        let axes = Axes {
            x: &sweep.field,
            y: "runs reaching the goal, %",
            whole_numbers: false,
            log_x: false,
        };
        let name = format!("success-vs-{}.svg", sweep.field.replace('.', "-"));
        save_svg_png(
            &out.join("figures").join(name),
            &render_xy(&curves, &bands, &axes, &title),
        )?;
    }
    if c.sweeps.len() == 2 {
        for repr in distinct(groups.iter().map(|g| g.setting.repr)) {
            let (a, b) = (&c.sweeps[0], &c.sweeps[1]);
            let values: Vec<Vec<Option<f64>>> = a
                .values
                .iter()
                .map(|va| {
                    b.values
                        .iter()
                        .map(|vb| {
                            let at: Vec<&Group> = groups
                                .iter()
                                .filter(|g| {
                                    g.setting.repr == repr && g.setting.values == [*va, *vb]
                                })
                                .collect();
                            (!at.is_empty()).then(|| pooled(&at).0 / 100.0)
                        })
                        .collect()
                })
                .collect();
            let rows: Vec<String> = a
                .values
                .iter()
                .map(|v| format!("{}={v}", a.field))
                .collect();
            let cols: Vec<String> = b
                .values
                .iter()
                .map(|v| format!("{}={v}", b.field))
                .collect();
            let title = format!("{}: runs reaching the goal", repr.name());
            let svg = render_heatmap(&rows, &cols, &values, (&b.field, &a.field), &title);
            save_svg_png(
                &out.join("figures")
                    .join(format!("heatmap-{}.svg", repr.name())),
                &svg,
            )?;
        }
    }
    if c.profiles.len() > 1 || trained > 1 || c.backends.len() > 1 || c.train.is_some() {
        for repr in distinct(groups.iter().map(|g| g.setting.repr)) {
            let mine: Vec<&Group> = groups.iter().filter(|g| g.setting.repr == repr).collect();
            let rows = distinct(
                mine.iter()
                    .map(|g| (g.setting.trained_under.clone(), g.setting.backend)),
            );
            let cols = distinct(mine.iter().map(|g| g.setting.profile.clone()));
            let values: Vec<Vec<Option<f64>>> = rows
                .iter()
                .map(|(t, b)| {
                    cols.iter()
                        .map(|p| {
                            let at: Vec<&Group> = mine
                                .iter()
                                .copied()
                                .filter(|g| {
                                    &g.setting.trained_under == t
                                        && g.setting.backend == *b
                                        && &g.setting.profile == p
                                })
                                .collect();
                            (!at.is_empty()).then(|| pooled(&at).0 / 100.0)
                        })
                        .collect()
                })
                .collect();
            let row_names: Vec<String> = rows
                .iter()
                .map(|(t, b)| format!("trained {t}, {}", b.name()))
                .collect();
            let title = format!("{}: runs reaching the goal", repr.name());
            let svg = render_heatmap(
                &row_names,
                &cols,
                &values,
                ("tested under", "trained under, on"),
                &title,
            );
            save_svg_png(
                &out.join("figures")
                    .join(format!("matrix-{}.svg", repr.name())),
                &svg,
            )?;
        }
    }
    Ok(())
}
