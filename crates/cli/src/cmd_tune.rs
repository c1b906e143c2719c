//! `crowdfit tune`: choose the scoring parameters by cross-validation on training inputs.

use std::path::PathBuf;

use anyhow::Result;
use crowdfit_pipeline::tune;

use crate::flags::{PreprocessFlags, TuneFlags};
use crate::progress::Progress;

/// Choose the scoring parameters by cross-validation on the training inputs alone.
///
/// Folds: with two or more inputs each input (one video) is held out in turn; with one,
/// its tracks are cut into --folds blocks of whole tracks by start time. Each fold's
/// examples, maps and clusterings are cached stage artifacts under DIR/folds, and the
/// finished result is kept in DIR/tune.json: a rerun with unchanged inputs and options
/// fits nothing. Stage 1 tries every combination of similarity mode, stimulus weights,
/// kernel floor and power; stage 2 tries W_none × minimal length at stage 1's best
/// (docs/tuning.md). A candidate's score, lower is better, is TV / 0.08 + mean length
/// error / 0.15 + thin-air / 0.01 + |ln instance ratio| / ln 1.25 of its held-out fits
/// pooled over the folds. The base setting (the flags below) is left only for a
/// candidate better by more than one standard error of their paired per-fold difference.
///
/// Writes DIR/tune.md (every candidate's fold scores, their spread and the choice),
/// DIR/tune.csv and DIR/tune.png (and .svg). `crowdfit preprocess --tune` does the same
/// and then builds the tuned graph.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Annotated training inputs: CSV (with a `target` column for the thin-air test of
    /// the named target) or scene artifacts.
    #[arg(required = true)]
    pub inputs: Vec<PathBuf>,
    /// Output folder.
    #[arg(long)]
    pub out: PathBuf,
    #[command(flatten)]
    pub tuning: TuneFlags,
    /// Base values of everything (the tuned choices' base values only matter to stage 1's
    /// W_none and minimal length).
    #[command(flatten)]
    pub flags: PreprocessFlags,
    /// Recompute the fold artifacts and every fit.
    #[arg(long)]
    pub force: bool,
}

pub fn run(a: Args) -> Result<()> {
    let read: Vec<_> = a.inputs.iter().map(|p| ("INPUTS", p.as_path())).collect();
    crowdfit_pipeline::inputs::check_outputs(&read, &[("--out", &a.out)])?;
    let o = a.tuning.options(a.flags.options()?)?;
    let r = tune::tune(&a.inputs, &o, &a.out, a.force, &Progress::default())?;
    let files = crowdfit_lab::chart::write_tune_report(&r, &a.out)?;
    print!("{}", r.chosen_text());
    crate::say!(
        "tune: {} candidates on {} folds in {:.1} s on {} threads; chose #{} ({}); wrote {}",
        r.scored.len(),
        r.folds.len(),
        r.seconds,
        r.threads,
        r.chosen + 1,
        r.chosen().candidate.label(),
        files
            .iter()
            .map(|p| p.display().to_string())
            .collect::<Vec<_>>()
            .join(", ")
    );
    Ok(())
}
