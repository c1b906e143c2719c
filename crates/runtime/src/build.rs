//! What building and measuring a graph needs and a game does not: the graph build, the
//! artifact body, the exhaustive reference query, and the decision probabilities for
//! calibration. The pipeline uses this module; a game never needs to.

use std::path::Path;

use crowdfit_artifact::{Artifact, Digest};
use crowdfit_cluster::{ClusterParams, ClusteredEdge, Topology};
use crowdfit_extract::{Config, ExtractParams};
use crowdfit_maps::Maps;

pub use crate::feed::SceneFeed;
pub use crate::graph::{GraphBody, GraphParams, build_graph};

use crate::agent::Scratch;
use crate::decide::{candidate_scores, probabilities};
use crate::params::Policy;
use crate::{ActionId, Error, FitterParams, Graph};

/// What a graph is made of, in the stage crates' own types: what building, inspecting and
/// measuring read, and a game does not (`use crowdfit_runtime::build::GraphParts`).
pub trait GraphParts {
    /// How examples (and so queries) are built: horizon Δ, history δ, region, heading.
    fn extract_params(&self) -> &ExtractParams;
    /// The stimuli and validity maps of every action.
    fn maps(&self) -> &Maps;
    /// The similarity, kernel and clustering parameters the edges were built with.
    fn cluster_params(&self) -> &ClusterParams;
    /// The topological distances between actions.
    fn topology(&self) -> &Topology;
    /// The edges, self-edges included.
    fn edges(&self) -> &[ClusteredEdge];
    /// The edge from `a` to `b`, if observed.
    fn edge(&self, a: ActionId, b: ActionId) -> Option<&ClusteredEdge>;
    /// The build parameters (timing, W_none, minimal lengths).
    fn params(&self) -> &GraphParams;
    /// A digest of the graph's content: what a fitter snapshot records.
    fn digest(&self) -> Digest;
}

/// Loads a graph artifact whole (migrated, as [`Graph::load`] does), with the schema
/// version the file was written with: what `crowdfit upgrade` and `inspect` need.
pub fn load_artifact(path: &Path) -> Result<(Artifact<GraphBody>, u32), Error> {
    Graph::load_artifact(path)
}

impl GraphParts for Graph {
    fn extract_params(&self) -> &ExtractParams {
        &self.extract
    }
    fn maps(&self) -> &Maps {
        &self.maps
    }
    fn cluster_params(&self) -> &ClusterParams {
        &self.cluster
    }
    fn topology(&self) -> &Topology {
        &self.topology
    }
    fn edges(&self) -> &[ClusteredEdge] {
        &self.edges
    }
    fn edge(&self, a: ActionId, b: ActionId) -> Option<&ClusteredEdge> {
        let n = self.nodes.get(usize::from(a.0))?;
        n.out_edges
            .iter()
            .map(|&i| &self.edges[i as usize])
            .find(|e| e.to == b.0)
    }
    fn params(&self) -> &GraphParams {
        Graph::params(self)
    }
    fn digest(&self) -> Digest {
        Graph::digest(self)
    }
}

/// A fitter's inside, in the stage crates' types (for tests and measurement).
pub trait FitterParts {
    /// The stimuli configuration agent `id` sees now (as its next query would be built);
    /// `None` for an agent that has not taken part in a graph frame yet.
    fn config_of(&self, id: u64) -> Option<Config>;
}

impl FitterParts for crate::Fitter {
    fn config_of(&self, id: u64) -> Option<Config> {
        crate::Fitter::config_of(self, id)
    }
}

/// `graph` with its learned timing decided as `mode` says instead (the same durations,
/// rates and evidence; for comparing decisions on a clock with decisions on events).
pub fn retimed(graph: &Graph, mode: crate::TimingMode) -> Graph {
    let mut g = graph.clone();
    g.params.timing.mode = mode;
    g.timing.params.mode = mode;
    g.digest = Default::default();
    g
}

/// `params` scoring with the exhaustive reference instead of the fast query: the same
/// results, slower (for benchmarks).
pub fn with_exhaustive_query(mut params: FitterParams) -> FitterParams {
    params.exhaustive = true;
    params
}

/// The probabilities a decision every Δ frames would give, for configurations taken from
/// recorded examples (to compare with where the examples truly went): the same candidate
/// scores, weights, continuation refusal and `none` floor as a fitter's decision.
#[derive(Debug)]
pub struct Calibration<'g> {
    graph: &'g Graph,
    policy: Policy,
    scratch: Scratch,
}

impl<'g> Calibration<'g> {
    /// Probabilities over `graph` with the fitter parameters `params` (W_none, method).
    pub fn new(graph: &'g Graph, params: FitterParams) -> Self {
        Self {
            policy: Policy::new(graph, params),
            graph,
            scratch: Scratch::default(),
        }
    }

    /// (action, probability) of every candidate of a decision from `from` on `config`
    /// (empty when every score is zero).
    pub fn probabilities(&mut self, from: ActionId, config: &Config) -> Vec<(ActionId, f64)> {
        let s = &mut self.scratch;
        s.config.clone_from(config);
        let every = self.graph.extract.delta_frames;
        let (_, factor) = candidate_scores(self.graph, &self.policy, &[], from.0, None, every, s);
        if !probabilities(&mut s.scores, from.0, factor) {
            s.scores.clear();
        }
        s.scores.iter().map(|&(a, p)| (ActionId(a), p)).collect()
    }
}
