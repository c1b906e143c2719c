//! The pipeline library: provenance covers every parameter, and the stages run make-style.

use std::path::Path;
use std::sync::Arc;

use crowdfit_pipeline::Quiet;
use crowdfit_pipeline::params::PreprocessOptions;
use crowdfit_pipeline::runtime::Graph;
use crowdfit_pipeline::stages::preprocess;

/// The default graph of `train.csv` (written by `write` into a fresh folder `dir`),
/// loaded. The folder goes once the graph is in memory, unless `CROWDFIT_KEEP_SCRATCH` is
/// set: kept, the suite's folders would take disk that CI may not have.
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
    let graph = Arc::new(Graph::load(&pre.graph).unwrap());
    if std::env::var_os("CROWDFIT_KEEP_SCRATCH").is_none() {
        let _ = std::fs::remove_dir_all(dir);
    }
    graph
}

mod closed_loop;
mod fidelity;
mod modules;
mod property;
mod provenance;
mod snapshot;
