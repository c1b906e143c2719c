//! Stimuli maps and validity maps (paper §4.2-4.3).
//!
//! Per target action and stimulus type (person, POI, companion): a density grid over the region of
//! influence, Gaussian-filtered, giving each stimulus of a configuration its influence
//! weight ([`Maps::weights`]); and a validity map, the set of smallest circles that hold a
//! stimulus of that type in at least the threshold share of the examples leading to the
//! action, none of them containing the subject ([`Maps::valid`]).
//!
//! This crate knows examples and configurations; it must not know about similarity,
//! clustering or the graph.

mod build;
mod grid;
pub mod legacy;
mod locomotion;
mod model;

pub use build::build_maps;
pub use grid::CellGrid;
pub use locomotion::locomotion;
pub use model::{
    ActionMaps, Circle, Locomotion, MapParams, Maps, MapsBody, STANDING_MPS, StimuliMap, Validity,
};

/// Errors of this crate.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    #[error("invalid map parameters: {0}")]
    Params(String),
    #[error(transparent)]
    Artifact(#[from] crowdfit_artifact::Error),
}
