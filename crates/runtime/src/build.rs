//! What building and measuring a graph needs and a game does not: the graph build, the
//! artifact body, the exhaustive reference query, and the decision probabilities for
//! calibration. The pipeline uses this module; a game never needs to.

use crowdfit_extract::Config;

pub use crate::graph::{GraphBody, GraphParams, build_graph};

use crate::agent::Scratch;
use crate::decide::{candidate_scores, probabilities};
use crate::params::Policy;
use crate::{FitterParams, Graph};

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
            policy: Policy {
                params,
                weights: vec![1.0; graph.actions.len()],
                frequencies: graph.target_frequencies(),
                graph_none_weight: graph.params.none_weight,
            },
            graph,
            scratch: Scratch::default(),
        }
    }

    /// (action, probability) of every candidate of a decision from `from` on `config`
    /// (empty when every score is zero).
    pub fn probabilities(&mut self, from: u16, config: &Config) -> &[(u16, f64)] {
        let s = &mut self.scratch;
        s.config.clone_from(config);
        let every = self.graph.extract.delta_frames;
        let (_, factor) = candidate_scores(self.graph, &self.policy, &[], from, None, every, s);
        if !probabilities(&mut s.scores, from, factor) {
            s.scores.clear();
        }
        &s.scores
    }
}
