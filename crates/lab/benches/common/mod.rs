//! The query bench's setup, shared by `benches/query.rs` and `examples/query_profile.rs` (which includes
//! it by path):
//! a training graph from the built-in store-front scene (seed 1) and 64 held-out queries
//! (seed 77, every 47th example), and one decision with either query.

use crowdfit_cluster::{
    ClusterParams, ClusteredEdge, ClustersBody, Prepared, Query, QueryScratch, cluster_examples,
    exhaustive_score,
};
use crowdfit_extract::{Config, ExamplesBody, ExtractParams, extract};
use crowdfit_maps::{MapParams, Maps, build_maps};
use crowdfit_sim::storefront::{StorefrontParams, generate};

pub struct Setup {
    pub ex: ExamplesBody,
    /// Every example prepared as a query for its own target (symmetric similarity).
    pub prepared: Vec<Prepared>,
    pub maps: Maps,
    pub clusters: ClustersBody,
    pub queries: Vec<(u16, Config)>,
}

pub fn setup(seconds: f64) -> Setup {
    let scene = |seconds: f64, seed: u64| {
        generate(
            &StorefrontParams {
                seconds,
                ..StorefrontParams::default()
            },
            seed,
        )
        .scene
    };
    let train = scene(seconds, 1);
    let ex = extract(&[&train], &ExtractParams::default()).expect("extract");
    let maps = build_maps(&ex, &MapParams::default()).expect("maps");
    let mut params = ClusterParams::defaults(ex.params.samples());
    // For measuring other settings (`examples/query_profile.rs`): CROWDFIT_ALPHA sets α
    // (β = 1 − α), CROWDFIT_CLUSTER_THRESHOLD the clustering threshold.
    let env = |k: &str| std::env::var(k).ok().and_then(|a| a.parse::<f64>().ok());
    if let Some(a) = env("CROWDFIT_ALPHA") {
        params.sim.alpha = a;
        params.sim.beta = 1.0 - a;
    }
    if let Some(t) = env("CROWDFIT_CLUSTER_THRESHOLD") {
        params.threshold = t;
    }
    let clusters = cluster_examples(&ex, &maps, &params);
    let held = extract(&[&scene(60.0, 77)], &ExtractParams::default()).expect("extract");
    let queries = held
        .examples
        .iter()
        .step_by(47)
        .take(64)
        .map(|e| {
            (
                ex.actions.id(held.actions.name(e.from)).unwrap_or(0),
                e.config.clone(),
            )
        })
        .collect();
    let mut w = Vec::new();
    let prepared = ex
        .examples
        .iter()
        .map(|e| {
            clusters.params.weights(&maps, e.to, &e.config, &mut w);
            Prepared::new(&clusters.params.sim, &e.config, &w)
        })
        .collect();
    Setup {
        ex,
        prepared,
        maps,
        clusters,
        queries,
    }
}

/// 300 decisions of a dense crowd at `none`: every 7th example of 40 agents of the
/// rule-based crowd in the store-front world (60 s, seed 8).
#[allow(dead_code, reason = "the examples use it; the bench does not")]
pub fn dense_queries() -> Vec<(u16, Config)> {
    let crowd = crowdfit_sim::rules::generate(
        &crowdfit_sim::rules::RulesParams {
            seconds: 60.0,
            agents: 40,
            ..crowdfit_sim::rules::RulesParams::default()
        },
        8,
    );
    let ex = extract(&[&crowd], &ExtractParams::default()).expect("extract");
    ex.examples
        .iter()
        .step_by(7)
        .take(300)
        .map(|e| (0, e.config.clone()))
        .collect()
}

/// The fast query's score of one edge for `q` (weights and prepared query into `w`, `pq`).
pub fn edge_score(
    s: &Setup,
    e: &ClusteredEdge,
    q: &Config,
    scratch: &mut QueryScratch,
    w: &mut Vec<f64>,
    pq: &mut Prepared,
) -> f64 {
    let p = &s.clusters.params;
    p.weights(&s.maps, e.to, q, w);
    pq.reset(&p.sim, q, w);
    match e.clusters() {
        Some(c) => c.score(&p.scoring(&s.clusters.topology), Query::new(q, pq), scratch),
        None => 0.0,
    }
}

/// One decision with the fast query: every out-edge of the query's node.
pub fn decide_fast(
    s: &Setup,
    from: u16,
    q: &Config,
    scratch: &mut QueryScratch,
    w: &mut Vec<f64>,
    pq: &mut Prepared,
) -> f64 {
    s.clusters
        .edges
        .iter()
        .filter(|e| e.from == from)
        .map(|e| edge_score(s, e, q, scratch, w, pq))
        .sum()
}

/// One decision with the exhaustive reference over the raw examples of every out-edge.
pub fn decide_exhaustive(
    s: &Setup,
    from: u16,
    q: &Config,
    w: &mut Vec<f64>,
    pq: &mut Prepared,
) -> f64 {
    let c = &s.clusters;
    let p = &c.params;
    let mut total = 0.0;
    for e in c.edges.iter().filter(|e| e.from == from) {
        p.weights(&s.maps, e.to, q, w);
        pq.reset(&p.sim, q, w);
        // The same score as the fast query: symmetric when the graph is.
        let items =
            s.ex.examples
                .iter()
                .zip(&s.prepared)
                .filter(|(x, _)| x.from == e.from && x.to == e.to)
                .map(|(x, pe)| (&x.config, 1.0, p.symmetric.then_some(pe)));
        total += exhaustive_score(&p.scoring(&c.topology), Query::new(q, pq), items);
    }
    total
}
