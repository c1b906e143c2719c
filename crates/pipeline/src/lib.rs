//! crowdfit's pipeline as a library: every stage over a typed parameter struct, the
//! make-style freshness runner, one summary per artifact kind, evaluation, calibration,
//! pictures, the scale bench and the demo. The `crowdfit` command line is a thin layer of
//! argument parsing over this crate.
//!
//! - [`params`]: the parameter structs (`Serialize + Default`, the one home of every
//!   default) and [`params::provenance_of`], which records every field of them.
//! - [`stages`]: import → extract → maps → cluster → graph, and [`stages::preprocess`].
//! - [`summary`]: what each artifact holds, as text (`crowdfit inspect`).
//! - [`eval`], [`fit`]: fitting, Table 1 measures, calibration.
//! - [`plot`], [`render`]: charts and map pictures (plotters, a bundled font).
//! - [`demo`]: the main job, returning a [`demo::DemoReport`].
//!
//! Long work reports through an [`Observer`]; this crate prints nothing itself. It knows
//! no command line (no clap, no anyhow, no terminal).

mod error;
mod observe;

pub mod annotate;
pub mod bench;
pub mod context;
pub mod demo;
pub mod eval;
pub mod fit;
pub mod format;
pub mod inputs;
pub mod lock;
pub mod matrix;
pub mod paper;
pub mod params;
pub mod plot;
pub mod render;
pub mod simulate;
pub mod stage;
pub mod stages;
pub mod summary;
pub mod tune;
pub mod upgrade;
pub mod viewer;
pub mod whom;

pub use error::{Error, Result, create_dir};
pub use observe::{Observer, Quiet};

/// The crates the pipeline runs, for callers that need their types.
pub use {
    crowdfit_artifact as artifact, crowdfit_cluster as cluster, crowdfit_extract as extract,
    crowdfit_maps as maps, crowdfit_runtime as runtime, crowdfit_sim as sim, crowdfit_traj as traj,
};

/// `n` with the singular or plural noun: "1 person", "3 people", "1 group".
pub fn count(n: usize, one: &str, many: &str) -> String {
    if n == 1 {
        format!("1 {one}")
    } else {
        format!("{n} {many}")
    }
}
