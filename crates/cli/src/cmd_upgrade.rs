//! `crowdfit upgrade`: rewrite a graph of an earlier schema in the current one.

use std::path::PathBuf;

use anyhow::Result;

/// Rewrite a graph artifact made by an earlier crowdfit in this one's schema.
///
/// The runtime reads graphs of the previous schema version and migrates them on load
/// (docs/formats.md, "Compatibility"); `upgrade` does the same once, on disk, so the file
/// loads without migrating. The representatives, weights and every parameter are kept:
/// the upgraded graph fits exactly as the old crowdfit fitted the old file.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The graph artifact to upgrade (`graph.bin` of an earlier crowdfit).
    pub input: PathBuf,
    /// Where to write the upgraded graph (not the input itself).
    #[arg(long)]
    pub out: PathBuf,
}

pub fn run(a: Args) -> Result<()> {
    let u = crowdfit_pipeline::upgrade::upgrade_graph(&a.input, &a.out)?;
    if u.from == u.to {
        crate::say!(
            "upgrade: {} was already schema {}; copied to {}",
            a.input.display(),
            u.to,
            a.out.display()
        );
    } else {
        crate::say!(
            "upgrade: {} from schema {} to {}; wrote {}",
            a.input.display(),
            u.from,
            u.to,
            a.out.display()
        );
    }
    Ok(())
}
