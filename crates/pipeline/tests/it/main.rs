//! The pipeline library: provenance covers every parameter, and the stages run make-style.

use std::path::Path;
use std::sync::Arc;

use crowdfit_pipeline::Quiet;
use crowdfit_pipeline::params::PreprocessOptions;
use crowdfit_pipeline::runtime::Graph;
use crowdfit_pipeline::stages::preprocess;

/// A fresh folder `dir` holding `train.csv` (written by `write`) and its default graph in
/// `dir/g`, loaded.
pub fn graph_of(dir: &Path, write: impl FnOnce(&Path)) -> Arc<Graph> {
    let _ = std::fs::remove_dir_all(dir);
    std::fs::create_dir_all(dir).unwrap();
    let train = dir.join("train.csv");
    write(&train);
    let pre = preprocess(
        &[train],
        &PreprocessOptions::default(),
        &dir.join("g"),
        false,
        &Quiet,
    )
    .unwrap();
    Arc::new(Graph::load(&pre.graph).unwrap())
}

mod closed_loop;
mod fidelity;
mod modules;
mod property;
mod provenance;
mod query;
mod snapshot;
