//! `crowdfit demo`: the main job on the built-in default, end to end.

use std::path::PathBuf;

use anyhow::Result;
use crowdfit_lab::demo::{self, DemoConfig};
use crowdfit_pipeline::tune::TuneGrid;

use crate::flags::GridArg;
use crate::progress::Progress;

fn d() -> DemoConfig {
    DemoConfig::default()
}

/// Run the whole method on the built-in store-front scene and show what it made.
///
/// Generates a training store-front scene and a held-out one (another seed), a flock, an
/// example-based and a rule-based crowd; preprocesses the training scene into an action
/// graph, and again with the scoring parameters tuned by cross-validation on the training
/// scene alone (tuned/tune.md); fits the held-out scene with both graphs and with the two
/// random baselines (Table 1), sweeps W_none (Table 2), fits the crowds and, when the data folder is there, real
/// UCY and ETH trajectories (§6.3); writes artifacts, tagged CSVs, map pictures, plots and
/// report.md into DIR.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Output folder.
    #[arg(long, default_value_os_t = d().out)]
    pub out: PathBuf,
    /// Length of the training and held-out store-front scenes, seconds.
    #[arg(long, default_value_t = d().seconds)]
    pub seconds: f64,
    /// Length of the flock, example-based and rule-based crowds, seconds.
    #[arg(long, default_value_t = d().crowd_seconds)]
    pub crowd_seconds: f64,
    /// Seed of the training scene (the held-out one uses seed + 1, the crowds + 2, + 3, + 4).
    #[arg(long, default_value_t = d().seed)]
    pub seed: u64,
    /// Real data folder for §6.3 (UCY zara01 and ETH hotel are fitted when present).
    #[arg(long, default_value_os_t = d().data)]
    pub data: PathBuf,
    /// The grid the training scene is tuned over (docs/tuning.md).
    #[arg(long, value_enum, default_value_t = GridArg::Default)]
    pub grid: GridArg,
}

pub fn run(a: Args) -> Result<()> {
    let config = DemoConfig {
        out: a.out,
        seconds: a.seconds,
        crowd_seconds: a.crowd_seconds,
        seed: a.seed,
        data: a.data,
        tune_grid: match a.grid {
            GridArg::Default => TuneGrid::default(),
            GridArg::Tiny => TuneGrid::tiny(),
        },
    };
    let report = demo::run(&config, &Progress::default())?;
    print!("{}", report.summary_text());
    Ok(())
}
