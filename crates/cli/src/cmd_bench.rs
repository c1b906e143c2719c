//! `crowdfit bench scale`: the paper's §6.2 experiments and large crowds, measured.

use std::path::PathBuf;

use anyhow::Result;

use crate::progress::Progress;

/// Benchmarks.
#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(subcommand)]
    pub what: What,
}

#[derive(Debug, clap::Subcommand)]
pub enum What {
    /// Replay the paper's §6.2 experiments (3000 frames; graphs from about 5k, 25k and 50k
    /// examples; 6, 11, 20 and 40 agents in a small region) plus 1,000 and 10,000 agents in
    /// a large area, and report wall time, decisions/s, agent-frames/s, frame times, peak
    /// memory, graph size, and the ratio to the exhaustive reference query.
    Scale {
        /// A CI-sized run: fewer frames, no 10,000-agent crowd.
        #[arg(long)]
        quick: bool,
        /// Also write the table as CSV.
        #[arg(long)]
        csv: Option<PathBuf>,
    },
}

pub fn run(a: Args) -> Result<()> {
    let What::Scale { quick, csv } = a.what;
    let r = crowdfit_pipeline::bench::scale(quick, &Progress::default())?;
    print!("{}", r.markdown);
    if let Some(p) = csv {
        crowdfit_pipeline::artifact::write_atomic(&p, r.csv.as_bytes())?;
        crate::say!("wrote {}", p.display());
    }
    Ok(())
}
