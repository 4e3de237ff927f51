//! A heat map of success rates: a grid of cells coloured from red (0) to green (1), each with its
//! value written in it, for two-field sweeps and train-under/test-under matrices.

use std::fmt::Write as _;

fn xml(t: &str) -> String {
    t.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

/// Red through yellow to green for a rate in [0, 1].
fn colour(v: f64) -> String {
    let v = v.clamp(0.0, 1.0);
    let (r, g) = if v < 0.5 {
        (230.0, 60.0 + 2.0 * v * 170.0)
    } else {
        (230.0 - 2.0 * (v - 0.5) * 180.0, 230.0)
    };
    format!("rgb({:.0},{:.0},80)", r, g)
}

/// Draws `values[row][col]` (rates in [0, 1]; `None` is an empty cell) as an SVG heat map with
/// the row and column labels, the axis names and a title.
pub fn render_heatmap(
    rows: &[String],
    cols: &[String],
    values: &[Vec<Option<f64>>],
    axes: (&str, &str),
    title: &str,
) -> String {
    let (cell_w, cell_h) = (96.0, 40.0);
    // Row labels end at the cells: the margin holds the longest at about 6.7 px a character of
    // 11 px DejaVu Sans ("trained noisy~randomized, planar" was cut at 190 px).
    let longest = rows.iter().map(|r| r.chars().count()).max().unwrap_or(0);
    let (left, top) = ((6.7 * longest as f64 + 20.0).max(190.0), 70.0);
    // Wide enough for the title at about 8 px a character.
    let w = (left + cell_w * cols.len().max(1) as f64 + 30.0).max(8.0 * title.len() as f64 + 40.0);
    let h = top + cell_h * rows.len().max(1) as f64 + 70.0;
    let mut s = String::new();
    let _ = writeln!(
        s,
        r##"<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" viewBox="0 0 {w} {h}" font-family="DejaVu Sans, Arial, sans-serif"><rect width="{w}" height="{h}" fill="#ffffff"/>"##
    );
    let _ = writeln!(
        s,
        r##"<text x="{}" y="24" font-size="15" text-anchor="middle" fill="#222">{}</text>"##,
        w / 2.0,
        xml(title)
    );
    for (j, c) in cols.iter().enumerate() {
        let _ = writeln!(
            s,
            r##"<text x="{:.1}" y="{}" font-size="11" text-anchor="middle" fill="#222">{}</text>"##,
            left + cell_w * (j as f64 + 0.5),
            top - 8.0,
            xml(c)
        );
    }
    for (i, r) in rows.iter().enumerate() {
        let y = top + cell_h * i as f64;
        let _ = writeln!(
            s,
            r##"<text x="{}" y="{:.1}" font-size="11" text-anchor="end" fill="#222">{}</text>"##,
            left - 8.0,
            y + cell_h / 2.0 + 4.0,
            xml(r)
        );
        for (j, v) in values.get(i).into_iter().flatten().enumerate() {
            let x = left + cell_w * j as f64;
            let (fill, label) = match v {
                Some(v) => (colour(*v), format!("{:.0} %", 100.0 * v)),
                None => ("#eeeeee".to_owned(), "-".to_owned()),
            };
            let _ = writeln!(
                s,
                r##"<rect x="{x:.1}" y="{y:.1}" width="{cell_w}" height="{cell_h}" fill="{fill}" stroke="#ffffff"/><text x="{:.1}" y="{:.1}" font-size="12" text-anchor="middle" fill="#111">{label}</text>"##,
                x + cell_w / 2.0,
                y + cell_h / 2.0 + 4.0
            );
        }
    }
    let bottom = top + cell_h * rows.len() as f64;
    let _ = writeln!(
        s,
        r##"<text x="{:.1}" y="{:.1}" font-size="13" text-anchor="middle" fill="#222">{}</text><text x="{}" y="{}" font-size="13" text-anchor="end" fill="#222">{}</text>"##,
        left + cell_w * cols.len() as f64 / 2.0,
        bottom + 30.0,
        xml(axes.0),
        left - 8.0,
        top - 8.0,
        xml(axes.1)
    );
    s.push_str("</svg>\n");
    s
}
