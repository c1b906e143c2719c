//! `crowdfit calibration`: do the graph's decision probabilities match the truth?

use std::path::PathBuf;

use anyhow::Result;
use crowdfit_pipeline::fit::{calibration, scoring_mode};
use crowdfit_pipeline::inputs::scene_at;
use crowdfit_pipeline::runtime::{FitterParams, Graph};

/// Compare the graph's decision probabilities with true transition frequencies.
///
/// Every example of an annotated scene (every `--step`-th) that leaves `--from` is scored
/// as a decision every Δ frames would be (the fitter's own candidate scores: validity,
/// kernel-sum scores of the out-edges, W_none, the continuation refusal and the `none`
/// floor, normalised); the mean predicted probability of each target is printed beside
/// the share of those examples that truly went there. Equal columns mean the scores of
/// different edges are on one scale.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Graph artifact.
    #[arg(long)]
    pub graph: PathBuf,
    /// An annotated scene (ideally held out from training).
    #[arg(long)]
    pub truth: PathBuf,
    /// The source action.
    #[arg(long, default_value = "none")]
    pub from: String,
    /// Use every this many examples.
    #[arg(long, default_value_t = 3)]
    pub step: usize,
    /// W_none, as `fit --none-weight`.
    #[arg(long, default_value_t = FitterParams::default().none_weight)]
    pub none_weight: f64,
}

pub fn run(a: Args) -> Result<()> {
    let g = Graph::load(&a.graph)?;
    let scene = scene_at(&a.truth, g.fps())?;
    let params = FitterParams::default().with_none_weight(a.none_weight);
    let progress = crate::progress::Progress::default();
    crowdfit_pipeline::Observer::begin(&progress, "calibration");
    let r = calibration(&g, &scene, &a.from, a.step, params, &progress);
    crowdfit_pipeline::Observer::end(&progress);
    let r = r?;
    print!("{}", r.text(&scoring_mode(&g)));
    Ok(())
}
