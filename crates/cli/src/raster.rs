//! A small RGB canvas with the few primitives the pictures need, saved as PNG.

use std::path::Path;

use anyhow::{Context, Result};

pub type Rgb = [u8; 3];

pub const BLACK: Rgb = [0, 0, 0];
pub const GREY: Rgb = [150, 150, 150];
pub const BLUE: Rgb = [30, 80, 220];
pub const RED: Rgb = [200, 20, 20];

#[derive(Debug, Clone)]
pub struct Canvas {
    pub w: usize,
    pub h: usize,
    px: Vec<u8>,
}

impl Canvas {
    pub fn new(w: usize, h: usize, bg: Rgb) -> Self {
        let mut px = Vec::with_capacity(w * h * 3);
        for _ in 0..w * h {
            px.extend_from_slice(&bg);
        }
        Self { w, h, px }
    }

    pub fn set(&mut self, x: i64, y: i64, c: Rgb) {
        if x >= 0 && y >= 0 && (x as usize) < self.w && (y as usize) < self.h {
            let i = (y as usize * self.w + x as usize) * 3;
            self.px[i..i + 3].copy_from_slice(&c);
        }
    }

    pub fn fill_rect(&mut self, x0: i64, y0: i64, x1: i64, y1: i64, c: Rgb) {
        for y in y0.min(y1)..=y0.max(y1) {
            for x in x0.min(x1)..=x0.max(x1) {
                self.set(x, y, c);
            }
        }
    }

    /// A line of the given thickness (pixels), by dense sampling.
    pub fn line(&mut self, a: (f64, f64), b: (f64, f64), thick: i64, c: Rgb) {
        let n = ((b.0 - a.0).abs().max((b.1 - a.1).abs()) * 2.0)
            .ceil()
            .max(1.0) as usize;
        for i in 0..=n {
            let t = i as f64 / n as f64;
            let x = (a.0 + (b.0 - a.0) * t).round() as i64;
            let y = (a.1 + (b.1 - a.1) * t).round() as i64;
            let r = thick / 2;
            self.fill_rect(x - r, y - r, x - r + thick - 1, y - r + thick - 1, c);
        }
    }

    /// An ellipse outline centred at `c` with radii `rx`, `ry`.
    pub fn ellipse(&mut self, c: (f64, f64), rx: f64, ry: f64, thick: i64, col: Rgb) {
        let n = ((rx + ry) * 4.0).ceil().max(16.0) as usize;
        let mut prev = (c.0 + rx, c.1);
        for i in 1..=n {
            let a = std::f64::consts::TAU * i as f64 / n as f64;
            let p = (c.0 + rx * a.cos(), c.1 + ry * a.sin());
            self.line(prev, p, thick, col);
            prev = p;
        }
    }

    /// Draws `text` with the built-in 3×5 font, top-left at (x, y), `scale` pixels a dot.
    pub fn text(&mut self, x: i64, y: i64, text: &str, scale: i64, c: Rgb) {
        let mut cx = x;
        for ch in text.chars() {
            let glyph = crate::font::glyph(ch);
            for (row, bits) in glyph.iter().enumerate() {
                for col in 0..3 {
                    if bits & (0b100 >> col) != 0 {
                        let px = cx + col * scale;
                        let py = y + row as i64 * scale;
                        self.fill_rect(px, py, px + scale - 1, py + scale - 1, c);
                    }
                }
            }
            cx += 4 * scale;
        }
    }

    /// Width in pixels of `text` drawn at `scale`.
    pub fn text_width(text: &str, scale: i64) -> i64 {
        text.chars().count() as i64 * 4 * scale - scale
    }

    /// Encodes as PNG and writes atomically.
    pub fn save(&self, path: &Path) -> Result<()> {
        let mut bytes = Vec::new();
        {
            let mut enc = png::Encoder::new(&mut bytes, self.w as u32, self.h as u32);
            enc.set_color(png::ColorType::Rgb);
            enc.set_depth(png::BitDepth::Eight);
            let mut writer = enc.write_header().context("encoding PNG")?;
            writer.write_image_data(&self.px).context("encoding PNG")?;
        }
        crowdfit_artifact::write_atomic(path, &bytes)?;
        Ok(())
    }
}

/// White → yellow → red → dark red for t in [0, 1].
pub fn heat(t: f64) -> Rgb {
    let t = t.clamp(0.0, 1.0);
    let lerp = |a: f64, b: f64, s: f64| (a + (b - a) * s).round() as u8;
    if t < 0.4 {
        let s = t / 0.4;
        [255, 255, lerp(255.0, 60.0, s)]
    } else if t < 0.8 {
        let s = (t - 0.4) / 0.4;
        [255, lerp(255.0, 40.0, s), lerp(60.0, 20.0, s)]
    } else {
        let s = (t - 0.8) / 0.2;
        [lerp(255.0, 150.0, s), lerp(40.0, 0.0, s), 20]
    }
}
