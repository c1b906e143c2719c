//! Matching: the similarity function, clustering of each edge's examples and the fast
//! query (paper §5.2, §6.2).
//!
//! [`similarity`] is Sim(Q, E) exactly as `docs/method.md` writes it, computed with a
//! [`Scoring`] (its parameters, the topological distances and the kernel) between a
//! prepared [`Query`] and a configuration. An edge's examples are clustered
//! ([`cluster_edge`]) into representatives with weights ([`Clusters`]); the score of an
//! edge for a query is the kernel sum Σ weight × κ(Sim) over its representatives
//! ([`Kernel`]), or a constant ([`EdgeScore`]). Two queries give that score:
//! [`Clusters::exhaustive_score`], written for clarity, is the oracle and the baseline;
//! [`Clusters::score`] is the fast query used at run time, exact with respect to the
//! clustered set (see `docs/matching.md`).
//!
//! This crate knows configurations, maps and examples; it must not know about the
//! runtime's agents or the command line.

mod boxtree;
mod cluster;
mod kernel;
pub mod legacy;
mod query;
mod similarity;

pub use boxtree::BoxTree;
pub use cluster::{
    ClusterParams, ClusteredEdge, Clusters, ClustersBody, EdgeScore, NoneMode, Origin, Source,
    Weighting, cluster_edge, cluster_examples, descriptor,
};
pub use kernel::Kernel;
pub use query::{EdgeIndex, Levels, QueryScratch, exhaustive_score};
pub use similarity::{
    Prepared, Query, Scoring, SimParams, Topology, d_p, pair_sim, s_pair, sim_reaching, similarity,
};

/// Errors of this crate.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    #[error("invalid clustering parameters: {0}")]
    Params(String),
    #[error(transparent)]
    Artifact(#[from] crowdfit_artifact::Error),
}
