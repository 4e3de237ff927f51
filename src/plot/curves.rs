//! Learning curves: test successes over training episodes for several runs in one figure.

use std::fmt::Write as _;

/// One run's curve.
#[derive(Debug, Clone, PartialEq)]
pub struct Curve {
    /// Label in the legend.
    pub label: String,
    /// (episode, value) points.
    pub points: Vec<(f64, f64)>,
}

/// Which column of `curve.csv` to plot.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Metric {
    /// Test successes out of the starts.
    Successes,
    /// Test collisions.
    TestCollisions,
    /// Training collisions so far.
    TrainCollisions,
    /// Mean basic actions per test run.
    BasicActions,
}

impl Metric {
    /// Every metric.
    pub const ALL: [Metric; 4] = [
        Metric::Successes,
        Metric::TestCollisions,
        Metric::TrainCollisions,
        Metric::BasicActions,
    ];

    /// Lower-case name.
    pub fn name(self) -> &'static str {
        match self {
            Metric::Successes => "successes",
            Metric::TestCollisions => "test-collisions",
            Metric::TrainCollisions => "train-collisions",
            Metric::BasicActions => "basic-actions",
        }
    }

    fn axis(self) -> &'static str {
        match self {
            Metric::Successes => "test runs reaching the goal",
            Metric::TestCollisions => "test runs ending in a collision",
            Metric::TrainCollisions => "training collisions so far",
            Metric::BasicActions => "mean basic actions per test run",
        }
    }
}

/// The mean of several curves at the episodes they all have (runs of different lengths are cut to
/// the shortest).
pub fn mean_curve(curves: &[Curve], label: String) -> Curve {
    let n = curves.iter().map(|c| c.points.len()).min().unwrap_or(0);
    let points = (0..n)
        .filter(|i| {
            curves
                .iter()
                .all(|c| c.points[*i].0 == curves[0].points[*i].0)
        })
        .map(|i| {
            let y = curves.iter().map(|c| c.points[i].1).sum::<f64>() / curves.len() as f64;
            (curves[0].points[i].0, y)
        })
        .collect();
    Curve { label, points }
}

pub(crate) const PALETTE: [&str; 10] = [
    "#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f",
    "#bcbd22", "#17becf",
];

/// "Nice" tick step for a range.
pub(crate) fn tick_step(span: f64) -> f64 {
    let raw = span / 6.0;
    let mag = 10f64.powf(raw.log10().floor());
    [1.0, 2.0, 2.5, 5.0, 10.0]
        .iter()
        .map(|m| m * mag)
        .find(|s| *s >= raw)
        .unwrap_or(10.0 * mag)
}

/// Draws curves as an SVG line chart.
pub fn render_curves(curves: &[Curve], metric: Metric, title: &str) -> String {
    render_banded(curves, &[], metric, title)
}

/// The mean of several runs' curves with its 95 % band over them (Student's t, kept inside the
/// runs' own range so that a bounded count never shows beyond its bounds), at the episodes they
/// all have.
pub fn mean_band(curves: &[Curve], label: String) -> (Curve, Vec<(f64, f64)>) {
    let mean = mean_curve(curves, label);
    let band = (0..mean.points.len())
        .map(|i| {
            let ys: Vec<f64> = curves.iter().map(|c| c.points[i].1).collect();
            let (min, max) = ys
                .iter()
                .fold((f64::MAX, f64::MIN), |(a, b), y| (a.min(*y), b.max(*y)));
            crate::stats::mean_ci(&ys).map_or((0.0, 0.0), |m| (m.lo.max(min), m.hi.min(max)))
        })
        .collect();
    (mean, band)
}

/// Draws curves as an SVG line chart, curve `i` over a shaded band `bands[i]` (its (low, high)
/// at each point) where one is given.
pub fn render_banded(
    curves: &[Curve],
    bands: &[Vec<(f64, f64)>],
    metric: Metric,
    title: &str,
) -> String {
    let axes = Axes {
        x: "training episodes",
        y: metric.axis(),
        whole_numbers: metric == Metric::Successes,
        log_x: false,
    };
    render_xy(curves, bands, &axes, title)
}

/// The axes of a line chart.
#[derive(Debug, Clone, Copy)]
pub struct Axes<'a> {
    /// Label of the x axis.
    pub x: &'a str,
    /// Label of the y axis.
    pub y: &'a str,
    /// Whether y counts whole things (its top and ticks are whole numbers).
    pub whole_numbers: bool,
    /// Whether x is drawn on a logarithmic scale (from the smallest positive x, ticks at powers
    /// of 10; points at x <= 0 are left out).
    pub log_x: bool,
}

/// A tick label: whole numbers as such, others with at most three decimals.
pub(crate) fn tick(v: f64) -> String {
    let s = format!("{v:.3}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" { "0".into() } else { s.into() }
}

/// Draws curves over bands (as [`render_banded`]) on any axes.
pub fn render_xy(
    curves: &[Curve],
    bands: &[Vec<(f64, f64)>],
    axes: &Axes<'_>,
    title: &str,
) -> String {
    let (w, h) = (900.0, 520.0);
    let (left, right, top, bottom) = (70.0, 210.0, 40.0, 60.0);
    // A point that is not a number (a NaN or infinite value in a curve file) is left out, the
    // line broken there: it would put `NaN` in the SVG, and an infinite one would make the axis
    // endless.
    let finite = |p: &(f64, f64)| p.0.is_finite() && p.1.is_finite() && (!axes.log_x || p.0 > 0.0);
    let xs = curves
        .iter()
        .flat_map(|c| c.points.iter().filter(|p| finite(p)).map(|p| p.0));
    let ys = curves
        .iter()
        .flat_map(|c| c.points.iter().filter(|p| finite(p)).map(|p| p.1))
        .chain(
            bands
                .iter()
                .flatten()
                .map(|b| b.1)
                .filter(|y| y.is_finite()),
        );
    let (x_min, x_max) = xs.fold((f64::MAX, f64::MIN), |(a, b), x| (a.min(x), b.max(x)));
    let x_max = if x_max > 0.0 { x_max } else { 1.0 };
    // A log axis spans the decades around its points; a linear one starts at 0.
    let (x_lo, x_hi) = if axes.log_x {
        let lo = if x_min > 0.0 && x_min < x_max {
            10f64.powf(x_min.log10().floor())
        } else {
            x_max / 10.0
        };
        (lo.log10(), 10f64.powf(x_max.log10().ceil()).log10())
    } else {
        (0.0, x_max)
    };
    let xt = |x: f64| if axes.log_x { x.log10() } else { x };
    let y_max = ys.fold(1.0f64, f64::max);
    let y_max = if axes.whole_numbers {
        y_max.ceil()
    } else {
        y_max * 1.05
    };
    let px = |x: f64| left + (xt(x) - x_lo) / (x_hi - x_lo) * (w - left - right);
    let py = |y: f64| h - bottom - y / y_max * (h - top - bottom);
    let frame = Frame {
        w,
        h,
        left,
        top,
        plot_right: w - right,
        bottom: h - bottom,
    };
    let mut s = String::new();
    frame.open(&mut s, (left + w - right) / 2.0, title);
    let ticks: Vec<f64> = if axes.log_x {
        // x_lo and x_hi are whole decades.
        (x_lo.round() as i32..=x_hi.round() as i32)
            .map(|k| 10f64.powi(k))
            .collect()
    } else {
        let step = tick_step(x_max);
        std::iter::successors(Some(0.0), |x| Some(x + step))
            .take_while(|x| *x <= x_max + 1e-9)
            .collect()
    };
    for x in ticks {
        frame.x_tick(&mut s, px(x), x);
    }
    let ystep = tick_step(y_max).max(if axes.whole_numbers { 1.0 } else { 0.0 });
    frame.y_ticks(&mut s, y_max, ystep, w - right, py);
    frame.axes(&mut s, axes.x, axes.y);
    for (i, (c, band)) in curves.iter().zip(bands).enumerate() {
        let color = PALETTE[i % PALETTE.len()];
        let whole = |k: usize| {
            finite(&c.points[k])
                && band
                    .get(k)
                    .is_some_and(|b| b.0.is_finite() && b.1.is_finite())
        };
        for run in runs(c.points.len().min(band.len()), whole) {
            let upper = run.clone().map(|k| (c.points[k].0, band[k].1));
            let lower = run.rev().map(|k| (c.points[k].0, band[k].0.max(0.0)));
            let outline: Vec<String> = upper
                .chain(lower)
                .map(|(x, y)| format!("{:.1},{:.1}", px(x), py(y)))
                .collect();
            let _ = writeln!(
                s,
                r#"<polygon points="{}" fill="{color}" fill-opacity="0.18" stroke="none"/>"#,
                outline.join(" ")
            );
        }
    }
    for (i, c) in curves.iter().enumerate() {
        let color = PALETTE[i % PALETTE.len()];
        for run in runs(c.points.len(), |k| finite(&c.points[k])) {
            let pts: Vec<String> = run
                .map(|k| format!("{:.1},{:.1}", px(c.points[k].0), py(c.points[k].1)))
                .collect();
            let _ = writeln!(
                s,
                r#"<polyline points="{}" fill="none" stroke="{color}" stroke-width="1.6"/>"#,
                pts.join(" ")
            );
        }
        let ly = top + 14.0 + 18.0 * i as f64;
        let _ = writeln!(
            s,
            r##"<line x1="{0}" y1="{1}" x2="{2}" y2="{1}" stroke="{color}" stroke-width="3"/><text x="{3}" y="{4}" font-size="12" fill="#222">{5}</text>"##,
            w - right + 12.0,
            ly,
            w - right + 34.0,
            w - right + 40.0,
            ly + 4.0,
            xml(&c.label)
        );
    }
    s.push_str("</svg>\n");
    s
}

/// A chart's page and plot area, in SVG units: what every chart draws the same way.
pub(crate) struct Frame {
    /// Page width.
    pub w: f64,
    /// Page height.
    pub h: f64,
    /// The plot's left edge.
    pub left: f64,
    /// Its top edge.
    pub top: f64,
    /// Its right edge.
    pub plot_right: f64,
    /// Its bottom edge.
    pub bottom: f64,
}

impl Frame {
    /// The document's start on white, with `title` centred at `title_x`.
    pub fn open(&self, s: &mut String, title_x: f64, title: &str) {
        let (w, h) = (self.w, self.h);
        let _ = writeln!(
            s,
            r##"<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" viewBox="0 0 {w} {h}" font-family="DejaVu Sans, Arial, sans-serif"><rect width="{w}" height="{h}" fill="#ffffff"/>"##
        );
        let _ = writeln!(
            s,
            r##"<text x="{title_x}" y="24" font-size="16" text-anchor="middle" fill="#222">{}</text>"##,
            xml(title)
        );
    }

    /// A vertical grid line at `px` labelled with the value `x`.
    pub fn x_tick(&self, s: &mut String, px: f64, x: f64) {
        let _ = writeln!(
            s,
            r##"<line x1="{0:.1}" y1="{1}" x2="{0:.1}" y2="{2}" stroke="#e0e0e0"/><text x="{0:.1}" y="{3}" font-size="11" text-anchor="middle" fill="#444">{4}</text>"##,
            px,
            self.top,
            self.bottom,
            self.bottom + 16.0,
            tick(x)
        );
    }

    /// Horizontal grid lines with their labels from 0 to `y_max` by `step`, out to `right`.
    pub fn y_ticks(
        &self,
        s: &mut String,
        y_max: f64,
        step: f64,
        right: f64,
        py: impl Fn(f64) -> f64,
    ) {
        let left = self.left;
        let mut y = 0.0;
        while y <= y_max + 1e-9 {
            let _ = writeln!(
                s,
                r##"<line x1="{left}" y1="{0:.1}" x2="{1}" y2="{0:.1}" stroke="#e0e0e0"/><text x="{2}" y="{3:.1}" font-size="11" text-anchor="end" fill="#444">{4}</text>"##,
                py(y),
                right,
                left - 6.0,
                py(y) + 4.0,
                tick(y)
            );
            y += step;
        }
    }

    /// The plot's outline and the axes' labels.
    pub fn axes(&self, s: &mut String, x_label: &str, y_label: &str) {
        let (left, top) = (self.left, self.top);
        let _ = writeln!(
            s,
            r##"<rect x="{left}" y="{top}" width="{}" height="{}" fill="none" stroke="#444"/><text x="{}" y="{}" font-size="13" text-anchor="middle" fill="#222">{}</text><text x="18" y="{}" font-size="13" text-anchor="middle" fill="#222" transform="rotate(-90 18 {})">{}</text>"##,
            self.plot_right - left,
            self.bottom - top,
            (left + self.plot_right) / 2.0,
            self.h - 16.0,
            xml(x_label),
            (top + self.bottom) / 2.0,
            (top + self.bottom) / 2.0,
            xml(y_label)
        );
    }
}

/// The runs of consecutive indices below `n` for which `keep` holds.
fn runs(n: usize, keep: impl Fn(usize) -> bool) -> Vec<std::ops::Range<usize>> {
    let mut out = Vec::new();
    let mut start = None;
    for k in 0..=n {
        match (start, k < n && keep(k)) {
            (None, true) => start = Some(k),
            (Some(a), false) => {
                out.push(a..k);
                start = None;
            }
            _ => {}
        }
    }
    out
}

pub(crate) fn xml(t: &str) -> String {
    t.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn points_that_are_not_numbers_are_left_out_and_break_the_line() {
        let curve = Curve {
            label: "r".into(),
            points: vec![
                (0.0, 1.0),
                (10.0, 2.0),
                (20.0, f64::NAN),
                (30.0, f64::INFINITY),
                (40.0, 3.0),
                (f64::NAN, 1.0),
                (50.0, 4.0),
            ],
        };
        let band = vec![(0.5, 1.5); 7];
        let svg = render_banded(&[curve], &[band], Metric::Successes, "t");
        assert!(!svg.contains("NaN") && !svg.contains("inf"), "{svg}");
        // Three runs of finite points: 0-10, 40, 50.
        assert_eq!(svg.matches("<polyline").count(), 3, "{svg}");
        assert_eq!(svg.matches("<polygon").count(), 3, "{svg}");
        // The axes come from the finite points: y up to 4, x up to 50.
        assert!(
            svg.contains(">4</text>") && svg.contains(">50</text>"),
            "{svg}"
        );
    }
}
