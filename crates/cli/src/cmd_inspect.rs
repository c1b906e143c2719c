//! `crowdfit inspect`: header, provenance and a summary of any artifact (or CSV scene).

use std::path::PathBuf;

use anyhow::Result;

/// Print an artifact's header, provenance and a summary of its content.
///
/// Also accepts an annotated CSV, which is read as a scene and summarised.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// An artifact (.bin) or annotated CSV.
    pub file: PathBuf,
    /// Add the paper's Table 1 real-data columns beside the action table.
    #[arg(long)]
    pub paper: bool,
}

pub fn run(a: Args) -> Result<()> {
    print!("{}", crowdfit_pipeline::summary::inspect(&a.file, a.paper)?);
    Ok(())
}
