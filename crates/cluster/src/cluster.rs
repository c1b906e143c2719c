//! Clustering of each edge's examples into weighted representatives (paper §6.2).

use std::collections::BTreeMap;

use crowdfit_artifact::{ArtifactKind, Body};
use crowdfit_extract::{Config, Example, ExamplesBody};
use crowdfit_maps::Maps;
use crowdfit_traj::{ActionSet, NONE};
use kiddo::{MutableKdTree, SquaredEuclidean};
use rand_chacha::ChaCha8Rng;
use rand_core::{Rng, SeedableRng};
use serde::{Deserialize, Serialize};

use crate::kernel::Kernel;
use crate::query::EdgeIndex;
use crate::query::QueryScratch;
use crate::similarity::pair_sim;
use crate::similarity::{Prepared, Query, Scoring, SimParams, Topology};

/// Where the stimulus weights w_i of a candidate action come from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Weighting {
    /// The paper's: the candidate action's stimuli map (w_i = map value at the stimulus' cell).
    TargetMap,
    /// Every stimulus and the subject weigh the same, for every candidate, so the
    /// similarities of different candidate edges are on one scale.
    Uniform,
}

impl ClusterParams {
    /// The weights of `cfg` (subject first) for candidate `action`.
    pub fn weights(&self, maps: &Maps, action: u16, cfg: &Config, out: &mut Vec<f64>) {
        match self.weighting {
            Weighting::TargetMap => maps.weights(action, cfg, out),
            Weighting::Uniform => {
                out.clear();
                let e = 1.0 / (cfg.stimuli() + 1) as f64;
                out.resize(cfg.stimuli() + 1, e);
            }
        }
    }
}

/// How transitions to `none` are scored.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum NoneMode {
    /// Like every other edge: clustered, scored by the kernel sum (the default; calibrated).
    Calibrated,
    /// The paper's shortcut: one cluster per source node with this constant score.
    Constant(f64),
}

/// Parameters of clustering and scoring.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ClusterParams {
    pub sim: SimParams,
    pub kernel: Kernel,
    /// An example joins a representative when Sim(example, representative) is at least
    /// this (weights from the edge's target action).
    pub threshold: f64,
    /// Examples are visited in an order shuffled with this seed.
    pub seed: u64,
    /// Representatives considered per example: the nearest by a 6-D descriptor (kiddo).
    pub candidates: usize,
    pub none_mode: NoneMode,
    /// Score with min(Sim(Q, E), Sim(E, Q)) instead of Sim(Q, E): a representative whose
    /// stimuli the query lacks is then less similar (the paper's one-way Sim ignores them).
    pub symmetric: bool,
    pub weighting: Weighting,
}

impl ClusterParams {
    /// Defaults for `n` samples per trajectory: symmetric similarity with uniform weights
    /// (measured better calibrated than the paper's map-weighted one-way Sim; see
    /// `docs/matching.md`), kernel floor 0.8, cluster threshold 0.97.
    pub fn defaults(n: usize) -> Self {
        Self {
            sim: SimParams::defaults(n),
            kernel: Kernel::default(),
            threshold: 0.97,
            seed: 1,
            candidates: 12,
            none_mode: NoneMode::Calibrated,
            symmetric: true,
            weighting: Weighting::Uniform,
        }
    }

    /// What Sim and the edge scores are computed with, over `topology`.
    pub fn scoring<'a>(&'a self, topology: &'a Topology) -> Scoring<'a> {
        Scoring {
            sim: &self.sim,
            topology,
            kernel: self.kernel,
        }
    }
}

/// One edge of the action graph and how it is scored.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ClusteredEdge {
    pub from: u16,
    pub to: u16,
    /// Examples on the edge before clustering.
    pub examples: u64,
    pub score: EdgeScore,
}

/// How an edge is scored for a query.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum EdgeScore {
    /// A `none` edge in [`NoneMode::Constant`]: one constant score, no representatives.
    Constant(f64),
    /// The kernel sum over the edge's clustered representatives.
    Clustered(Box<Clusters>),
}

/// An edge's clustered examples: representatives, their weights and the fast query's index.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Clusters {
    pub reps: Vec<Config>,
    /// Cluster sizes.
    pub weights: Vec<f64>,
    /// Where each representative came from: the example that founded its cluster.
    pub origins: Vec<Origin>,
    pub index: EdgeIndex,
    /// Symmetric mode: each representative prepared as a query for the edge's target.
    pub prepared: Vec<Prepared>,
}

/// Where a representative came from: scene index (into [`ClustersBody::sources`]), track
/// index in that scene and the frame t of the example that founded its cluster.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Origin {
    pub scene: u16,
    pub track: u32,
    pub frame: i64,
}

/// A training video by name, with its people's ids by track index.
#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Source {
    pub name: String,
    pub people: Vec<String>,
}

impl Clusters {
    /// Each representative's term of the kernel sum for `q` — weight × κ(similarity) —
    /// into `out` as (representative, term), in order; the terms add up to
    /// [`Clusters::exhaustive_score`]. For explaining a decision, not for making one.
    pub fn contributions(&self, sc: &Scoring<'_>, q: Query<'_>, out: &mut Vec<(u32, f64)>) {
        out.clear();
        for (r, (c, w)) in self
            .reps
            .iter()
            .zip(self.weights.iter().copied())
            .enumerate()
        {
            let items = std::iter::once((c, w, self.prepared.get(r)));
            out.push((r as u32, crate::query::exhaustive_score(sc, q, items)));
        }
    }

    /// Σ weight × κ(similarity to `q`) over the representatives, by the fast query:
    /// equal, bit for bit, to [`Clusters::exhaustive_score`].
    pub fn score(&self, sc: &Scoring<'_>, q: Query<'_>, scratch: &mut QueryScratch) -> f64 {
        let reps = (&self.reps[..], &self.weights[..], &self.prepared[..]);
        self.index.score(sc, q, reps, scratch)
    }

    /// The same sum by the exhaustive reference: every representative, in order.
    pub fn exhaustive_score(&self, sc: &Scoring<'_>, q: Query<'_>) -> f64 {
        let items = self
            .reps
            .iter()
            .zip(self.weights.iter().copied())
            .enumerate()
            .map(|(r, (c, w))| (c, w, self.prepared.get(r)));
        crate::query::exhaustive_score(sc, q, items)
    }

    /// The approximate query's representatives: these representatives clustered again,
    /// as an edge's examples are ([`cluster_edge`]) but at `threshold` and each weighing
    /// its cluster's size. Each new representative is one of these, with its origin and
    /// prepared form, and weighs the clusters it gathers. Scoring the result with the
    /// same query approximates this edge's score with fewer representatives
    /// (`docs/matching.md`, "The approximate query").
    pub fn coarsen(
        &self,
        target: u16,
        maps: &Maps,
        topo: &Topology,
        p: &ClusterParams,
        threshold: f64,
    ) -> Clusters {
        let items: Vec<&Config> = self.reps.iter().collect();
        let coarse = ClusterParams {
            threshold,
            ..p.clone()
        };
        let (reps, weights, founders) =
            cluster_weighted(&items, |i| self.weights[i], target, maps, topo, &coarse);
        let index = EdgeIndex::build(&reps);
        Clusters {
            reps,
            weights,
            origins: founders
                .iter()
                .map(|&i| self.origins.get(i).copied().unwrap_or_default())
                .collect(),
            index,
            prepared: founders
                .iter()
                .filter_map(|&i| self.prepared.get(i).cloned())
                .collect(),
        }
    }
}

impl ClusteredEdge {
    /// The edge's clusters (`None` for a constant edge).
    pub fn clusters(&self) -> Option<&Clusters> {
        match &self.score {
            EdgeScore::Clustered(c) => Some(c.as_ref()),
            EdgeScore::Constant(_) => None,
        }
    }

    /// Number of representatives (0 for a constant edge).
    pub fn reps_len(&self) -> usize {
        self.clusters().map_or(0, |c| c.reps.len())
    }
}

/// The `clusters` artifact.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ClustersBody {
    pub params: ClusterParams,
    pub actions: ActionSet,
    pub topology: Topology,
    /// Sorted by (from, to).
    pub edges: Vec<ClusteredEdge>,
    /// The training videos, by scene index (what [`Origin`]s refer to).
    pub sources: Vec<Source>,
}

impl Body for ClustersBody {
    const KIND: ArtifactKind = ArtifactKind {
        magic: *b"CFCL",
        name: "clusters",
        // 9: the query's index has a tree per stimulus type, companions' included.
        schema_version: 9,
        remake: "crowdfit cluster examples.bin --maps maps.bin --out clusters.bin",
    };
}

impl ClustersBody {
    /// Representatives over all edges (constant edges count 0).
    pub fn total_reps(&self) -> usize {
        self.edges.iter().map(ClusteredEdge::reps_len).sum()
    }
}

/// The clustering descriptor: the subject's oldest sample, the nearest person (companion
/// or not) and the nearest POI at t (far sentinels when absent). A per-item jitter keeps coordinates
/// distinct, as kiddo's mutable tree cannot split more than a bucket of equal values.
pub fn descriptor(c: &Config, jitter: f64) -> [f64; 6] {
    let s0 = c.traj_pos(0)[0];
    let mut near = [[0.0, 9.0], [0.0, -9.0]];
    let mut best = [f64::INFINITY; 2];
    for (i, k) in c.kinds.iter().enumerate() {
        let p = c.stim_at_t(i);
        let d = p.length();
        let slot = usize::from(!k.is_person());
        if d < best[slot] {
            best[slot] = d;
            near[slot] = [p.x, p.y];
        }
    }
    [
        s0[0] * 2.0 + jitter,
        s0[1] * 2.0 + jitter,
        near[0][0] + jitter,
        near[0][1] + jitter,
        near[1][0] + jitter,
        near[1][1] + jitter,
    ]
}

/// Clusters one edge's examples (leader clustering in seeded order): each example joins
/// the most similar of its nearest representatives if Sim ≥ threshold, else founds one.
/// Returns the representatives, their weights and the index in `examples` of each one's
/// founder.
pub fn cluster_edge(
    examples: &[&Config],
    target: u16,
    maps: &Maps,
    topo: &Topology,
    p: &ClusterParams,
) -> (Vec<Config>, Vec<f64>, Vec<usize>) {
    cluster_weighted(examples, |_| 1.0, target, maps, topo, p)
}

/// [`cluster_edge`] of items that each weigh `weight(i)`: a representative's weight is the
/// sum of its members'. With every weight 1 the two are the same.
fn cluster_weighted(
    examples: &[&Config],
    weight: impl Fn(usize) -> f64,
    target: u16,
    maps: &Maps,
    topo: &Topology,
    p: &ClusterParams,
) -> (Vec<Config>, Vec<f64>, Vec<usize>) {
    let mut order: Vec<usize> = (0..examples.len()).collect();
    let mut rng =
        ChaCha8Rng::seed_from_u64(p.seed ^ (u64::from(target) << 32) ^ examples.len() as u64);
    for i in (1..order.len()).rev() {
        let j = (rng.next_u64() % (i as u64 + 1)) as usize;
        order.swap(i, j);
    }
    let mut reps: Vec<Config> = Vec::new();
    // In symmetric mode, the representatives' own prepared forms, so an example joins
    // one by the similarity the score will use: a lone example must not join a
    // representative with company (one way it matches it fully), or the lone
    // configurations' weight moves where no lone query finds it.
    let mut rep_prepared: Vec<Prepared> = Vec::new();
    let mut weights: Vec<f64> = Vec::new();
    let mut founders: Vec<usize> = Vec::new();
    let mut tree: MutableKdTree<f64, 6> = MutableKdTree::default();
    let mut w = Vec::new();
    let mut pq = Prepared::default();
    let sc = p.scoring(topo);
    let want =
        std::num::NonZero::new(p.candidates.max(1)).unwrap_or(std::num::NonZero::<usize>::MIN);
    for &i in &order {
        let e = examples[i];
        p.weights(maps, target, e, &mut w);
        pq.reset(&p.sim, e, &w);
        let d = descriptor(e, 0.0);
        let mut best: Option<(f64, usize)> = None;
        if !reps.is_empty() {
            for nn in tree
                .query(&d)
                .nearest_n::<SquaredEuclidean<f64>>(want)
                .execute()
            {
                let r = nn.item as usize;
                let pe = rep_prepared.get(r).filter(|_| p.symmetric);
                let s = pair_sim(&sc, Query::new(e, &pq), &reps[r], pe);
                if best.is_none_or(|(b, br)| s > b || (s == b && r < br)) {
                    best = Some((s, r));
                }
            }
        }
        match best {
            Some((s, r)) if s >= p.threshold => weights[r] += weight(i),
            _ => {
                let id = reps.len();
                // A rep the tree refuses is still kept; it is just never proposed as a
                // neighbour (deterministic either way).
                let _ = tree.add(&descriptor(e, id as f64 * 1e-9), id as u32);
                reps.push(e.clone());
                if p.symmetric {
                    rep_prepared.push(pq.clone());
                }
                weights.push(weight(i));
                founders.push(i);
            }
        }
    }
    (reps, weights, founders)
}

/// Clusters every edge of the examples. Edges are independent, so they are clustered in
/// parallel with the `parallel` feature; the output does not depend on it.
pub fn cluster_examples(ex: &ExamplesBody, maps: &Maps, p: &ClusterParams) -> ClustersBody {
    let mut by_edge: BTreeMap<(u16, u16), Vec<&Example>> = BTreeMap::new();
    for e in &ex.examples {
        by_edge.entry((e.from, e.to)).or_default().push(e);
    }
    let topology = Topology::from_edges(ex.actions.len(), by_edge.keys().copied());
    let jobs: Vec<((u16, u16), Vec<&Example>)> = by_edge.into_iter().collect();
    let one = |((from, to), examples): &((u16, u16), Vec<&Example>)| -> ClusteredEdge {
        let list: Vec<&Config> = examples.iter().map(|e| &e.config).collect();
        if *to == NONE
            && let NoneMode::Constant(c) = p.none_mode
        {
            return ClusteredEdge {
                from: *from,
                to: *to,
                examples: list.len() as u64,
                score: EdgeScore::Constant(c),
            };
        }
        let (reps, weights, founders) = cluster_edge(&list, *to, maps, &topology, p);
        let origins = founders
            .iter()
            .map(|&i| Origin {
                scene: examples[i].scene,
                track: examples[i].track,
                frame: examples[i].frame,
            })
            .collect();
        let index = EdgeIndex::build(&reps);
        let mut w = Vec::new();
        let prepared = if p.symmetric {
            reps.iter()
                .map(|r| {
                    p.weights(maps, *to, r, &mut w);
                    Prepared::new(&p.sim, r, &w)
                })
                .collect()
        } else {
            Vec::new()
        };
        ClusteredEdge {
            from: *from,
            to: *to,
            examples: list.len() as u64,
            score: EdgeScore::Clustered(Box::new(Clusters {
                reps,
                weights,
                origins,
                index,
                prepared,
            })),
        }
    };
    #[cfg(feature = "parallel")]
    let edges: Vec<ClusteredEdge> = {
        use rayon::prelude::*;
        jobs.par_iter().map(one).collect()
    };
    #[cfg(not(feature = "parallel"))]
    let edges: Vec<ClusteredEdge> = jobs.iter().map(one).collect();
    ClustersBody {
        params: p.clone(),
        actions: ex.actions.clone(),
        topology,
        edges,
        sources: ex
            .scenes
            .iter()
            .enumerate()
            .map(|(i, name)| Source {
                name: name.clone(),
                people: ex.people.get(i).cloned().unwrap_or_default(),
            })
            .collect(),
    }
}
