//! Sim for one pair, and one decision's query (all out-edges of a node) at about 5k, 25k
//! and 50k training examples: the fast query over clustered representatives against the
//! exhaustive reference over every example (no clustering, no index).
//!
//! Run: `cargo bench -p crowdfit_cluster --bench query`. See benches/README.md.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use crowdfit_cluster::{
    ClusterParams, ClustersBody, Prepared, QueryScratch, cluster_examples, exhaustive_score, sim,
};
use crowdfit_extract::{Config, ExamplesBody, ExtractParams, extract};
use crowdfit_maps::{MapParams, Maps, build_maps};
use crowdfit_sim::storefront::{StorefrontParams, generate};

struct Setup {
    ex: ExamplesBody,
    /// Every example prepared as a query for its own target (symmetric similarity).
    prepared: Vec<Prepared>,
    maps: Maps,
    clusters: ClustersBody,
    queries: Vec<(u16, Config)>,
}

fn setup(seconds: f64) -> Setup {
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
    let clusters = cluster_examples(&ex, &maps, &ClusterParams::defaults(ex.params.samples()));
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

/// One decision with the fast query: every out-edge of the query's node.
fn decide_fast(
    s: &Setup,
    from: u16,
    q: &Config,
    scratch: &mut QueryScratch,
    w: &mut Vec<f64>,
) -> f64 {
    let c = &s.clusters;
    let p = &c.params;
    let mut total = 0.0;
    for e in c.edges.iter().filter(|e| e.from == from) {
        s.clusters.params.weights(&s.maps, e.to, q, w);
        let pq = Prepared::new(&p.sim, q, w);
        total += e.index.score(
            &p.sim,
            &c.topology,
            &p.kernel,
            &pq,
            q,
            &e.reps,
            &e.weights,
            &e.prepared,
            scratch,
        );
    }
    total
}

/// One decision with the exhaustive reference over the raw examples of every out-edge.
fn decide_exhaustive(s: &Setup, from: u16, q: &Config, w: &mut Vec<f64>) -> f64 {
    let c = &s.clusters;
    let p = &c.params;
    let mut total = 0.0;
    for e in c.edges.iter().filter(|e| e.from == from) {
        s.clusters.params.weights(&s.maps, e.to, q, w);
        let pq = Prepared::new(&p.sim, q, w);
        // The same score as the fast query: symmetric when the graph is.
        let symmetric = p.symmetric;
        let items =
            s.ex.examples
                .iter()
                .zip(&s.prepared)
                .filter(|(x, _)| x.from == e.from && x.to == e.to)
                .map(|(x, pe)| (&x.config, 1.0, symmetric.then_some(pe)));
        total += exhaustive_score(&p.sim, &c.topology, &p.kernel, &pq, q, items);
    }
    total
}

fn benches(cr: &mut Criterion) {
    let s = setup(60.0);
    let (_, q) = &s.queries[3];
    let e = &s.ex.examples[1000].config;
    let mut w = Vec::new();
    s.maps.weights(1, q, &mut w);
    let pq = Prepared::new(&s.clusters.params.sim, q, &w);
    cr.bench_function("sim_one_pair", |b| {
        b.iter(|| {
            black_box(sim(
                &s.clusters.params.sim,
                &s.clusters.topology,
                &pq,
                black_box(q),
                black_box(e),
            ))
        })
    });
    for (label, seconds) in [("5k", 51.0), ("25k", 255.0), ("50k", 420.0)] {
        let s = setup(seconds);
        eprintln!(
            "{label}: {} examples, {} representatives ({} not leading to none)",
            s.ex.examples.len(),
            s.clusters.total_reps(),
            s.clusters
                .edges
                .iter()
                .filter(|e| e.to != 0)
                .map(|e| e.reps.len())
                .sum::<usize>()
        );
        let mut g = cr.benchmark_group(format!("decision_{label}"));
        g.sample_size(10);
        let mut scratch = QueryScratch::default();
        g.bench_function("fast", |b| {
            b.iter(|| {
                let mut t = 0.0;
                for (from, q) in &s.queries {
                    t += decide_fast(&s, *from, q, &mut scratch, &mut w);
                }
                black_box(t)
            })
        });
        g.bench_function("exhaustive", |b| {
            b.iter(|| {
                let mut t = 0.0;
                for (from, q) in &s.queries {
                    t += decide_exhaustive(&s, *from, q, &mut w);
                }
                black_box(t)
            })
        });
        g.finish();
    }
}

criterion_group!(query, benches);
criterion_main!(query);
