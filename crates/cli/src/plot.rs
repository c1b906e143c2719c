//! Bar charts as PNG, drawn on the raster canvas with its bitmap font.

use std::path::Path;

use anyhow::Result;

use crate::raster::{BLACK, Canvas, GREY, Rgb};

const PALETTE: [Rgb; 6] = [
    [60, 60, 60],
    [31, 119, 180],
    [255, 127, 14],
    [44, 160, 44],
    [214, 39, 40],
    [148, 103, 189],
];

/// A grouped bar chart: one group per category, one bar per series.
pub fn grouped_bars(
    path: &Path,
    title: &str,
    y_label: &str,
    categories: &[String],
    series: &[(String, Vec<f64>)],
) -> Result<()> {
    let (w, h) = (140 + categories.len() as i64 * 90, 520i64);
    let mut c = Canvas::new(w as usize, h as usize, [255, 255, 255]);
    let (left, right, top, bottom) = (70i64, w - 20, 50i64, h - 120);
    let max = series
        .iter()
        .flat_map(|(_, v)| v.iter().copied())
        .fold(0.0f64, f64::max)
        .max(1e-9);
    let nice = nice_ceiling(max);
    c.text(left, 12, title, 3, BLACK);
    c.text(8, top - 26, y_label, 2, BLACK);
    // Axes and grid.
    for i in 0..=4 {
        let v = nice * i as f64 / 4.0;
        let y = bottom - ((bottom - top) as f64 * v / nice) as i64;
        c.line(
            (left as f64, y as f64),
            (right as f64, y as f64),
            1,
            [225, 225, 225],
        );
        let label = format_tick(v);
        c.text(
            left - 6 - Canvas::text_width(&label, 2),
            y - 5,
            &label,
            2,
            BLACK,
        );
    }
    c.line(
        (left as f64, top as f64),
        (left as f64, bottom as f64),
        2,
        BLACK,
    );
    c.line(
        (left as f64, bottom as f64),
        (right as f64, bottom as f64),
        2,
        BLACK,
    );
    let group_w = (right - left) as f64 / categories.len().max(1) as f64;
    let bar_w = (group_w * 0.8 / series.len().max(1) as f64).max(2.0);
    for (gi, cat) in categories.iter().enumerate() {
        let gx = left as f64 + gi as f64 * group_w + group_w * 0.1;
        for (si, (_, vals)) in series.iter().enumerate() {
            let v = vals.get(gi).copied().unwrap_or(0.0);
            let bh = ((bottom - top) as f64 * v / nice).round() as i64;
            let x0 = (gx + si as f64 * bar_w) as i64;
            c.fill_rect(
                x0,
                bottom - bh,
                x0 + bar_w as i64 - 2,
                bottom - 1,
                PALETTE[si % PALETTE.len()],
            );
        }
        // Category label, split at '_' onto two lines.
        let mut y = bottom + 8;
        for part in cat.split('_') {
            let tw = Canvas::text_width(part, 2);
            c.text((gx + group_w * 0.4) as i64 - tw / 2, y, part, 2, BLACK);
            y += 14;
        }
    }
    // Legend.
    let mut lx = left;
    for (si, (name, _)) in series.iter().enumerate() {
        c.fill_rect(lx, h - 40, lx + 14, h - 26, PALETTE[si % PALETTE.len()]);
        c.text(lx + 20, h - 38, name, 2, BLACK);
        lx += 40 + Canvas::text_width(name, 2);
    }
    c.line(
        (0.0, (h - 1) as f64),
        ((w - 1) as f64, (h - 1) as f64),
        1,
        GREY,
    );
    c.save(path)
}

fn nice_ceiling(v: f64) -> f64 {
    let p = 10f64.powf(v.log10().floor());
    for m in [1.0, 2.0, 2.5, 5.0, 10.0] {
        if m * p >= v {
            return m * p;
        }
    }
    10.0 * p
}

fn format_tick(v: f64) -> String {
    if v >= 10.0 || v == 0.0 {
        format!("{v:.0}")
    } else {
        format!("{v:.1}")
    }
}
