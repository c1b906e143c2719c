//! `crowdfit render`: pictures of artifacts.

use std::path::PathBuf;

use anyhow::Result;
use crowdfit_pipeline::artifact::Artifact;
use crowdfit_pipeline::maps::MapsBody;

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
    /// red = most, with a colour bar), the subject as an arrow at the centre pointing along
    /// its heading (up), the region's ellipse in grey, the validity circles in blue and a
    /// 1 m scale.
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
            let m: Artifact<MapsBody> = crowdfit_pipeline::artifact::read(&maps)?;
            let files = crowdfit_pipeline::render::render_maps(&m.body.maps, &out, scale)?;
            eprintln!("wrote {} images to {}", files.len(), out.display());
            Ok(())
        }
    }
}
