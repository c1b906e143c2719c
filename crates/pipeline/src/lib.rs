//! crowdfit's pipeline as a library: every stage over a typed parameter struct, the
//! make-style freshness runner, one summary per artifact kind, evaluation and
//! calibration. The `crowdfit` command line is a thin layer of argument parsing over this
//! crate and the lab (`crowdfit_lab`: the demo, the matrix, the bench, the viewer and the
//! pictures), which depends on this crate and never the other way.
//!
//! - [`params`]: the parameter structs (`Serialize + Default`, the one home of every
//!   default) and [`params::provenance_of`], which records every field of them.
//! - [`stages`]: import → extract → maps → cluster → graph, and [`stages::preprocess`].
//! - [`summary`]: what each artifact holds, as text (`crowdfit inspect`).
//! - [`eval`], [`fit`], [`travel`], [`whom`]: fitting, Table 1 measures, calibration.
//! - [`tune`]: calibration by cross-validation, returning its tables.
//!
//! Long work reports through an [`Observer`]; this crate prints nothing itself. It knows
//! no command line (no clap, no anyhow, no terminal).

mod error;
mod observe;

pub mod annotate;
pub mod context;
pub mod eval;
pub mod fit;
pub mod format;
pub mod inputs;
pub mod lock;
pub mod paper;
pub mod params;
pub mod simulate;
pub mod stage;
pub mod stages;
pub mod summary;
pub mod travel;
pub mod tune;
pub mod upgrade;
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
