//! Examples and query configurations (paper §4.1).
//!
//! A [`Config`] is a stimuli configuration: the sampled trajectories (positions and tags)
//! of a subject and of every person and POI inside its elliptical region of influence, in
//! the subject's local frame at frame t. [`build_config`] is the one function that makes
//! them, used both for training examples (from recorded scenes) and for live queries (the
//! runtime calls it with an agent's recent history), so the two can never disagree.
//!
//! An [`Example`] adds the transition (tag at t, tag at t + Δ). [`extract`] makes one
//! for every person and frame with history δ and horizon Δ.
//!
//! This crate knows scenes and configurations; it must not know about maps, clustering or
//! the graph.

mod config;
mod examples;

pub use config::{
    Candidate, Config, ExtractParams, Fixed, Region, StimKind, Trajectory, build_config,
};
pub use examples::{
    Example, ExamplesBody, Instance, MAX_ACTIONS, TransitionCounts, extract, pool_actions,
};

/// Errors of this crate.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    #[error("invalid extraction parameters: {0}")]
    Params(String),
    #[error(transparent)]
    Artifact(#[from] crowdfit_artifact::Error),
}
