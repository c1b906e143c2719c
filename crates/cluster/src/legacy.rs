//! Clustered edges as graphs of schema 8 and 9 hold them: a query index with a tree per
//! stimulus type of the two there were (person, POI). Decoded only to be brought up to
//! date ([`ClusteredEdgeV8::current`]). The old index is dropped; whoever migrates rebuilds
//! it from the representatives once they are checked ([`crate::EdgeIndex::build`] trusts
//! its input's shapes). The representatives, weights and prepared forms are kept, so the
//! edge scores exactly as before.

use serde::{Deserialize, Serialize};

use crate::{BoxTree, ClusteredEdge, Clusters, EdgeIndex, EdgeScore, Origin, Prepared};
use crowdfit_extract::Config;

#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
struct EdgeIndexV8 {
    subject: BoxTree,
    stimuli: [BoxTree; 2],
}

#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
struct ClustersV8 {
    reps: Vec<Config>,
    weights: Vec<f64>,
    origins: Vec<Origin>,
    index: EdgeIndexV8,
    prepared: Vec<Prepared>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
enum EdgeScoreV8 {
    Constant(f64),
    Clustered(Box<ClustersV8>),
}

/// [`ClusteredEdge`] of clusters schema 8.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ClusteredEdgeV8 {
    from: u16,
    to: u16,
    examples: u64,
    score: EdgeScoreV8,
}

impl ClusteredEdgeV8 {
    /// The same edge in the current layout, with an empty query index: rebuild it
    /// ([`crate::EdgeIndex::build`]) after checking the representatives' shapes.
    pub fn current(self) -> ClusteredEdge {
        ClusteredEdge {
            from: self.from,
            to: self.to,
            examples: self.examples,
            score: match self.score {
                EdgeScoreV8::Constant(c) => EdgeScore::Constant(c),
                EdgeScoreV8::Clustered(c) => {
                    let c = *c;
                    EdgeScore::Clustered(Box::new(Clusters {
                        index: EdgeIndex::default(),
                        reps: c.reps,
                        weights: c.weights,
                        origins: c.origins,
                        prepared: c.prepared,
                    }))
                }
            },
        }
    }
}
