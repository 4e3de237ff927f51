//! A transfer study's figures (SVG with PNG beside): success against each swept field with 95 %
//! bands over policies, one curve per representation (and backend and profile where several); a
//! heat map per representation for two-field grids; success by training and test profile; and,
//! over many worlds, how each measure is distributed over the worlds of each family.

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
    if c.worlds.len() >= WORLDS_FIGURE_MIN {
        draw_worlds(out, c, summary, trained)?;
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

/// From this many test worlds on (as for `over_worlds`) a study draws its measures' distributions
/// over the worlds.
const WORLDS_FIGURE_MIN: usize = 2;

/// The family of a world in the figures over many worlds: a generated world's kind
/// (`generated-maze-17` is `generated-maze`); every world without a trailing number is one
/// family, "named worlds" (the bundled and imported ones).
fn family(world: &str) -> &str {
    match world.rsplit_once('-') {
        Some((head, n)) if !n.is_empty() && n.bytes().all(|b| b.is_ascii_digit()) => head,
        _ => "named worlds",
    }
}

/// One figure per measure over many worlds: for each curve label and world family, every
/// world's value (its mean over policies) sorted ascending against the share of the family's
/// worlds at or below it, an empirical quantile function. A flat line at 0 % collisions is a
/// family in which no world made any policy collide; the value at 50 % is the median world.
fn draw_worlds(out: &Path, c: &TransferConfig, summary: &Summary, trained: usize) -> Result<()> {
    type Measure = fn(&Group) -> Option<f64>;
    let success: Measure = |g| Some(g.success_over_policies.map_or(g.success.rate, |m| m.mean));
    let collide: Measure = |g| {
        Some(
            g.collision_over_policies
                .map_or(g.collision.rate, |m| m.mean),
        )
    };
    let explored: Measure = |g| g.explored_over_policies.map(|m| m.mean);
    // (file name, what it counts: the title's opening; the axis label is it in lower case, in %)
    let mut measures: Vec<(&str, &str, Measure)> = Vec::new();
    if c.goal {
        measures.push(("success", "Runs reaching the goal", success));
    }
    measures.push(("collide", "Runs that collide", collide));
    if !c.goal {
        measures.push(("explored", "Free cells explored per run", explored));
    }
    let groups = &summary.groups;
    let labels = distinct(groups.iter().map(|g| label(g, c, trained)));
    let families = distinct(groups.iter().map(|g| family(&g.setting.world).to_owned()));
    for (name, what, measure) in measures {
        let y = format!("{}, %", what.to_lowercase());
        let mut curves = Vec::new();
        for l in &labels {
            for f in &families {
                let mut values: Vec<f64> = groups
                    .iter()
                    .filter(|g| &label(g, c, trained) == l && family(&g.setting.world) == f)
                    .filter_map(measure)
                    .map(|v| v * 100.0)
                    .collect();
                if values.is_empty() {
                    continue;
                }
                values.sort_by(f64::total_cmp);
                let n = values.len() as f64;
                let points = values
                    .iter()
                    .enumerate()
                    .map(|(i, v)| ((i as f64 + 1.0) / n * 100.0, *v))
                    .collect();
                let label = if labels.len() > 1 {
                    format!("{l}, {f} ({})", values.len())
                } else {
                    format!("{f} ({})", values.len())
                };
                curves.push(Curve { label, points });
            }
        }
        let title = format!(
            "{what} in each of {} worlds (%, mean over policies), sorted",
            c.worlds.len()
        );
        let axes = Axes {
            x: "share of the family's worlds, %",
            y: &y,
            whole_numbers: false,
            log_x: false,
        };
        save_svg_png(
            &out.join("figures").join(format!("worlds-{name}.svg")),
            &render_xy(&curves, &[], &axes, &title),
        )?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::family;

    #[test]
    fn a_world_belongs_to_its_generated_kind_or_to_the_named_worlds() {
        assert_eq!(family("generated-maze-17"), "generated-maze");
        assert_eq!(family("generated-office-0"), "generated-office");
        assert_eq!(family("tb3_world"), "named worlds");
        assert_eq!(family("office-transfer-skewed"), "named worlds");
        assert_eq!(family("corridors-"), "named worlds");
    }
}
