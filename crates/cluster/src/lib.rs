//! Matching: the similarity function, clustering of each edge's examples and the fast
//! query (paper §5.2, §6.2).
//!
//! [`sim`] is Sim(Q, E) exactly as SPEC writes it. An edge's examples are clustered
//! ([`cluster_edge`]) into representatives with weights; the score of an edge for a query
//! is the kernel sum Σ weight × κ(Sim) over its representatives ([`Kernel`]). Two queries
//! give that score: [`exhaustive_score`], written for clarity, is the oracle and the
//! baseline; [`EdgeIndex::score`] is the fast query used at run time, exact with respect to
//! the clustered set (see `docs/matching.md`).
//!
//! This crate knows configurations, maps and examples; it must not know about the
//! runtime's agents or the command line.

mod boxtree;
mod cluster;
mod query;
mod sim;

pub use boxtree::BoxTree;
pub use cluster::{
    ClusterParams, ClusteredEdge, ClustersBody, NoneMode, Weighting, cluster_edge,
    cluster_examples, descriptor,
};
pub use query::{EdgeIndex, Kernel, Levels, QueryScratch, exhaustive_score, pair_sim};
pub use sim::{Prepared, SimParams, Topology, d_p, s_pair, sim, sim_reaching};

/// Errors of this crate.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    #[error("invalid clustering parameters: {0}")]
    Params(String),
    #[error(transparent)]
    Artifact(#[from] crowdfit_artifact::Error),
}
