//! `crowdfit extract`: scenes to the examples artifact (paper §4.1).

use std::path::{Path, PathBuf};

use anyhow::Result;
use crowdfit_extract::{ExamplesBody, ExtractParams, Region, extract};
use crowdfit_traj::HeadingParams;

use crate::inputs::{ReadOptions, load_scene};
use crate::stage;

/// Example-extraction parameters (SPEC defaults).
#[derive(Debug, Clone, clap::Args)]
pub struct ExtractFlags {
    /// Horizon Δ in frames: an example's transition is (tag at t, tag at t+Δ).
    #[arg(long, default_value_t = 25)]
    pub delta_frames: u32,
    /// History δ in frames: trajectories cover [t-δ, t].
    #[arg(long, default_value_t = 12)]
    pub history_frames: u32,
    /// Sample the history every this many frames (t included).
    #[arg(long, default_value_t = 3)]
    pub stride_frames: u32,
    /// Half-width (across, x) of the elliptical region of influence, metres.
    #[arg(long, default_value_t = 1.75)]
    pub region_half_x_m: f64,
    /// Half-length (along the heading, y) of the region of influence, metres.
    #[arg(long, default_value_t = 3.5)]
    pub region_half_y_m: f64,
    /// Headings come from the displacement over this many frames.
    #[arg(long, default_value_t = 6)]
    pub heading_window_frames: usize,
    /// Below this speed a person is standing and keeps its heading, m/s.
    #[arg(long, default_value_t = 0.2)]
    pub heading_min_speed_mps: f64,
    /// Frames per second of CSV inputs.
    #[arg(long, default_value_t = 25.0)]
    pub fps: f64,
}

impl ExtractFlags {
    pub fn params(&self) -> ExtractParams {
        ExtractParams {
            delta_frames: self.delta_frames,
            history_frames: self.history_frames,
            stride_frames: self.stride_frames,
            region: Region {
                half_x_m: self.region_half_x_m,
                half_y_m: self.region_half_y_m,
            },
            heading: HeadingParams {
                window_frames: self.heading_window_frames,
                min_speed_mps: self.heading_min_speed_mps,
            },
        }
    }
}

/// Extract training examples from annotated scenes (CSV or scene artifacts).
///
/// Several inputs are several videos: each is its own scene (nobody in one is a stimulus
/// in another) and their examples are pooled. Prints the examples per transition. The
/// output is rewritten only when an input or a parameter changed.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Annotated scenes: .csv or scene .bin.
    #[arg(required = true)]
    pub scenes: Vec<PathBuf>,
    #[command(flatten)]
    pub flags: ExtractFlags,
    /// Recompute even when the output is up to date.
    #[arg(long)]
    pub force: bool,
    /// Output examples artifact.
    #[arg(long)]
    pub out: PathBuf,
}

/// Runs the extract stage over `scenes` into `out`.
pub fn stage(
    scenes: &[PathBuf],
    flags: &ExtractFlags,
    out: &Path,
    force: bool,
) -> Result<stage::Outcome> {
    let params = flags.params();
    params.validate()?;
    let mut described = params.describe();
    described.push(("csv_fps", flags.fps.to_string()));
    let mut prov = stage::provenance("extract", &described);
    for s in scenes {
        let name = s
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        prov = prov.input(&name, stage::input_digest(s)?);
    }
    stage::run::<ExamplesBody>("extract", out, prov, force, |bar| {
        let opts = ReadOptions {
            fps: flags.fps,
            ..ReadOptions::default()
        };
        let mut loaded = Vec::new();
        for s in scenes {
            bar.set_message(format!("reading {}", s.display()));
            loaded.push(load_scene(s, &opts)?.scene);
        }
        bar.set_message("extracting examples");
        let refs: Vec<_> = loaded.iter().collect();
        Ok(extract(&refs, &params)?)
    })
}

pub fn run(a: Args) -> Result<()> {
    stage(&a.scenes, &a.flags, &a.out, a.force)?;
    let body: crowdfit_artifact::Artifact<ExamplesBody> = crowdfit_artifact::read(&a.out)?;
    print!("{}", summary(&body.body));
    Ok(())
}

/// Examples per transition, as a table.
pub fn summary(b: &ExamplesBody) -> String {
    use std::fmt::Write as _;
    let mut s = String::new();
    let counts = b.transition_counts();
    let _ = writeln!(
        s,
        "{} examples from {} scene(s), {} transitions ({} samples per trajectory)",
        b.examples.len(),
        b.scenes.len(),
        counts.len(),
        b.params.samples()
    );
    let _ = writeln!(s, "{:<16} {:<16} {:>9}", "from", "to", "examples");
    for ((f, t), n) in &counts {
        let _ = writeln!(
            s,
            "{:<16} {:<16} {:>9}",
            b.actions.name(*f),
            b.actions.name(*t),
            n
        );
    }
    s
}
