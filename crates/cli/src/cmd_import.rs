//! `crowdfit import`: any supported trajectory file to a scene artifact or annotated CSV.

use std::path::PathBuf;

use anyhow::{Context, Result};
use crowdfit_artifact::Artifact;
use crowdfit_traj::{PxToM, SceneBody, write_csv};

use crate::inputs::{Format, ReadOptions, import_provenance, load_scene};

/// Import trajectories (annotated CSV, UCY .vsp, ETH obsmat.txt) into a scene.
///
/// The output kind follows OUT's extension: `.bin` writes a scene artifact (with its
/// provenance and import report), `.csv` writes annotated CSV.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Input file.
    pub input: PathBuf,
    /// Input format; guessed from the name when absent (.csv, .vsp, obsmat*, .bin).
    #[arg(long, value_enum)]
    pub format: Option<Format>,
    /// Group file to attach: one group per line, member ids separated by spaces.
    #[arg(long)]
    pub groups: Option<PathBuf>,
    /// Frames per second of the scene (CSV), or to resample to (vsp, ETH).
    #[arg(long, default_value_t = 25.0)]
    pub fps: f64,
    /// Pixel-to-metre conversion for .vsp: a preset (trajnet, trajnetpp, px) or four
    /// numbers `ax,bx,ay,by` meaning X = ax·x + bx, Y = ay·y + by.
    #[arg(long, default_value = "trajnet", value_parser = PxToM::parse)]
    pub px_to_m: PxToM,
    /// Gaps inside a track of at most this many frames are interpolated; longer ones
    /// split the track (the later piece gets id `ID~2`).
    #[arg(long, default_value_t = 25)]
    pub max_gap_frames: i64,
    /// Output file: `.bin` (scene artifact) or `.csv`.
    #[arg(long)]
    pub out: PathBuf,
}

pub fn run(a: Args) -> Result<()> {
    let opts = ReadOptions {
        format: a.format,
        fps: a.fps,
        px_to_m: a.px_to_m,
        max_gap_frames: a.max_gap_frames,
        groups: a.groups.clone(),
    };
    let loaded = load_scene(&a.input, &opts)?;
    let ext = a
        .out
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase());
    match ext.as_deref() {
        Some("csv") => write_csv(&a.out, &loaded.scene, None)?,
        Some("bin") => {
            let provenance = import_provenance(&a.input, &opts, loaded.format, loaded.digest)?;
            let artifact = Artifact {
                provenance,
                body: SceneBody {
                    scene: loaded.scene.clone(),
                    report: loaded.report.clone(),
                },
            };
            crowdfit_artifact::write(&a.out, &artifact)
                .with_context(|| format!("writing {}", a.out.display()))?;
        }
        _ => anyhow::bail!(
            "{}: output must end in .bin (scene artifact) or .csv (annotated CSV)",
            a.out.display()
        ),
    }
    let s = &loaded.scene;
    let (f0, f1) = s.frame_range();
    eprintln!(
        "imported {} ({:?}): {} people, {} POIs, {} groups, frames {f0}..{f1} at {} fps",
        a.input.display(),
        loaded.format,
        s.people.len(),
        s.pois.len(),
        s.groups.len(),
        s.fps
    );
    eprintln!("import report: {}", loaded.report);
    eprintln!("wrote {}", a.out.display());
    Ok(())
}
