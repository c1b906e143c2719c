//! The action graph: the one artifact a game loads, and the score of its edges.

use std::path::Path;

use crowdfit_artifact::{ArtifactKind, Body};
use crowdfit_cluster::{
    ClusterParams, ClusteredEdge, ClustersBody, EdgeScore, Prepared, Query, QueryScratch, Topology,
    Weighting,
};
use crowdfit_extract::Config;
use crowdfit_extract::ExtractParams;
use crowdfit_maps::Maps;
use crowdfit_traj::{ActionSet, NONE};
use serde::{Deserialize, Serialize};

use crate::{ActionId, Error};

/// Parameters of the graph build.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GraphParams {
    /// Minimal length of each action in frames (its shortest animation cycle), by name;
    /// actions not listed get `default_min_len_frames`.
    pub min_len_frames: Vec<(String, u32)>,
    /// Minimal length of every action not in `min_len_frames`, frames.
    pub default_min_len_frames: u32,
    /// W_none of the graph (chosen by tuning; 1 otherwise): multiplies the score of
    /// `none` for every fitter, whose own W_none multiplies it again.
    pub none_weight: f64,
}

impl Default for GraphParams {
    fn default() -> Self {
        Self {
            min_len_frames: Vec::new(),
            default_min_len_frames: 12,
            none_weight: 1.0,
        }
    }
}

/// A node of the action graph.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Node {
    /// The node's action id.
    pub action: u16,
    /// Examples leaving this node.
    pub examples: u64,
    /// Indices of the out-edges in [`Graph::edges`], the self-edge included.
    pub out_edges: Vec<u32>,
    /// The action never ends earlier unless its validity test fails.
    pub min_len_frames: u32,
}

/// The action graph: everything the fitter needs, nothing else. Load it with
/// [`Graph::load`] or [`Graph::from_bytes`]; one graph serves any number of fitters
/// (share it as an `Arc<Graph>`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Graph {
    pub(crate) actions: ActionSet,
    pub(crate) extract: ExtractParams,
    /// Frames per second of the training data (and of the crowds fitted).
    pub(crate) fps: f64,
    pub(crate) maps: Maps,
    pub(crate) cluster: ClusterParams,
    pub(crate) topology: Topology,
    /// One per action id.
    pub(crate) nodes: Vec<Node>,
    pub(crate) edges: Vec<ClusteredEdge>,
    pub(crate) params: GraphParams,
}

/// The `graph` artifact.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GraphBody {
    /// The graph.
    pub graph: Graph,
}

impl Body for GraphBody {
    const KIND: ArtifactKind = ArtifactKind {
        magic: *b"CFGR",
        name: "graph",
        schema_version: 5,
        remake: "crowdfit preprocess TRAIN.csv --out DIR",
    };
}

/// Builds the graph from the stages' outputs.
pub fn build_graph(
    extract: ExtractParams,
    fps: f64,
    maps: Maps,
    clusters: ClustersBody,
    params: GraphParams,
) -> Result<Graph, Error> {
    if maps.actions != clusters.actions {
        return Err(Error::Mismatch);
    }
    let actions = clusters.actions.clone();
    if !(params.none_weight >= 0.0 && params.none_weight.is_finite()) {
        return Err(Error::Params(format!(
            "the graph's none weight must be finite and >= 0, found {}",
            params.none_weight
        )));
    }
    for (name, _) in &params.min_len_frames {
        if actions.id(name).is_none() {
            return Err(Error::UnknownAction(
                name.clone(),
                actions.names().join(", "),
            ));
        }
    }
    let mut nodes: Vec<Node> = (0..actions.len() as u16)
        .map(|a| Node {
            action: a,
            examples: 0,
            out_edges: Vec::new(),
            min_len_frames: params
                .min_len_frames
                .iter()
                .find(|(n, _)| actions.id(n) == Some(a))
                .map_or(params.default_min_len_frames, |(_, v)| *v),
        })
        .collect();
    for (i, e) in clusters.edges.iter().enumerate() {
        let n = &mut nodes[e.from as usize];
        n.examples += e.examples;
        n.out_edges.push(i as u32);
    }
    Ok(Graph {
        actions,
        extract,
        fps,
        maps,
        cluster: clusters.params,
        topology: clusters.topology,
        nodes,
        edges: clusters.edges,
        params,
    })
}

/// Reusable buffers of [`Graph::edge_scores`].
#[derive(Debug, Default)]
pub(crate) struct EdgeScratch {
    weights: Vec<f64>,
    prepared: Prepared,
    query: QueryScratch,
    /// Representatives scored since the counter was last taken.
    pub scored: u64,
}

impl Graph {
    /// The raw score of every out-edge of `from` (the first node for an unknown action)
    /// for configuration `q`, in edge order, into `out`: the kernel sum of the fast query
    /// (or of every representative with `exhaustive`), or an edge's constant. Candidates
    /// other than `none` that fail their validity test are left out. The one place an
    /// edge's score is computed.
    pub(crate) fn edge_scores(
        &self,
        from: u16,
        q: &Config,
        exhaustive: bool,
        s: &mut EdgeScratch,
        out: &mut Vec<(u16, f64)>,
    ) {
        out.clear();
        let p = &self.cluster;
        let Some(node) = self.nodes.get(from as usize).or_else(|| self.nodes.first()) else {
            return;
        };
        let sc = p.scoring(&self.topology);
        // Uniform weights do not depend on the candidate: prepare the query once.
        let uniform = p.weighting == Weighting::Uniform;
        if uniform {
            p.weights(&self.maps, NONE, q, &mut s.weights);
            s.prepared.reset(&p.sim, q, &s.weights);
        }
        for &ei in &node.out_edges {
            let e = &self.edges[ei as usize];
            let k = e.to;
            if k != NONE && !self.maps.valid(k, q) {
                continue;
            }
            let raw = match &e.score {
                EdgeScore::Constant(c) => *c,
                EdgeScore::Clustered(c) => {
                    if !uniform {
                        p.weights(&self.maps, k, q, &mut s.weights);
                        s.prepared.reset(&p.sim, q, &s.weights);
                    }
                    let query = Query::new(q, &s.prepared);
                    if exhaustive {
                        s.scored += c.reps.len() as u64;
                        c.exhaustive_score(&sc, query)
                    } else {
                        let v = c.score(&sc, query, &mut s.query);
                        s.scored += s.query.evaluated as u64;
                        v
                    }
                }
            };
            out.push((k, raw));
        }
    }

    /// Loads a graph artifact (`crowdfit preprocess` writes `DIR/graph.bin`).
    pub fn load(path: &Path) -> Result<Self, Error> {
        let a: crowdfit_artifact::Artifact<GraphBody> = crowdfit_artifact::read(path)?;
        Ok(a.body.graph)
    }

    /// Decodes a graph artifact held in memory (a game's packed asset, say): the same
    /// checks as [`Graph::load`] (header, exact schema version, checksum).
    pub fn from_bytes(bytes: &[u8]) -> Result<Self, Error> {
        let a: crowdfit_artifact::Artifact<GraphBody> = crowdfit_artifact::decode(
            Path::new("<graph bytes>"),
            bytes,
            crowdfit_artifact::DEFAULT_SIZE_LIMIT,
        )?;
        Ok(a.body.graph)
    }

    /// The action set (id 0 is `none`).
    pub fn actions(&self) -> &ActionSet {
        &self.actions
    }

    /// The name of an action.
    pub fn action_name(&self, a: ActionId) -> &str {
        self.actions.name(a.0)
    }

    /// The id of an action by name.
    pub fn action_id(&self, name: &str) -> Option<ActionId> {
        self.actions.id(name).map(ActionId)
    }

    /// Frames per second of the training data; the fitter steps at this rate.
    pub fn fps(&self) -> f64 {
        self.fps
    }

    /// How examples (and so queries) are built: horizon Δ, history δ, region, heading.
    pub fn extract_params(&self) -> &ExtractParams {
        &self.extract
    }

    /// The stimuli and validity maps of every action.
    pub fn maps(&self) -> &Maps {
        &self.maps
    }

    /// The similarity, kernel and clustering parameters the edges were built with.
    pub fn cluster_params(&self) -> &ClusterParams {
        &self.cluster
    }

    /// The topological distances between actions.
    pub fn topology(&self) -> &Topology {
        &self.topology
    }

    /// The nodes, one per action id.
    pub fn nodes(&self) -> &[Node] {
        &self.nodes
    }

    /// The edges, self-edges included.
    pub fn edges(&self) -> &[ClusteredEdge] {
        &self.edges
    }

    /// The build parameters.
    pub fn params(&self) -> &GraphParams {
        &self.params
    }

    /// Number of edges with at least one example, self-edges included.
    pub fn edge_count(&self) -> usize {
        self.edges.len()
    }

    /// The edge from `a` to `b`, if observed.
    pub fn edge(&self, a: u16, b: u16) -> Option<&ClusteredEdge> {
        let n = self.nodes.get(a as usize)?;
        n.out_edges
            .iter()
            .map(|&i| &self.edges[i as usize])
            .find(|e| e.to == b)
    }

    /// Share of training examples per target action (the random baselines draw from it).
    pub fn target_frequencies(&self) -> Vec<f64> {
        let mut f = vec![0.0; self.actions.len()];
        for e in &self.edges {
            f[e.to as usize] += e.examples as f64;
        }
        let sum: f64 = f.iter().sum();
        if sum > 0.0 {
            f.iter_mut().for_each(|x| *x /= sum);
        }
        f
    }
}
