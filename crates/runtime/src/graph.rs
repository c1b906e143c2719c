//! The action graph: the one artifact a game loads, and the score of its edges.

use std::path::Path;

use crowdfit_artifact::{ArtifactKind, Body};
use crowdfit_cluster::{
    ClusterParams, ClusteredEdge, ClustersBody, EdgeScore, Prepared, Query, QueryScratch, Source,
    Topology, Weighting,
};
use crowdfit_extract::{Config, ExamplesBody, ExtractParams};
use crowdfit_maps::{Locomotion, Maps};
use crowdfit_traj::{ActionSet, NONE};
use serde::{Deserialize, Serialize};

use crate::timing::{Timing, TimingParams};
use crate::{ActionId, Error, Walking};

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
    /// How decisions weigh when and for how long (`docs/method.md`).
    pub timing: TimingParams,
}

impl Default for GraphParams {
    fn default() -> Self {
        Self {
            min_len_frames: Vec::new(),
            default_min_len_frames: 12,
            none_weight: 1.0,
            timing: TimingParams::default(),
        }
    }
}

/// A node of the action graph.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Node {
    /// The node's action.
    pub action: ActionId,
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
    /// The training videos the representatives came from.
    pub(crate) sources: Vec<Source>,
    /// Learned durations and start rates.
    pub(crate) timing: Timing,
    /// Whether the training knew groups: some example had a companion (not stored; set
    /// when the graph is built or loaded). Without, a host's companions are people.
    #[serde(skip)]
    pub(crate) companions: bool,
    /// [`Graph::digest`], computed once (not stored).
    #[serde(skip)]
    pub(crate) digest: DigestCache,
    /// The evidence table every fitter of this graph shares (not stored).
    #[serde(skip)]
    pub(crate) table: TableCache,
}

/// The evidence table of a graph: a cache that takes no part in comparing or cloning
/// graphs (a clone starts empty).
#[derive(Debug, Default)]
pub(crate) struct TableCache(pub(crate) crate::memo::Table);

impl Clone for TableCache {
    fn clone(&self) -> Self {
        Self::default()
    }
}

impl PartialEq for TableCache {
    fn eq(&self, _: &Self) -> bool {
        true
    }
}

/// A computed-once digest that takes no part in comparing graphs.
#[derive(Debug, Clone, Default)]
pub(crate) struct DigestCache(std::sync::OnceLock<crowdfit_artifact::Digest>);

impl PartialEq for DigestCache {
    fn eq(&self, _: &Self) -> bool {
        true
    }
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
        // 8: the box trees' leaves store their points side by side (structure of
        // arrays); the position form of the similarity became the default (a graph keeps
        // the form it was built with). 9: the learned timing decided on events
        // (`TimingMode::Learned`); the clocked one of 7 and 8 is `TimingMode::Clocked`.
        // 10: companions, a third stimulus type (maps and query index per type).
        schema_version: 10,
        remake: "crowdfit preprocess TRAIN.csv --out DIR",
    };
    /// 8 and 9 decode in their own layout ([`GraphV9`]) and are migrated on load
    /// ([`Graph::migrate`]).
    const READS_OLDER: &'static [u32] = &[8, 9];
}

/// A graph of schema 8 or 9: two stimulus types, before companions.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub(crate) struct GraphV9 {
    actions: ActionSet,
    extract: ExtractParams,
    fps: f64,
    maps: crowdfit_maps::legacy::MapsV3,
    cluster: ClusterParams,
    topology: Topology,
    nodes: Vec<Node>,
    edges: Vec<crowdfit_cluster::legacy::ClusteredEdgeV8>,
    params: GraphParams,
    sources: Vec<Source>,
    timing: Timing,
}

/// The `graph` artifact of schema 8 or 9.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub(crate) struct GraphBodyV9 {
    graph: GraphV9,
}

impl GraphBodyV9 {
    /// The graph in the current layout: the companion type empty in the maps, and the
    /// query index rebuilt from the representatives (kept, with their weights and every
    /// parameter, so the graph fits as the old runtime fitted it).
    pub(crate) fn current(self) -> GraphBody {
        let g = self.graph;
        GraphBody {
            graph: Graph {
                actions: g.actions,
                extract: g.extract,
                fps: g.fps,
                maps: g.maps.current(),
                cluster: g.cluster,
                topology: g.topology,
                nodes: g.nodes,
                edges: g.edges.into_iter().map(|e| e.current()).collect(),
                params: g.params,
                sources: g.sources,
                timing: g.timing,
                companions: false,
                digest: DigestCache::default(),
                table: TableCache::default(),
            },
        }
    }
}

/// Builds the graph from the stages' outputs: the examples (for the timing model), the
/// maps and the clusters made of them.
pub fn build_graph(
    ex: &ExamplesBody,
    maps: Maps,
    clusters: ClustersBody,
    params: GraphParams,
) -> Result<Graph, Error> {
    if maps.actions != clusters.actions || ex.actions != maps.actions {
        return Err(Error::Mismatch);
    }
    params.timing.check().map_err(Error::Params)?;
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
            action: ActionId(a),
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
    let timing = Timing::learn(ex, &maps, params.timing);
    Ok(Graph {
        actions,
        extract: ex.params,
        fps: ex.fps,
        maps,
        cluster: clusters.params,
        topology: clusters.topology,
        nodes,
        edges: clusters.edges,
        params,
        sources: clusters.sources,
        timing,
        companions: false,
        digest: DigestCache::default(),
        table: TableCache::default(),
    }
    .with_companions())
}

/// Reusable buffers of [`Graph::edge_scores`].
#[derive(Debug, Default)]
pub(crate) struct EdgeScratch {
    weights: Vec<f64>,
    prepared: Prepared,
    query: QueryScratch,
    /// Representatives scored since the counter was last taken.
    pub scored: u64,
    key: Vec<i32>,
    canonical: Config,
    values: Vec<f64>,
    /// Lookups of the evidence table that found their key, and that did not.
    pub hits: u64,
    pub misses: u64,
}

impl Graph {
    /// The raw score of every out-edge of `from` (the first node for an unknown action)
    /// for configuration `q`, in edge order, into `out`: the kernel sum of the fast query
    /// (or of every representative with `exhaustive`), or an edge's constant. Candidates
    /// other than `none` that fail their validity test are left out; with `keep_self` the
    /// self-edge is judged by the keeping test of an action under way. The one place an
    /// edge's score is computed.
    pub(crate) fn edge_scores(
        &self,
        from: u16,
        q: &Config,
        exhaustive: bool,
        keep_self: bool,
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
            let valid = if keep_self && k == from {
                self.maps.keeping(k, q) != crowdfit_maps::Validity::Invalid
            } else {
                self.maps.valid(k, q)
            };
            if k != NONE && !valid {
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

    /// [`Graph::edge_scores`] through the graph's evidence table (`memo.rs`): the scores
    /// of `q`'s key's canonical configuration, computed by the fast query the first time
    /// any fitter of the graph meets the key. The same edges are scored and left out.
    pub(crate) fn edge_scores_table(
        &self,
        from: u16,
        q: &Config,
        s: &mut EdgeScratch,
        out: &mut Vec<(u16, f64)>,
    ) {
        out.clear();
        let Some(node) = self.nodes.get(from as usize).or_else(|| self.nodes.first()) else {
            return;
        };
        if node.out_edges.len() > 64 {
            return self.edge_scores(from, q, false, true, s, out);
        }
        let mut valid = 0u64;
        for (b, &ei) in node.out_edges.iter().enumerate() {
            let k = self.edges[ei as usize].to;
            let ok = k == NONE
                || if k == from {
                    self.maps.keeping(k, q) != crowdfit_maps::Validity::Invalid
                } else {
                    self.maps.valid(k, q)
                };
            if ok {
                valid |= 1 << b;
            }
        }
        let p = &self.cluster;
        let tags = p.sim.beta != 0.0;
        let quant = crate::memo::Quant::DEFAULT;
        crate::memo::key_of(&quant, from, valid, tags, q, &mut s.key);
        let mut values = std::mem::take(&mut s.values);
        if self.table.0.get(&s.key, &mut values) {
            s.hits += 1;
        } else {
            s.misses += 1;
            let mut c = std::mem::take(&mut s.canonical);
            crate::memo::canonical(&quant, &s.key, self.extract.samples(), tags, &mut c);
            let sc = p.scoring(&self.topology);
            let uniform = p.weighting == Weighting::Uniform;
            if uniform {
                p.weights(&self.maps, NONE, &c, &mut s.weights);
                s.prepared.reset(&p.sim, &c, &s.weights);
            }
            values.clear();
            for (b, &ei) in node.out_edges.iter().enumerate() {
                if valid & (1 << b) == 0 {
                    continue;
                }
                let e = &self.edges[ei as usize];
                values.push(match &e.score {
                    EdgeScore::Constant(v) => *v,
                    EdgeScore::Clustered(cl) => {
                        if !uniform {
                            p.weights(&self.maps, e.to, &c, &mut s.weights);
                            s.prepared.reset(&p.sim, &c, &s.weights);
                        }
                        let v = cl.score(&sc, Query::new(&c, &s.prepared), &mut s.query);
                        s.scored += s.query.evaluated as u64;
                        v
                    }
                });
            }
            self.table.0.put(&s.key, &values);
            s.canonical = c;
        }
        let mut it = values.iter();
        for (b, &ei) in node.out_edges.iter().enumerate() {
            if valid & (1 << b) != 0 {
                out.push((
                    self.edges[ei as usize].to,
                    it.next().copied().unwrap_or(0.0),
                ));
            }
        }
        s.values = values;
    }

    /// Loads a graph artifact (`crowdfit preprocess` writes `DIR/graph.bin`). A graph of
    /// the previous schema version is migrated on load ([`Graph::migrate`]).
    pub fn load(path: &Path) -> Result<Self, Error> {
        Ok(Self::load_artifact(path)?.0.body.graph)
    }

    /// [`Graph::load`], returning the whole artifact (migrated) and the schema version
    /// the file was written with (what `crowdfit upgrade` needs; [`crate::build::load_artifact`]).
    pub(crate) fn load_artifact(
        path: &Path,
    ) -> Result<(crowdfit_artifact::Artifact<GraphBody>, u32), Error> {
        let (mut a, version) =
            crowdfit_artifact::read_upgrading::<GraphBody, GraphBodyV9>(path, |old, _| {
                old.current()
            })?;
        a.body.graph = a
            .body
            .graph
            .migrate(version)
            .checked(&path.display().to_string(), version)?;
        Ok((a, version))
    }

    /// Decodes a graph artifact held in memory (a game's packed asset, say): the same
    /// checks as [`Graph::load`] (header, schema version, checksum), and the same
    /// migration of the previous schema version.
    pub fn from_bytes(bytes: &[u8]) -> Result<Self, Error> {
        let (a, version) = crowdfit_artifact::decode_upgrading::<GraphBody, GraphBodyV9>(
            Path::new("<graph bytes>"),
            bytes,
            crowdfit_artifact::DEFAULT_SIZE_LIMIT,
            |old, _| old.current(),
        )?;
        a.body
            .graph
            .migrate(version)
            .checked("<graph bytes>", version)
    }

    /// A digest of the graph's content (its encoding): what a fitter snapshot records
    /// to be restored only onto the same graph. Computed at the first call.
    pub(crate) fn digest(&self) -> crowdfit_artifact::Digest {
        *self.digest.0.get_or_init(|| {
            crowdfit_artifact::digest_of(self).expect("a graph that was decoded encodes")
        })
    }

    /// A graph decoded from schema `version` brought to the current one. 8 and 9 decode
    /// in their own layout and come up as they are read: the companion type is empty, and
    /// the query's box trees are rebuilt from the representatives by [`Graph::checked`],
    /// once their shapes are checked (the representatives, weights and every parameter
    /// are kept, so the migrated graph fits exactly as the old runtime fitted the old
    /// file). A learned timing of 8 decodes as `TimingMode::Clocked`, the decision it was
    /// made with.
    pub(crate) fn migrate(self, version: u32) -> Self {
        // 8 and 9 were brought to the current layout as they were decoded
        // (`GraphBodyV9::current`); nothing else changed.
        let _ = version;
        self.with_companions()
    }

    /// The graph with [`Graph::companions`] set from its maps.
    fn with_companions(mut self) -> Self {
        let c = crowdfit_extract::StimKind::Companion.index();
        self.companions = self
            .maps
            .per_action
            .iter()
            .any(|a| a.share_with_kind[c] > 0.0);
        self
    }

    /// Whether the training knew groups (some example had a companion in its region): a
    /// host's groups ([`crate::Fitter::set_group`]) then make companions a stimulus type
    /// of their own; otherwise companions count as people, as the training saw them.
    pub fn companions(&self) -> bool {
        self.companions
    }

    /// The graph if its parts agree (every length and index the fitter relies on), else
    /// [`Error::Corrupt`]: a checksum only says the bytes are the ones written, not that
    /// whoever wrote them made a consistent graph. The query index is compared with one
    /// rebuilt from the representatives; a graph migrated from an older schema `version`
    /// gets that index (its own was of another layout), built only after every part is
    /// checked, since the build trusts the shapes it is given.
    fn checked(mut self, path: &str, version: u32) -> Result<Self, Error> {
        let migrated = version != GraphBody::KIND.schema_version;
        let bad = |message: String| {
            Err(Error::Corrupt {
                path: path.to_owned(),
                message,
            })
        };
        let na = self.actions.len();
        if na == 0 || na > usize::from(u16::MAX) {
            return bad(format!("{na} actions"));
        }
        if self.extract.validate().is_err() {
            return bad("invalid example parameters".to_owned());
        }
        let n = self.extract.samples();
        if self.cluster.sim.c_t.len() != n {
            return bad(format!(
                "{} time weights for {n} samples",
                self.cluster.sim.c_t.len()
            ));
        }
        if self.maps.actions != self.actions
            || self.maps.per_action.len() != na
            || self.maps.locomotion.len() != na
        {
            return bad("the maps are of another action set".to_owned());
        }
        let t = &self.topology;
        if t.n != na || t.hops.len() != na * na || t.db.len() != na * na {
            return bad(format!("a topology of {} actions for {na}", t.n));
        }
        if let Err(message) = self.timing.check(na) {
            return bad(message);
        }
        if self.nodes.len() != na {
            return bad(format!("{} nodes for {na} actions", self.nodes.len()));
        }
        for (i, node) in self.nodes.iter().enumerate() {
            if usize::from(node.action.0) != i
                || node
                    .out_edges
                    .iter()
                    .any(|&e| e as usize >= self.edges.len())
            {
                return bad(format!(
                    "node {i} names an action or edge that is not there"
                ));
            }
        }
        for (ei, e) in self.edges.iter().enumerate() {
            if usize::from(e.from) >= na || usize::from(e.to) >= na {
                return bad(format!("edge {ei} joins actions that are not there"));
            }
            let Some(c) = e.clusters() else { continue };
            let m = c.reps.len();
            if c.weights.len() != m
                || !(c.prepared.is_empty() || c.prepared.len() == m)
                || (self.cluster.symmetric && c.prepared.len() != m)
            {
                return bad(format!(
                    "edge {ei}: representatives, weights and prepared forms disagree"
                ));
            }
            if c.origins.len() != m
                || c.origins.iter().any(|o| {
                    self.sources
                        .get(usize::from(o.scene))
                        .is_none_or(|s| o.track as usize >= s.people.len())
                })
            {
                return bad(format!(
                    "edge {ei}: a representative's origin names a video or person that is \
                     not there"
                ));
            }
            for (r, cfg) in c.reps.iter().enumerate() {
                let rows = (1 + cfg.kinds.len()) * n;
                let shape = usize::from(cfg.n) == n
                    && cfg.pos.len() == rows
                    && cfg.tags.len() == rows
                    && cfg.tags.iter().all(|&g| usize::from(g) < na)
                    && c.prepared.get(r).is_none_or(|p| {
                        p.w.len() == 1 + cfg.kinds.len()
                            && p.r_min.len() == rows
                            && p.inv_span.len() == rows
                    });
                if !shape {
                    return bad(format!("edge {ei}: representative {r} has the wrong shape"));
                }
            }
            if !migrated && c.index != crowdfit_cluster::EdgeIndex::build(&c.reps) {
                return bad(format!(
                    "edge {ei}: the query index is not that of its representatives"
                ));
            }
        }
        if migrated {
            for e in &mut self.edges {
                if let EdgeScore::Clustered(c) = &mut e.score {
                    c.index = crowdfit_cluster::EdgeIndex::build(&c.reps);
                }
            }
        }
        Ok(self)
    }

    /// What `action` does to walking: what the training tracks measured (mean speed
    /// ratio, share standing, how squarely its doers face its target) and the gait a host
    /// whose idle walkers never stand walks it with (`docs/runtime.md`, "Feedback to
    /// locomotion"). Idling's walking (never standing, factor 1) for an action the graph
    /// does not have.
    pub fn walking(&self, action: ActionId) -> Walking {
        Walking::of(&self.locomotion(action), &self.locomotion(ActionId(NONE)))
    }

    /// The training's locomotion of `action` (the default, factor 1 and nothing measured,
    /// for an unknown action).
    fn locomotion(&self, action: ActionId) -> Locomotion {
        self.maps
            .locomotion
            .get(usize::from(action.0))
            .copied()
            .unwrap_or(Locomotion {
                speed_factor: 1.0,
                ..Locomotion::default()
            })
    }

    /// The training videos (name, people's ids) the representatives came from.
    pub fn sources(&self) -> &[Source] {
        &self.sources
    }

    /// The action set (id 0 is `none`).
    pub fn actions(&self) -> &ActionSet {
        &self.actions
    }

    /// The name of an action.
    pub fn action_name(&self, a: ActionId) -> &str {
        self.actions.name(a.0)
    }

    /// The id of an action by name; [`Error::UnknownAction`] (naming the graph's actions)
    /// for a name it does not have. Every call that takes an action takes its id.
    pub fn action_id(&self, name: &str) -> Result<ActionId, Error> {
        self.actions
            .id(name)
            .map(ActionId)
            .ok_or_else(|| Error::UnknownAction(name.to_owned(), self.actions.names().join(", ")))
    }

    /// Frames per second of the training data; the fitter steps at this rate.
    pub fn fps(&self) -> f64 {
        self.fps
    }

    /// The nodes, one per action id.
    pub fn nodes(&self) -> &[Node] {
        &self.nodes
    }

    /// The build parameters.
    pub(crate) fn params(&self) -> &GraphParams {
        &self.params
    }

    /// Number of edges with at least one example, self-edges included.
    pub fn edge_count(&self) -> usize {
        self.edges.len()
    }

    /// Share of training examples per target action (the random baselines draw from it).
    pub(crate) fn target_frequencies(&self) -> Vec<f64> {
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

#[cfg(test)]
mod tests {
    use super::*;
    use crowdfit_artifact::{Artifact, Provenance};
    use crowdfit_cluster::{ClusterParams, EdgeScore, cluster_examples};
    use crowdfit_extract::extract;
    use crowdfit_maps::{MapParams, build_maps};
    use crowdfit_sim::storefront::{StorefrontParams, generate};

    fn bytes(graph: Graph) -> Vec<u8> {
        crowdfit_artifact::encode(&Artifact {
            provenance: Provenance::new("graph"),
            body: GraphBody { graph },
        })
        .unwrap()
    }

    /// Bytes with a valid checksum whose lengths disagree: an error, never a panic later.
    #[test]
    fn a_decodable_graph_whose_parts_disagree_is_refused() {
        let g = generate(
            &StorefrontParams {
                seconds: 40.0,
                ..StorefrontParams::default()
            },
            3,
        );
        let ex = extract(&[&g.scene], &ExtractParams::default()).unwrap();
        let maps = build_maps(&ex, &MapParams::default()).unwrap();
        let c = cluster_examples(&ex, &maps, &ClusterParams::defaults(ex.params.samples()));
        let good = build_graph(&ex, maps, c, GraphParams::default()).unwrap();
        assert!(Graph::from_bytes(&bytes(good.clone())).is_ok());
        let clustered = good.edges.iter().position(|e| e.reps_len() > 1).unwrap();
        fn weights(g: &mut Graph, k: usize) {
            if let EdgeScore::Clustered(c) = &mut g.edges[k].score {
                c.weights.pop();
            }
        }
        fn shape(g: &mut Graph, k: usize) {
            if let EdgeScore::Clustered(c) = &mut g.edges[k].score {
                c.reps[0].pos.pop();
            }
        }
        fn order(g: &mut Graph, k: usize) {
            if let EdgeScore::Clustered(c) = &mut g.edges[k].score {
                c.reps.swap(0, 1);
            }
        }
        let corruptions: [fn(&mut Graph, usize); 9] = [
            weights,
            shape,
            order,
            |g, _| g.nodes[0].out_edges.push(9999),
            |g, _| {
                g.topology.hops.pop();
            },
            |g, _| g.cluster.sim.c_t.push(0.0),
            |g, _| g.edges[0].to = 500,
            |g, _| {
                g.timing.horizon.pop();
            },
            |g, _| g.timing.survival[1].0.push(f64::NAN),
        ];
        for (i, corrupt) in corruptions.iter().enumerate() {
            let mut bad = good.clone();
            corrupt(&mut bad, clustered);
            let e = Graph::from_bytes(&bytes(bad)).unwrap_err().to_string();
            assert!(e.contains("inconsistent graph"), "corruption {i}: {e}");
        }
    }
}
