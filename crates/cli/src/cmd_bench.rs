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
    /// Replay the paper's §6.2 experiments and large crowds, each beside a crowd
    /// simulator's own step.
    ///
    /// Rows: graphs from about 5k, 25k, 50k and 500k examples (the last: ten store-front
    /// videos pooled) with 6 to 40 agents and turnover for 3000 frames; the densest case
    /// through the code path of `crowdfit fit` (files in and out); 1,000, 10,000 and
    /// 100,000 agents in a large area, the 10,000 decided on a clock, and the 100,000 with
    /// Unreal Mass's levels of detail (100 full, 200 at 0.5 s, 300 at 1 s, the rest off).
    /// Every live row steps an ORCA crowd (dodgy_2d) and the fitter on it, interleaved,
    /// and reports the fitter's time over ORCA's, the same for the validity-checked
    /// random baseline, decisions and agent-frames per second, mean, late and worst
    /// frame, peak memory, graph size, the evidence table's hits, and over the first
    /// frames the exact query's time over the fitter's and the exhaustive reference's
    /// over the exact query's (and whether their tags agree). Each row is the median of
    /// --reps runs, with the range; every run starts with an empty evidence table.
    Scale {
        /// A CI-sized run (under a minute): the 5k graph, 250 frames, 1,000 agents at most.
        #[arg(long)]
        quick: bool,
        /// Runs of every row.
        #[arg(long, default_value_t = 3, value_parser = clap::value_parser!(u32).range(1..))]
        reps: u32,
        /// Leave out the 500k-example graph (its preprocessing takes the most memory).
        #[arg(long)]
        no_huge_graph: bool,
        /// Leave out the 100,000-agent crowd.
        #[arg(long)]
        no_100k: bool,
        /// Run only the rows whose name contains TEXT (to profile one, for example
        /// "100000 agents").
        #[arg(long, value_name = "TEXT")]
        only: Option<String>,
        /// Also write the table as CSV.
        #[arg(long)]
        csv: Option<PathBuf>,
    },
}

pub fn run(a: Args) -> Result<()> {
    let What::Scale {
        quick,
        reps,
        no_huge_graph,
        no_100k,
        only,
        csv,
    } = a.what;
    let options = crowdfit_lab::bench::ScaleOptions {
        quick,
        reps: reps as usize,
        huge_graph: !no_huge_graph,
        hundred_thousand: !no_100k,
        only,
    };
    let r = crowdfit_lab::bench::scale(&options, &Progress::default())?;
    print!("{}", r.markdown);
    if let Some(p) = csv {
        crowdfit_pipeline::artifact::write_atomic(&p, r.csv.as_bytes())?;
        crate::say!("wrote {}", p.display());
    }
    Ok(())
}
