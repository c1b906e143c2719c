//! `crowdfit calibration`: do the graph's decision probabilities match the truth?

use std::collections::BTreeMap;
use std::path::PathBuf;

use anyhow::Result;
use crowdfit_extract::extract;
use crowdfit_runtime::{EdgeScratch, Graph};

use crate::inputs::{ReadOptions, load_scene};

/// Compare the graph's decision probabilities with true transition frequencies.
///
/// Every example of an annotated scene (every `--step`-th) that leaves `--from` is scored
/// as a decision would be (validity, kernel-sum scores of the out-edges, normalised); the
/// mean predicted probability of each target is printed beside the share of those examples
/// that truly went there. Equal columns mean the scores of different edges are on one scale.
#[derive(Debug, clap::Args)]
pub struct Args {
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
}

pub fn run(a: Args) -> Result<()> {
    let g = Graph::load(&a.graph)?;
    let scene = load_scene(
        &a.truth,
        &ReadOptions {
            fps: g.fps,
            ..ReadOptions::default()
        },
    )?
    .scene;
    let ex = extract(&[&scene], &g.extract)?;
    let Some(from) = g.actions.id(&a.from) else {
        anyhow::bail!(
            "unknown action `{}` (the graph's actions are {})",
            a.from,
            g.actions.names().join(", ")
        );
    };
    let mut scratch = EdgeScratch::default();
    let mut scores = Vec::new();
    let mut rows: BTreeMap<u16, (f64, f64)> = BTreeMap::new();
    let mut n = 0usize;
    let p = &g.cluster;
    for e in ex.examples.iter().step_by(a.step.max(1)) {
        if g.actions.id(ex.actions.name(e.from)) != Some(from) {
            continue;
        }
        g.edge_scores(from, &e.config, false, &mut scratch, &mut scores);
        let total: f64 = scores.iter().map(|s| s.1).sum();
        if total <= 0.0 {
            continue;
        }
        n += 1;
        for &(k, v) in &scores {
            rows.entry(k).or_default().0 += v / total;
        }
        if let Some(t) = g.actions.id(ex.actions.name(e.to)) {
            rows.entry(t).or_default().1 += 1.0;
        }
    }
    println!(
        "{n} decisions from `{}` scored ({} similarity, {:?} weights)",
        a.from,
        if p.symmetric { "symmetric" } else { "spec" },
        p.weighting
    );
    println!("{:<16} {:>10} {:>10}", "to", "predicted", "true");
    for (k, (pred, truth)) in rows {
        println!(
            "{:<16} {:>10.4} {:>10.4}",
            g.actions.name(k),
            pred / n.max(1) as f64,
            truth / n.max(1) as f64
        );
    }
    Ok(())
}
