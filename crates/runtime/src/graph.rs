use std::path::Path;

use crowdfit_artifact::{ArtifactKind, Body};
use crowdfit_cluster::{
    ClusterParams, ClusteredEdge, ClustersBody, Prepared, QueryScratch, Topology, Weighting,
    exhaustive_score,
};
use crowdfit_extract::Config;
use crowdfit_extract::ExtractParams;
use crowdfit_maps::Maps;
use crowdfit_traj::{ActionSet, NONE};
use serde::{Deserialize, Serialize};

use crate::Error;

/// Parameters of the graph build.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GraphParams {
    /// Minimal length of each action in frames (its shortest animation cycle), by name;
    /// actions not listed get `default_min_len_frames`.
    pub min_len_frames: Vec<(String, u32)>,
    pub default_min_len_frames: u32,
}

impl Default for GraphParams {
    fn default() -> Self {
        Self {
            min_len_frames: Vec::new(),
            default_min_len_frames: 12,
        }
    }
}

impl GraphParams {
    pub fn describe(&self) -> Vec<(&'static str, String)> {
        vec![
            ("min_len_frames", format!("{:?}", self.min_len_frames)),
            (
                "default_min_len_frames",
                self.default_min_len_frames.to_string(),
            ),
        ]
    }
}

/// A node of the action graph.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Node {
    pub action: u16,
    /// Examples leaving this node.
    pub examples: u64,
    /// Indices of the out-edges in [`Graph::edges`], the self-edge included.
    pub out_edges: Vec<u32>,
    pub min_len_frames: u32,
}

/// The action graph: everything the fitter needs, nothing else.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Graph {
    pub actions: ActionSet,
    pub extract: ExtractParams,
    /// Frames per second of the training data (and of the crowds fitted).
    pub fps: f64,
    pub maps: Maps,
    pub cluster: ClusterParams,
    pub topology: Topology,
    /// One per action id.
    pub nodes: Vec<Node>,
    pub edges: Vec<ClusteredEdge>,
    pub params: GraphParams,
}

/// The `graph` artifact.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GraphBody {
    pub graph: Graph,
}

impl Body for GraphBody {
    const KIND: ArtifactKind = ArtifactKind {
        magic: *b"CFGR",
        name: "graph",
        schema_version: 3,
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
pub struct EdgeScratch {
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
    /// other than `none` that fail their validity test are left out.
    pub fn edge_scores(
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
            let raw = match e.constant {
                Some(c) => c,
                None => {
                    if !uniform {
                        p.weights(&self.maps, k, q, &mut s.weights);
                        s.prepared.reset(&p.sim, q, &s.weights);
                    }
                    if exhaustive {
                        s.scored += e.reps.len() as u64;
                        let items = e
                            .reps
                            .iter()
                            .zip(e.weights.iter().copied())
                            .enumerate()
                            .map(|(r, (c, w))| (c, w, e.prepared.get(r)));
                        exhaustive_score(&p.sim, &self.topology, &p.kernel, &s.prepared, q, items)
                    } else {
                        let v = e.index.score(
                            &p.sim,
                            &self.topology,
                            &p.kernel,
                            &s.prepared,
                            q,
                            &e.reps,
                            &e.weights,
                            &e.prepared,
                            &mut s.query,
                        );
                        s.scored += s.query.evaluated as u64;
                        v
                    }
                }
            };
            out.push((k, raw));
        }
    }

    /// Loads a graph artifact.
    pub fn load(path: &Path) -> Result<Self, Error> {
        let a: crowdfit_artifact::Artifact<GraphBody> = crowdfit_artifact::read(path)?;
        Ok(a.body.graph)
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
