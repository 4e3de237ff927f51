//! Estimates with interval bars against a numeric x axis that may run either way (Table 2's
//! success against the junction angle, 90 degrees on the left), with reference values drawn as
//! horizontal bands and single points shown in a column of their own at the side.

use super::curves::{Frame, PALETTE, tick_step, xml};
use std::fmt::Write as _;

/// An estimate with its interval; a `None` interval draws the estimate alone.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Estimate {
    /// The estimate.
    pub y: f64,
    /// Its interval (low, high).
    pub interval: Option<(f64, f64)>,
}

/// One line of estimates, one per x.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// Label in the legend.
    pub label: String,
    /// (x, estimate) points, joined in the order given.
    pub points: Vec<(f64, Estimate)>,
    /// Its estimate in the side column, if it has one.
    pub side: Option<Estimate>,
}

/// A reference value drawn across the plot: a line at `y` over a shaded interval, in the colour
/// of series `series`.
#[derive(Debug, Clone, PartialEq)]
pub struct Band {
    /// Label in the legend.
    pub label: String,
    /// Which series' colour.
    pub series: usize,
    /// The value and its interval.
    pub value: Estimate,
}

/// What a chart shows and how its axes read.
#[derive(Debug, Clone, PartialEq)]
pub struct Chart<'a> {
    /// Title.
    pub title: &'a str,
    /// Label of the x axis.
    pub x_label: &'a str,
    /// Label of the y axis.
    pub y_label: &'a str,
    /// The x at the left end and at the right end (the left may be the larger).
    pub x_range: (f64, f64),
    /// The y axis from 0 to this.
    pub y_max: f64,
    /// The side column's label (drawn only when a series has a side estimate).
    pub side_label: &'a str,
    /// The lines.
    pub series: Vec<Series>,
    /// The reference bands.
    pub bands: Vec<Band>,
}

/// A point is drawn only when its numbers are finite (no `NaN` reaches the SVG).
fn finite(e: &Estimate) -> bool {
    e.y.is_finite()
        && e.interval
            .is_none_or(|(a, b)| a.is_finite() && b.is_finite())
}

/// The chart as an SVG document.
pub fn render(c: &Chart<'_>) -> String {
    let (w, h) = (900.0, 520.0);
    let (left, right, top, bottom) = (70.0, 280.0, 40.0, 60.0);
    let has_side = c.series.iter().any(|s| s.side.is_some());
    let side_w = if has_side { 70.0 } else { 0.0 };
    let plot_right = w - right - side_w;
    let (x0, x1) = c.x_range;
    let span = if x1 != x0 { x1 - x0 } else { 1.0 };
    let px = |x: f64| left + (x - x0) / span * (plot_right - left);
    let y_max = if c.y_max > 0.0 { c.y_max } else { 1.0 };
    let py = |y: f64| h - bottom - y.clamp(0.0, y_max) / y_max * (h - top - bottom);
    let frame = Frame {
        w,
        h,
        left,
        top,
        plot_right,
        bottom: h - bottom,
    };
    let mut s = String::new();
    frame.open(&mut s, (left + w - right) / 2.0, c.title);
    // x ticks at multiples of a nice step inside the range, whichever way it runs.
    let step = tick_step(span.abs());
    let (lo, hi) = (x0.min(x1), x0.max(x1));
    let mut x = (lo / step).ceil() * step;
    while x <= hi + 1e-9 {
        frame.x_tick(&mut s, px(x), x);
        x += step;
    }
    frame.y_ticks(&mut s, y_max, tick_step(y_max), plot_right + side_w, py);
    frame.axes(&mut s, c.x_label, c.y_label);
    let color = |i: usize| PALETTE[i % PALETTE.len()];
    let mut legend: Vec<(String, &str, bool)> = Vec::new();
    for b in c.bands.iter().filter(|b| finite(&b.value)) {
        let col = color(b.series);
        if let Some((a, z)) = b.value.interval {
            let _ = writeln!(
                s,
                r#"<rect x="{left}" y="{:.1}" width="{:.1}" height="{:.1}" fill="{col}" fill-opacity="0.12" stroke="none"/>"#,
                py(z),
                plot_right - left,
                (py(a) - py(z)).max(0.0)
            );
        }
        let _ = writeln!(
            s,
            r#"<line x1="{left}" y1="{0:.1}" x2="{plot_right}" y2="{0:.1}" stroke="{col}" stroke-width="1.2" stroke-dasharray="6 4"/>"#,
            py(b.value.y)
        );
        legend.push((b.label.clone(), col, true));
    }
    let bar = |s: &mut String, x: f64, e: &Estimate, col: &str| {
        if let Some((a, z)) = e.interval {
            let _ = writeln!(
                s,
                r#"<line x1="{0:.1}" y1="{1:.1}" x2="{0:.1}" y2="{2:.1}" stroke="{col}" stroke-width="1.4"/><line x1="{3:.1}" y1="{1:.1}" x2="{4:.1}" y2="{1:.1}" stroke="{col}" stroke-width="1.4"/><line x1="{3:.1}" y1="{2:.1}" x2="{4:.1}" y2="{2:.1}" stroke="{col}" stroke-width="1.4"/>"#,
                x,
                py(a),
                py(z),
                x - 4.0,
                x + 4.0
            );
        }
        let _ = writeln!(
            s,
            r#"<circle cx="{x:.1}" cy="{:.1}" r="3.5" fill="{col}"/>"#,
            py(e.y)
        );
    };
    let n = c.series.len().max(1) as f64;
    for (i, series) in c.series.iter().enumerate() {
        let col = color(i);
        // Series side by side by a few pixels, so that their bars do not hide each other.
        let nudge = (i as f64 - (n - 1.0) / 2.0) * 6.0;
        let pts: Vec<(f64, &Estimate)> = series
            .points
            .iter()
            .filter(|(x, e)| x.is_finite() && finite(e))
            .map(|(x, e)| (px(*x) + nudge, e))
            .collect();
        let line: Vec<String> = pts
            .iter()
            .map(|(x, e)| format!("{x:.1},{:.1}", py(e.y)))
            .collect();
        if line.len() > 1 {
            let _ = writeln!(
                s,
                r#"<polyline points="{}" fill="none" stroke="{col}" stroke-width="1.8"/>"#,
                line.join(" ")
            );
        }
        for (x, e) in &pts {
            bar(&mut s, *x, e, col);
        }
        if let Some(e) = series.side.as_ref().filter(|e| finite(e)) {
            bar(&mut s, plot_right + side_w / 2.0 + nudge, e, col);
        }
        legend.push((series.label.clone(), col, false));
    }
    if has_side {
        let _ = writeln!(
            s,
            r##"<rect x="{plot_right}" y="{top}" width="{side_w}" height="{}" fill="none" stroke="#444"/><text x="{}" y="{}" font-size="11" text-anchor="middle" fill="#444">{}</text>"##,
            h - top - bottom,
            plot_right + side_w / 2.0,
            h - bottom + 16.0,
            xml(c.side_label)
        );
    }
    for (i, (label, col, dashed)) in legend.iter().enumerate() {
        let ly = top + 14.0 + 18.0 * i as f64;
        let dash = if *dashed {
            r#" stroke-dasharray="6 4""#
        } else {
            ""
        };
        let _ = writeln!(
            s,
            r##"<line x1="{0}" y1="{1}" x2="{2}" y2="{1}" stroke="{col}" stroke-width="3"{dash}/><text x="{3}" y="{4}" font-size="12" fill="#222">{5}</text>"##,
            w - right + 12.0,
            ly,
            w - right + 34.0,
            w - right + 40.0,
            ly + 4.0,
            xml(label)
        );
    }
    s.push_str("</svg>\n");
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    fn est(y: f64, lo: f64, hi: f64) -> Estimate {
        Estimate {
            y,
            interval: Some((lo, hi)),
        }
    }

    #[test]
    fn the_x_axis_runs_the_way_it_is_given_and_numbers_that_are_not_finite_are_left_out() {
        let chart = Chart {
            title: "t",
            x_label: "x",
            y_label: "y",
            x_range: (90.0, 60.0),
            y_max: 100.0,
            side_label: "side",
            series: vec![Series {
                label: "a".into(),
                points: vec![
                    (90.0, est(80.0, 70.0, 90.0)),
                    (75.0, est(f64::NAN, 0.0, 1.0)),
                    (60.0, est(40.0, 30.0, 50.0)),
                ],
                side: Some(est(60.0, 50.0, 70.0)),
            }],
            bands: vec![Band {
                label: "paper".into(),
                series: 0,
                value: est(88.0, 76.0, 94.0),
            }],
        };
        let svg = render(&chart);
        assert!(!svg.contains("NaN") && !svg.contains("inf"), "{svg}");
        // Two finite points and the side one: three markers.
        assert_eq!(svg.matches("<circle").count(), 3, "{svg}");
        // 90 is drawn left of 60: its tick label comes first at the smaller x.
        let at = |label: &str| {
            let i = svg.find(&format!(">{label}</text>")).unwrap();
            let x = svg[..i].rfind("<text x=\"").unwrap();
            svg[x + 9..]
                .split('"')
                .next()
                .unwrap()
                .parse::<f64>()
                .unwrap()
        };
        assert!(at("90") < at("60"), "{svg}");
        assert!(svg.contains("stroke-dasharray") && svg.contains(">side</text>"));
    }
}
