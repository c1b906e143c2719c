//! `crowdfit maps`: examples to stimuli and validity maps (paper §4.2-4.3).

use std::path::{Path, PathBuf};

use anyhow::Result;
use crowdfit_extract::{ExamplesBody, StimKind};
use crowdfit_maps::{MapParams, Maps, MapsBody, build_maps};

use crate::stage;

/// Map parameters (SPEC defaults).
#[derive(Debug, Clone, clap::Args)]
pub struct MapFlags {
    /// Stimuli-map cells across (x) the region's bounding rectangle.
    #[arg(long, default_value_t = 200)]
    pub cells_x: u32,
    /// Stimuli-map cells along (y).
    #[arg(long, default_value_t = 400)]
    pub cells_y: u32,
    /// Size of the square Gaussian filter, cells.
    #[arg(long, default_value_t = 9)]
    pub kernel_cells: u32,
    /// Standard deviation of the Gaussian filter, cells.
    #[arg(long, default_value_t = 2.0)]
    pub sigma_cells: f64,
    /// Share of an action's examples a required circle must serve.
    #[arg(long, default_value_t = 0.95)]
    pub validity_threshold: f64,
    /// Every cell centre of a grid this fine (metres) grows a validity circle.
    #[arg(long, default_value_t = 0.1)]
    pub validity_cell_m: f64,
    /// Circles within this relative tolerance of the smallest radius form the region.
    #[arg(long, default_value_t = 0.1)]
    pub validity_tolerance: f64,
    /// At most this many circles per region.
    #[arg(long, default_value_t = 32)]
    pub max_circles: u32,
}

impl MapFlags {
    pub fn params(&self) -> MapParams {
        MapParams {
            cells_x: self.cells_x,
            cells_y: self.cells_y,
            kernel_cells: self.kernel_cells,
            sigma_cells: self.sigma_cells,
            validity_threshold: self.validity_threshold,
            validity_cell_m: self.validity_cell_m,
            validity_tolerance: self.validity_tolerance,
            max_circles: self.max_circles,
        }
    }
}

/// Build the stimuli maps and validity maps of every action from an examples artifact.
///
/// Prints which actions got a validity region (a place where a person or POI must be).
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Examples artifact made by `crowdfit extract`.
    pub examples: PathBuf,
    #[command(flatten)]
    pub flags: MapFlags,
    /// Recompute even when the output is up to date.
    #[arg(long)]
    pub force: bool,
    /// Output maps artifact.
    #[arg(long)]
    pub out: PathBuf,
}

/// Runs the maps stage.
pub fn stage(examples: &Path, flags: &MapFlags, out: &Path, force: bool) -> Result<stage::Outcome> {
    let params = flags.params();
    let prov = stage::provenance("maps", &params.describe())
        .input("examples", stage::input_digest(examples)?);
    stage::run::<MapsBody>("maps", out, prov, force, |bar| {
        bar.set_message(format!("reading {}", examples.display()));
        let ex: crowdfit_artifact::Artifact<ExamplesBody> = crowdfit_artifact::read(examples)?;
        bar.set_message("building stimuli and validity maps");
        Ok(MapsBody {
            maps: build_maps(&ex.body, &params)?,
        })
    })
}

pub fn run(a: Args) -> Result<()> {
    stage(&a.examples, &a.flags, &a.out, a.force)?;
    let m: crowdfit_artifact::Artifact<MapsBody> = crowdfit_artifact::read(&a.out)?;
    print!("{}", summary(&m.body.maps));
    Ok(())
}

/// Per action: examples, share with a person / POI, and the validity regions.
pub fn summary(m: &Maps) -> String {
    use std::fmt::Write as _;
    let mut s = String::new();
    let with = m
        .per_action
        .iter()
        .filter(|a| a.validity.iter().any(Option::is_some))
        .count();
    let _ = writeln!(
        s,
        "{} actions, {with} with a validity region",
        m.actions.len()
    );
    let _ = writeln!(
        s,
        "{:<16} {:>9} {:>8} {:>8}  validity regions",
        "action", "examples", "person%", "poi%"
    );
    for (id, am) in m.per_action.iter().enumerate() {
        let mut regions = Vec::new();
        for k in StimKind::ALL {
            if let Some(c) = &am.validity[k.index()] {
                let (mx, my) = c
                    .iter()
                    .fold((0.0, 0.0), |(x, y), c| (x + c.centre[0], y + c.centre[1]));
                let n = c.len() as f64;
                let side = if mx / n < -0.2 {
                    "left"
                } else if mx / n > 0.2 {
                    "right"
                } else if my / n < 0.0 {
                    "behind"
                } else {
                    "ahead"
                };
                regions.push(format!(
                    "{} {side} ({} circles, r {:.2} m, centre ({:.2}, {:.2}))",
                    k.name(),
                    c.len(),
                    c.first().map_or(0.0, |c| c.radius_m),
                    mx / n,
                    my / n
                ));
            }
        }
        let _ = writeln!(
            s,
            "{:<16} {:>9} {:>8.1} {:>8.1}  {}",
            m.actions.name(id as u16),
            am.examples,
            100.0 * am.share_with_kind[0],
            100.0 * am.share_with_kind[1],
            if regions.is_empty() {
                "-".to_owned()
            } else {
                regions.join("; ")
            }
        );
    }
    s
}
