//! `crowdfit render`: pictures of artifacts.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use crowdfit_extract::StimKind;
use crowdfit_maps::{Maps, MapsBody};

use crate::raster::{BLACK, BLUE, Canvas, GREY, RED, heat};

/// Draw pictures of artifacts.
#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(subcommand)]
    pub what: What,
}

#[derive(Debug, clap::Subcommand)]
pub enum What {
    /// One PNG per action and stimulus type, in the style of the paper's Figures 5 and 6:
    /// the stimuli map as a heat map over the region of influence (white = no influence,
    /// red = most), the subject as an arrow at the centre pointing along its heading (up),
    /// the region's ellipse in grey and the validity circles in blue.
    Maps {
        /// Maps artifact made by `crowdfit maps`.
        maps: PathBuf,
        /// Output folder (created if needed).
        #[arg(long)]
        out: PathBuf,
        /// Pixels per map cell.
        #[arg(long, default_value_t = 1)]
        scale: usize,
    },
}

pub fn run(a: Args) -> Result<()> {
    match a.what {
        What::Maps { maps, out, scale } => {
            let m: crowdfit_artifact::Artifact<MapsBody> = crowdfit_artifact::read(&maps)?;
            let files = render_maps(&m.body.maps, &out, scale.max(1))?;
            eprintln!("wrote {} images to {}", files.len(), out.display());
            Ok(())
        }
    }
}

/// Writes `map_<action>_<type>.png` for every action with examples; returns the paths.
pub fn render_maps(m: &Maps, dir: &Path, scale: usize) -> Result<Vec<PathBuf>> {
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    let mut files = Vec::new();
    let g = m.grid;
    let (w, h) = (g.cells_x as usize * scale, g.cells_y as usize * scale);
    let to_px = |x: f64, y: f64| -> (f64, f64) {
        (
            (x + g.half_x_m) / (2.0 * g.half_x_m) * w as f64,
            (g.half_y_m - y) / (2.0 * g.half_y_m) * h as f64,
        )
    };
    let px_per_m = w as f64 / (2.0 * g.half_x_m);
    for (id, am) in m.per_action.iter().enumerate() {
        if am.examples == 0 {
            continue;
        }
        for kind in StimKind::ALL {
            let vals = &am.stimuli[kind.index()].values;
            let max = vals.iter().copied().fold(0.0f32, f32::max).max(1e-12);
            let mut c = Canvas::new(w, h, [255, 255, 255]);
            for py in 0..h {
                for px in 0..w {
                    let cx = px / scale;
                    let cy = g.cells_y as usize - 1 - py / scale;
                    let v = vals
                        .get(cy * g.cells_x as usize + cx)
                        .copied()
                        .unwrap_or(0.0);
                    // Square root so faint influence stays visible.
                    c.set(px as i64, py as i64, heat(f64::from(v / max).sqrt()));
                }
            }
            let centre = to_px(0.0, 0.0);
            c.ellipse(
                centre,
                w as f64 / 2.0 - 1.0,
                h as f64 / 2.0 - 1.0,
                scale as i64,
                GREY,
            );
            if let Some(circles) = &am.validity[kind.index()] {
                for k in circles {
                    let p = to_px(k.centre[0], k.centre[1]);
                    let r = k.radius_m * px_per_m;
                    c.ellipse(p, r, r, 2 * scale as i64, BLUE);
                }
            }
            // The subject: an arrow along +y.
            let len = 0.45 * px_per_m;
            let tip = (centre.0, centre.1 - len);
            let t = (2 * scale) as i64;
            c.line((centre.0, centre.1 + len * 0.4), tip, t, BLACK);
            c.line(tip, (tip.0 - len * 0.3, tip.1 + len * 0.35), t, BLACK);
            c.line(tip, (tip.0 + len * 0.3, tip.1 + len * 0.35), t, BLACK);
            c.fill_rect(
                centre.0 as i64 - 2,
                centre.1 as i64 - 2,
                centre.0 as i64 + 2,
                centre.1 as i64 + 2,
                RED,
            );
            let label = format!("{} {}", m.actions.name(id as u16), kind.name());
            c.text(4, 4, &label, 2, BLACK);
            let path = dir.join(format!(
                "map_{}_{}.png",
                m.actions.name(id as u16),
                kind.name()
            ));
            c.save(&path)?;
            files.push(path);
        }
    }
    Ok(files)
}
