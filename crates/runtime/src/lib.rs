//! The action graph and the fitter that games embed (paper §4.4, §5.1, §6.3).
//!
//! A [`Graph`] is the one artifact a game loads: the actions, per node its maps and
//! validity regions, per edge (self-edges included) its clustered representatives and
//! query index, the topological distances and the build parameters. A [`Fitter`] runs over
//! a graph: each frame the caller hands it every agent's position (heading optional) and
//! the POIs; it keeps each agent's recent history and current action and answers with an
//! action tag per agent, and, for directed actions, the agent or POI it is directed at.
//!
//! Determinism: every agent draws from its own generator seeded from (seed, agent id), and
//! all decisions of a frame read the same snapshot, so results do not depend on the order
//! agents are given in or on the thread count (`parallel` feature).
//!
//! This crate must stay small: it builds without clap, csv, rayon (unless `parallel`),
//! criterion, indicatif, anyhow or any image crate, and knows nothing of files other than
//! its own artifact.

mod decide;
mod feed;
mod fitter;
mod graph;

pub use decide::DecisionStats;
pub use feed::SceneFeed;
pub use fitter::{AgentInput, Fitter, FitterParams, Method, PoiInput, Tag, TargetId};
pub use graph::{EdgeScratch, Graph, GraphBody, GraphParams, Node, build_graph};

/// Errors of this crate.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    #[error("unknown action `{0}` (the graph's actions are {1})")]
    UnknownAction(String, String),
    #[error("invalid parameter: {0}")]
    Params(String),
    #[error(
        "the clusters and maps disagree on the action set; rebuild them from the same examples"
    )]
    Mismatch,
    #[error(transparent)]
    Artifact(#[from] crowdfit_artifact::Error),
}

/// A stable 64-bit id for a string id (FNV-1a), for callers whose agents have names.
pub fn id_of(name: &str) -> u64 {
    crowdfit_artifact::digest_bytes(name.as_bytes())
}
