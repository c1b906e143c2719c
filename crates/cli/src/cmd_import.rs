//! `crowdfit import`: any supported trajectory file to a scene artifact or annotated CSV.

use std::path::PathBuf;

use anyhow::Result;
use crowdfit_pipeline::inputs::{self, Format};
use crowdfit_pipeline::params::ImportParams;
use crowdfit_pipeline::traj::PxToM;

fn d() -> ImportParams {
    ImportParams::default()
}

crate::flags::library_values!(
    /// Input formats: the pipeline's [`Format`].
    FormatArg(Format)
);

impl FormatArg {
    /// The pipeline's format.
    pub fn format(self) -> Format {
        self.0
    }
}

/// Import trajectories (annotated CSV, UCY .vsp, ETH obsmat.txt, JuPedSim SQLite,
/// TrajNet++ ndjson, Vadere postvis.traj, and in pixels a CVAT video XML export or
/// MOTChallenge text) into a scene, or convert between formats.
///
/// Pixel formats reach the ground through the camera's homography (`--homography
/// H.txt`): each box's foot, the bottom centre, is mapped to metres. `--fps` is then the
/// video's frame rate (the formats carry none). docs/own-video.md walks through it.
///
/// The output kind follows OUT's extension: `.bin` writes a scene artifact (with its
/// provenance and import report); `.csv`, `.ndjson`, `.sqlite` or `.db` write tracks in
/// that format; `-` writes CSV to stdout. docs/formats.md says what each format keeps.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Input file (`-`: CSV, or --format ndjson, from stdin).
    pub input: PathBuf,
    /// Input format; guessed from the name when absent (.csv, .vsp, obsmat*, .bin,
    /// .sqlite/.db, .ndjson, .traj, .xml, gt.txt/det.txt), else from the content (MOT
    /// text, CVAT XML).
    #[arg(long, value_enum)]
    pub format: Option<FormatArg>,
    /// POIs to add, a CSV file with columns `id,x,y` (metres): for inputs that carry none
    /// (vsp, obsmat, ndjson, SQLite, Vadere).
    #[arg(long, value_name = "FILE")]
    pub pois: Option<PathBuf>,
    /// Video frame rate that an obsmat or ndjson file's frame numbers count (default:
    /// inferred from the usual frame step: 2.5 annotations per second). For the pixel
    /// formats, the video's rate when the tracks are to be at another --fps (default:
    /// --fps).
    #[arg(long, value_name = "FPS")]
    pub source_fps: Option<f64>,
    /// The output's format, whatever its name (default: from the name; CSV for `-`).
    #[arg(long, value_enum, value_name = "FORMAT")]
    pub out_format: Option<crate::flags::OutFormatArg>,
    /// Group file to attach: one group per line, member ids separated by spaces.
    #[arg(long)]
    pub groups: Option<PathBuf>,
    /// Frames per second of the scene (CSV), or to resample to (vsp, ETH).
    #[arg(long, default_value_t = d().fps)]
    pub fps: f64,
    /// Pixel-to-metre conversion for .vsp: a preset (trajnet, trajnetpp, px) or four
    /// numbers `ax,bx,ay,by` meaning X = ax·x + bx, Y = ay·y + by.
    #[arg(long, default_value = "trajnet", value_parser = PxToM::parse)]
    pub px_to_m: PxToM,
    /// Gaps inside a track of at most this many frames are interpolated; longer ones
    /// split the track (the later piece gets id `ID~2`).
    #[arg(long, default_value_t = d().max_gap_frames)]
    pub max_gap_frames: i64,
    /// Output file: `.bin` (scene artifact), `.csv`, `.ndjson`, `.sqlite`/`.db`, or `-`
    /// for CSV on stdout.
    #[arg(long)]
    pub out: PathBuf,
    #[command(flatten)]
    pub pixels: crate::flags::PixelFlags,
}

pub fn run(a: Args) -> Result<()> {
    let sources = inputs::source_files(&a.input);
    let mut read: Vec<_> = sources.iter().map(|p| ("INPUT", p.as_path())).collect();
    read.extend(a.pois.as_deref().map(|p| ("--pois", p)));
    let files = a.pixels.files();
    read.extend(files.named());
    read.extend(a.groups.as_deref().map(|p| ("--groups", p)));
    let outs = inputs::scene_outputs(
        "--out",
        &a.out,
        a.out_format.map(crate::flags::OutFormatArg::format),
    );
    inputs::check_outputs(&read, &inputs::named(&outs))?;
    let p = ImportParams {
        format: a.format.map(FormatArg::format),
        fps: a.fps,
        px_to_m: a.px_to_m,
        max_gap_frames: a.max_gap_frames,
        source_fps: a.source_fps,
        pixels: a.pixels.params()?,
    };
    if let Some(f) = a.source_fps
        && !(f > 0.0 && f.is_finite())
    {
        anyhow::bail!("--source-fps must be a positive number of frames per second, found {f}");
    }
    let loaded = inputs::import_with(
        &a.input,
        &p,
        a.groups.as_deref(),
        a.pois.as_deref(),
        a.out_format.map(crate::flags::OutFormatArg::format),
        &a.out,
    )?;
    let s = &loaded.scene;
    let (f0, f1) = s.frame_range();
    crate::say!(
        "imported {} ({}): {}, {}, {}, frames {f0}..{f1} at {} fps",
        a.input.display(),
        loaded.format.description(),
        crowdfit_pipeline::count(s.people.len(), "person", "people"),
        crowdfit_pipeline::count(s.pois.len(), "POI", "POIs"),
        crowdfit_pipeline::count(s.groups.len(), "group", "groups"),
        s.fps
    );
    crate::say!("import report: {}", loaded.report);
    for n in &loaded.notes {
        crate::say!("{n}");
    }
    if loaded.format.pixels() {
        let st = s.action_stats();
        let per: Vec<String> = (1..st.actions.len())
            .filter(|&k| st.instances[k] > 0)
            .map(|k| format!("{} {}", st.actions.name(k as u16), st.instances[k]))
            .collect();
        if !per.is_empty() {
            crate::say!("action instances: {}", per.join(", "));
        }
    }
    if a.out != std::path::Path::new("-") {
        crate::say!("wrote {}", a.out.display());
    }
    Ok(())
}
