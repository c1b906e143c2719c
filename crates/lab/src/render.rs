//! Pictures of the maps, in the style of the paper's Figures 5 and 6: per action and
//! stimulus type, the stimuli map as a heat map over the region of influence, the subject
//! as an arrow along its heading (up), the region's ellipse, the validity circles, a
//! colour bar and a metre scale.

use std::path::{Path, PathBuf};

use crowdfit_extract::StimKind;
use crowdfit_maps::Maps;
use plotters::prelude::*;

use crate::plot::{FONT, draw_err, register_font, save_png};
use crowdfit_pipeline::Result;

const TITLE_PX: u32 = 30;
const PANEL_PX: u32 = 120;
const FOOT_PX: u32 = 44;

/// White → yellow → red → dark red for t in [0, 1].
fn heat(t: f64) -> [u8; 3] {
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

/// Writes `map_<action>_<type>.png` for every action with examples into `dir`, `scale`
/// pixels per map cell; returns the paths.
pub fn render_maps(m: &Maps, dir: &Path, scale: usize) -> Result<Vec<PathBuf>> {
    register_font();
    crowdfit_pipeline::create_dir(dir)?;
    let scale = scale.max(1);
    let mut files = Vec::new();
    for (id, am) in m.per_action.iter().enumerate() {
        if am.examples == 0 {
            continue;
        }
        for kind in StimKind::ALL {
            let path = dir.join(format!(
                "map_{}_{}.png",
                m.actions.name(id as u16),
                kind.name()
            ));
            render_one(m, id, kind, scale, &path)?;
            files.push(path);
        }
    }
    Ok(files)
}

fn render_one(m: &Maps, id: usize, kind: StimKind, scale: usize, path: &Path) -> Result<()> {
    let g = m.grid;
    let am = &m.per_action[id];
    let (mw, mh) = (g.cells_x as usize * scale, g.cells_y as usize * scale);
    let (w, h) = (mw as u32 + PANEL_PX, TITLE_PX + mh as u32 + FOOT_PX);
    let mut rgb = vec![255u8; (w * h * 3) as usize];
    let put = |rgb: &mut [u8], x: usize, y: usize, c: [u8; 3]| {
        let i = (y * w as usize + x) * 3;
        rgb[i..i + 3].copy_from_slice(&c);
    };
    // The heat map (square root of the share of the maximum, so faint influence shows).
    let vals = &am.stimuli[kind.index()].values;
    let max = vals.iter().copied().fold(0.0f32, f32::max).max(1e-12);
    for py in 0..mh {
        for px in 0..mw {
            let cx = px / scale;
            let cy = g.cells_y as usize - 1 - py / scale;
            let v = vals
                .get(cy * g.cells_x as usize + cx)
                .copied()
                .unwrap_or(0.0);
            put(
                &mut rgb,
                px,
                TITLE_PX as usize + py,
                heat(f64::from(v / max).sqrt()),
            );
        }
    }
    // The colour bar: share of the maximum, 1 at the top.
    let (bx0, bx1) = (mw + 18, mw + 34);
    let (by0, by1) = (TITLE_PX as usize + 20, TITLE_PX as usize + mh.min(320) - 10);
    for y in by0..by1 {
        let share = 1.0 - (y - by0) as f64 / (by1 - by0 - 1) as f64;
        for x in bx0..bx1 {
            put(&mut rgb, x, y, heat(share.sqrt()));
        }
    }
    {
        let root = BitMapBackend::with_buffer(&mut rgb, (w, h)).into_drawing_area();
        let err = |e: DrawingAreaErrorKind<_>| draw_err(path)(e.to_string());
        let to_px = |x: f64, y: f64| -> (i32, i32) {
            (
                ((x + g.half_x_m) / (2.0 * g.half_x_m) * mw as f64).round() as i32,
                (TITLE_PX as f64 + (g.half_y_m - y) / (2.0 * g.half_y_m) * mh as f64).round()
                    as i32,
            )
        };
        let px_per_m = mw as f64 / (2.0 * g.half_x_m);
        let grey = RGBColor(150, 150, 150);
        // The region of influence.
        let ellipse: Vec<(i32, i32)> = (0..=96)
            .map(|k| {
                let a = k as f64 / 96.0 * std::f64::consts::TAU;
                to_px(g.half_x_m * a.cos(), g.half_y_m * a.sin())
            })
            .collect();
        root.draw(&PathElement::new(ellipse, grey.stroke_width(scale as u32)))
            .map_err(err)?;
        // The validity circles.
        if let Some(circles) = &am.validity[kind.index()] {
            for c in circles {
                let r = (c.radius_m * px_per_m).round() as i32;
                root.draw(&Circle::new(
                    to_px(c.centre[0], c.centre[1]),
                    r,
                    RGBColor(30, 80, 220).stroke_width(2 * scale as u32),
                ))
                .map_err(err)?;
            }
        }
        // The subject: an arrow along +y.
        let (cx, cy) = to_px(0.0, 0.0);
        let len = (0.45 * px_per_m).round() as i32;
        let (tip, wing) = ((cx, cy - len), (len as f64 * 0.3) as i32);
        let arrow = BLACK.stroke_width(2 * scale as u32);
        for seg in [
            [(cx, cy + (len as f64 * 0.4) as i32), tip],
            [tip, (tip.0 - wing, tip.1 + wing)],
            [tip, (tip.0 + wing, tip.1 + wing)],
        ] {
            root.draw(&PathElement::new(seg.to_vec(), arrow))
                .map_err(err)?;
        }
        root.draw(&Rectangle::new(
            [(cx - 2, cy - 2), (cx + 2, cy + 2)],
            RED.filled(),
        ))
        .map_err(err)?;
        // Title, colour-bar ticks and the metre scale.
        let text = |s: &str, at: (i32, i32), size: u32| Text::new(s.to_owned(), at, (FONT, size));
        root.draw(&text(
            &format!("{} / {}", m.actions.name(id as u16), kind.name()),
            (6, 6),
            17,
        ))
        .map_err(err)?;
        root.draw(&text("influence", (bx0 as i32 - 4, by0 as i32 - 18), 12))
            .map_err(err)?;
        for share in [1.0, 0.5, 0.25, 0.1, 0.0f64] {
            let y = by0 as f64 + (1.0 - share) * (by1 - by0 - 1) as f64;
            root.draw(&PathElement::new(
                vec![(bx1 as i32, y as i32), (bx1 as i32 + 4, y as i32)],
                BLACK,
            ))
            .map_err(err)?;
            root.draw(&text(
                &format!("{share}"),
                (bx1 as i32 + 7, y as i32 - 6),
                12,
            ))
            .map_err(err)?;
        }
        for (k, line) in ["share of", "the largest"].iter().enumerate() {
            root.draw(&text(
                line,
                (bx0 as i32 - 4, by1 as i32 + 6 + 14 * k as i32),
                12,
            ))
            .map_err(err)?;
        }
        let y = (TITLE_PX as usize + mh + 16) as i32;
        let one_m = px_per_m.round() as i32;
        root.draw(&PathElement::new(
            vec![(10, y), (10 + one_m, y)],
            BLACK.stroke_width(3),
        ))
        .map_err(err)?;
        for x in [10, 10 + one_m] {
            root.draw(&PathElement::new(vec![(x, y - 5), (x, y + 5)], BLACK))
                .map_err(err)?;
        }
        root.draw(&text("1 m", (18 + one_m, y - 7), 13))
            .map_err(err)?;
        root.present().map_err(err)?;
    }
    save_png(path, w, h, &rgb)
}
