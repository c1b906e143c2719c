//! Charts with `plotters`: grouped bar charts written as PNG and as SVG, in a font that
//! ships with the binary (no system fonts needed).

use std::path::Path;
use std::sync::Once;

use plotters::coord::Shift;
use plotters::prelude::*;

use crowdfit_pipeline::{Error, Result};

/// The font every picture uses, registered once as `sans-serif`.
pub(crate) const FONT: &str = "sans-serif";

/// Registers the bundled font with plotters (idempotent).
pub(crate) fn register_font() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        // The font is valid (it ships in a crate); a failure would leave text undrawn,
        // never crash.
        let _ = plotters::style::register_font(
            FONT,
            FontStyle::Normal,
            epaint_default_fonts::HACK_REGULAR,
        );
    });
}

/// Series colours (the matplotlib palette, which readers know).
pub(crate) const PALETTE: [RGBColor; 6] = [
    RGBColor(80, 80, 80),
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
];

/// A drawing error as the pipeline's error.
pub(crate) fn draw_err(path: &Path) -> impl Fn(String) -> Error + '_ {
    move |message| Error::Draw {
        path: path.to_path_buf(),
        message,
    }
}

/// Encodes an RGB buffer as PNG and writes it atomically.
pub(crate) fn save_png(path: &Path, w: u32, h: u32, rgb: &[u8]) -> Result<()> {
    let mut bytes = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut bytes, w, h);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        let mut writer = enc
            .write_header()
            .map_err(|e| draw_err(path)(e.to_string()))?;
        writer
            .write_image_data(rgb)
            .map_err(|e| draw_err(path)(e.to_string()))?;
    }
    crowdfit_artifact::write_atomic(path, &bytes)?;
    Ok(())
}

/// A grouped bar chart: one group per category, one bar per series, written to `path`
/// (PNG) and beside it with the extension `.svg`.
pub fn grouped_bars(
    path: &Path,
    title: &str,
    y_label: &str,
    categories: &[String],
    series: &[(String, Vec<f64>)],
) -> Result<()> {
    register_font();
    // Room per category grows with its bars (110 px for four).
    let per = (30 + 20 * series.len()).max(48);
    let w = (160 + categories.len() * per).max(640) as u32;
    let h = 560u32;
    let mut rgb = vec![255u8; (w * h * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut rgb, (w, h)).into_drawing_area();
        bars_on(&root, title, y_label, categories, series).map_err(draw_err(path))?;
        root.present().map_err(|e| draw_err(path)(e.to_string()))?;
    }
    save_png(path, w, h, &rgb)?;
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (w, h)).into_drawing_area();
        bars_on(&root, title, y_label, categories, series).map_err(draw_err(path))?;
        root.present().map_err(|e| draw_err(path)(e.to_string()))?;
    }
    crowdfit_artifact::write_atomic(&path.with_extension("svg"), svg.as_bytes())?;
    Ok(())
}

/// A tick label: at most 4 significant decimals, trailing zeros dropped (`0.3`, not
/// `0.30000000000000004`).
fn tick(v: &f64) -> String {
    let s = format!("{v:.4}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s.is_empty() || s == "-" {
        "0".to_owned()
    } else {
        s.to_owned()
    }
}

fn bars_on<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
    y_label: &str,
    categories: &[String],
    series: &[(String, Vec<f64>)],
) -> std::result::Result<(), String> {
    let e = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    root.fill(&WHITE).map_err(e)?;
    let max = series
        .iter()
        .flat_map(|(_, v)| v.iter().copied())
        .filter(|v| v.is_finite())
        .fold(0.0f64, f64::max);
    // Headroom above the tallest bar for the legend (upper right), a line per series.
    let headroom = 1.1 + 0.055 * series.len() as f64;
    let top = if max > 0.0 { max * headroom } else { 1.0 };
    let n = categories.len().max(1) as f64;
    let mut chart = ChartBuilder::on(root)
        .caption(title, (FONT, 22))
        .margin(14)
        .x_label_area_size(48)
        .y_label_area_size(64)
        .build_cartesian_2d(0.0..n, 0.0..top)
        .map_err(e)?;
    chart
        .configure_mesh()
        .disable_x_mesh()
        .disable_x_axis()
        .y_desc(y_label)
        .y_labels(8)
        .max_light_lines(1)
        .y_label_formatter(&tick)
        .label_style((FONT, 14))
        .axis_desc_style((FONT, 15))
        .draw()
        .map_err(e)?;
    let k = series.len().max(1) as f64;
    let bar = 0.8 / k;
    for (si, (label, values)) in series.iter().enumerate() {
        let color = PALETTE[si % PALETTE.len()];
        chart
            .draw_series(values.iter().enumerate().map(|(ci, &v)| {
                let x0 = ci as f64 + 0.1 + si as f64 * bar;
                let v = if v.is_finite() { v.max(0.0) } else { 0.0 };
                Rectangle::new([(x0, 0.0), (x0 + bar * 0.92, v)], color.filled())
            }))
            .map_err(e)?
            .label(label.as_str())
            .legend(move |(x, y)| Rectangle::new([(x, y - 6), (x + 12, y + 6)], color.filled()));
    }
    // Category names under their groups, in pixels below the axis.
    let style = TextStyle::from((FONT, 14).into_font()).color(&BLACK).pos(
        plotters::style::text_anchor::Pos::new(
            plotters::style::text_anchor::HPos::Center,
            plotters::style::text_anchor::VPos::Top,
        ),
    );
    for (ci, name) in categories.iter().enumerate() {
        let (px, py) = chart.backend_coord(&(ci as f64 + 0.5, 0.0));
        root.draw(&Text::new(name.as_str(), (px, py + 8), style.clone()))
            .map_err(e)?;
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .label_font((FONT, 14))
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK.mix(0.4))
        .draw()
        .map_err(e)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    #[test]
    fn ticks_are_short() {
        assert_eq!(super::tick(&0.300_000_000_000_000_04), "0.3");
        assert_eq!(super::tick(&120.0), "120");
        assert_eq!(super::tick(&0.0), "0");
        assert_eq!(super::tick(&0.125), "0.125");
    }
}
