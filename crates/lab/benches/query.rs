//! Sim for one pair, and one decision's query (all out-edges of a node) at about 5k, 25k
//! and 50k training examples: the fast query over clustered representatives against the
//! exhaustive reference over every example (no clustering, no index).
//!
//! Run: `cargo bench -p crowdfit_lab --bench query`. See benches/README.md.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use crowdfit_cluster::{Prepared, Query, QueryScratch, similarity};

mod common;
use common::{decide_exhaustive, decide_fast, setup};

fn benches(cr: &mut Criterion) {
    let s = setup(60.0);
    let (_, q) = &s.queries[3];
    let e = &s.ex.examples[1000].config;
    let mut w = Vec::new();
    s.maps.weights(1, q, &mut w);
    let pq = Prepared::new(&s.clusters.params.sim, q, &w);
    cr.bench_function("sim_one_pair", |b| {
        b.iter(|| {
            black_box(similarity(
                &s.clusters.params.scoring(&s.clusters.topology),
                Query::new(black_box(q), &pq),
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
                .map(|e| e.reps_len())
                .sum::<usize>()
        );
        let mut g = cr.benchmark_group(format!("decision_{label}"));
        g.sample_size(10);
        let mut scratch = QueryScratch::default();
        let mut pq = Prepared::default();
        g.bench_function("fast", |b| {
            b.iter(|| {
                let mut t = 0.0;
                for (from, q) in &s.queries {
                    t += decide_fast(&s, *from, q, &mut scratch, &mut w, &mut pq);
                }
                black_box(t)
            })
        });
        g.bench_function("exhaustive", |b| {
            b.iter(|| {
                let mut t = 0.0;
                for (from, q) in &s.queries {
                    t += decide_exhaustive(&s, *from, q, &mut w, &mut pq);
                }
                black_box(t)
            })
        });
        g.finish();
    }
}

criterion_group!(query, benches);
criterion_main!(query);
