//! Where the fast query's time goes, on the query bench's 64 held-out decisions (the same
//! setup as `benches/query.rs`) and on 300 decisions of a dense crowd (40 agents of the
//! rule-based crowd in the store-front world, seed 8, every out-edge of `none`):
//! per number of query stimuli, the time with each choice of search levels, the
//! representatives on the edges asked about and how many were scored; the time by the
//! size of the edge queried; the time against how far below λ a union of searches
//! searches; how often each direction of the symmetric similarity rejects; and an
//! approximate query (coarser representatives) against the exact one.
//!
//! Run: `cargo run --release -p crowdfit_lab --example query_profile [-- SECONDS
//! [FLOOR]]` (SECONDS of training scene, default 420: about 50k examples; FLOOR, the
//! kernel floor to score with, default the graph's 0.8, to measure what another floor
//! would cost). Wall-clock times, so expect a few percent of noise between runs.

#[path = "../benches/common/mod.rs"]
#[allow(dead_code)]
mod common;

use std::time::Instant;

use crowdfit_cluster::{ClusteredEdge, Levels, Prepared, Query, QueryScratch, similarity};
use crowdfit_extract::Config;

const LOOPS: usize = 30;
/// Queries with this many stimuli or more share the last row.
const ROWS: usize = 6;

/// Runs every query against every out-edge of its node `LOOPS` times; returns the mean
/// ms per loop and, per loop, the representatives, those the searches returned (once per
/// search) and those scored, and calls `edge` with
/// each edge query's size and ms (first loop only).
fn time(
    s: &common::Setup,
    queries: &[&(u16, Config)],
    scratch: &mut QueryScratch,
    mut edge: impl FnMut(&ClusteredEdge, f64),
) -> (f64, usize, usize, usize) {
    let (mut w, mut pq) = (Vec::new(), Prepared::default());
    let (mut reps, mut found, mut scored) = (0, 0, 0);
    let start = Instant::now();
    for l in 0..LOOPS {
        for (from, q) in queries {
            for e in s.clusters.edges.iter().filter(|e| e.from == *from) {
                let t = Instant::now();
                std::hint::black_box(common::edge_score(s, e, q, scratch, &mut w, &mut pq));
                if l == 0 {
                    edge(e, t.elapsed().as_secs_f64() * 1e3);
                    reps += e.reps_len();
                    found += scratch.found;
                    scored += scratch.evaluated;
                }
            }
        }
    }
    let ms = start.elapsed().as_secs_f64() * 1e3 / LOOPS as f64;
    (ms, reps, found, scored)
}

fn scratch(levels: Levels, union_drop: Option<f64>) -> QueryScratch {
    let mut s = QueryScratch::default();
    s.levels = levels;
    s.union_drop = union_drop;
    s
}

fn main() {
    let usage = || -> ! {
        eprintln!("usage: query_profile [SECONDS > 0 [FLOOR in (0, 1)]]");
        std::process::exit(2);
    };
    let arg = |i: usize| std::env::args().nth(i).map(|a| a.parse::<f64>());
    let seconds = match arg(1) {
        None => 420.0,
        Some(Ok(s)) if s > 0.0 => s,
        Some(_) => usage(),
    };
    let mut s = common::setup(seconds);
    match arg(2) {
        None => {}
        // The floor only scores: the clustering does not read it.
        Some(Ok(f)) if f > 0.0 && f < 1.0 => s.clusters.params.kernel.floor = f,
        Some(_) => usage(),
    }
    let c = &s.clusters;
    let p = &c.params;
    let dense = common::dense_queries();
    println!(
        "{} training examples, {} representatives; {} held-out decisions (store-front) and \
         {} dense ones (40-agent crowd); {LOOPS} loops",
        s.ex.examples.len(),
        c.total_reps(),
        s.queries.len(),
        dense.len()
    );
    for (label, queries) in [("store-front", &s.queries), ("dense crowd", &dense)] {
        println!();
        println!("{label}:");
        println!();
        println!(
            "| stimuli | decisions | representatives | found by the searches (auto) | scored (auto) | auto ms | intersection ms | union ms |"
        );
        println!("|---:|---:|---:|---:|---:|---:|---:|---:|");
        let mut totals = [0.0; 3];
        for row in 0..ROWS {
            let qs: Vec<&(u16, Config)> = queries
                .iter()
                .filter(|(_, q)| q.stimuli().min(ROWS - 1) == row)
                .collect();
            if qs.is_empty() {
                continue;
            }
            let mut ms = [0.0; 3];
            let (mut reps, mut found, mut scored) = (0, 0, 0);
            for (m, levels) in [Levels::Auto, Levels::Intersection, Levels::Union]
                .into_iter()
                .enumerate()
            {
                let (t, r, f, sc) = time(&s, &qs, &mut scratch(levels, None), |_, _| {});
                ms[m] = t;
                totals[m] += t;
                if m == 0 {
                    (reps, found, scored) = (r, f, sc);
                }
            }
            let label = if row == ROWS - 1 {
                format!("{row}+")
            } else {
                row.to_string()
            };
            println!(
                "| {label} | {} | {reps} | {found} | {scored} | {:.2} | {:.2} | {:.2} |",
                qs.len(),
                ms[0],
                ms[1],
                ms[2]
            );
        }
        println!(
            "| all | {} | | | | {:.2} | {:.2} | {:.2} |",
            queries.len(),
            totals[0],
            totals[1],
            totals[2]
        );
    }
    let bench: Vec<&(u16, Config)> = s.queries.iter().collect();
    let dense_refs: Vec<&(u16, Config)> = dense.iter().collect();
    // How far below λ the union searches (default levels otherwise).
    println!();
    println!("| union level drop below λ | store-front ms | scored | dense ms | scored |");
    println!("|---:|---:|---:|---:|---:|");
    for drop in [0.0, 0.05, 0.1, 0.15, 0.2, 0.3] {
        let (a, _, _, sa) = time(
            &s,
            &bench,
            &mut scratch(Levels::Auto, Some(drop)),
            |_, _| {},
        );
        let (b, _, _, sb) = time(
            &s,
            &dense_refs,
            &mut scratch(Levels::Auto, Some(drop)),
            |_, _| {},
        );
        println!("| {drop} | {a:.2} | {sa} | {b:.2} | {sb} |");
    }
    // Time by the size of the edge queried (default levels, store-front decisions).
    const SIZES: [(usize, usize); 5] = [
        (0, 50),
        (51, 200),
        (201, 800),
        (801, 2000),
        (2001, usize::MAX),
    ];
    let mut by_size = [(0usize, 0usize, 0.0f64); SIZES.len()];
    time(&s, &bench, &mut QueryScratch::default(), |e, ms| {
        if let Some(b) = SIZES
            .iter()
            .position(|&(lo, hi)| (lo..=hi).contains(&e.reps_len()))
        {
            by_size[b].0 += 1;
            by_size[b].1 += e.reps_len();
            by_size[b].2 += ms;
        }
    });
    println!();
    println!("| representatives on the edge | edge queries | representatives | ms |");
    println!("|---|---:|---:|---:|");
    for (&(lo, hi), &(n, reps, ms)) in SIZES.iter().zip(&by_size) {
        let range = if hi == usize::MAX {
            format!("{lo}+")
        } else {
            format!("{lo}–{hi}")
        };
        println!("| {range} | {n} | {reps} | {ms:.2} |");
    }
    // Which direction of min(Sim(Q, E), Sim(E, Q)) rejects, over every representative of
    // the edges asked about (exhaustively).
    let floor = p.kernel.floor;
    let (mut w, mut pq) = (Vec::new(), Prepared::default());
    let (mut fwd_ok, mut both_ok, mut all) = (0, 0, 0);
    for (from, q) in &s.queries {
        for e in c.edges.iter().filter(|e| e.from == *from) {
            p.weights(&s.maps, e.to, q, &mut w);
            pq.reset(&p.sim, q, &w);
            let Some(cl) = e.clusters() else {
                continue;
            };
            let sc = p.scoring(&c.topology);
            for (r, rep) in cl.reps.iter().enumerate() {
                all += 1;
                if similarity(&sc, Query::new(q, &pq), rep) >= floor {
                    fwd_ok += 1;
                    if cl
                        .prepared
                        .get(r)
                        .is_none_or(|pe| similarity(&sc, Query::new(rep, pe), q) >= floor)
                    {
                        both_ok += 1;
                    }
                }
            }
        }
    }
    approximate(&s, &[("store-front", &bench), ("dense crowd", &dense_refs)]);
    println!();
    println!(
        "store-front: of {all} representatives on the edges asked about, {fwd_ok} have \
         Sim(Q, E) >= {floor}, {both_ok} of them also Sim(E, Q) >= {floor}"
    );
}

/// An approximate query, measured and rejected (`docs/results.md`): every edge's
/// representatives clustered again at a threshold
/// ([`crowdfit_cluster::Clusters::coarsen`]), against the exact query: the
/// representatives left, the time of the decisions (ms per pass over the set) and the
/// total variation distance between the two queries' distributions over the node's
/// out-edges, per decision (scores normalised; validity and weights left out).
fn approximate(s: &common::Setup, sets: &[(&str, &[&(u16, Config)])]) {
    let c = &s.clusters;
    let p = &c.params;
    let sc = p.scoring(&c.topology);
    let (mut w, mut pq) = (Vec::new(), Prepared::default());
    let mut scratch = QueryScratch::default();
    // Scores of every out-edge of `from` with `edges`, normalised.
    let mut dist = |edges: &[(u16, Option<crowdfit_cluster::Clusters>)], from: u16, q: &Config| {
        let mut v: Vec<f64> = c
            .edges
            .iter()
            .zip(edges)
            .filter(|(e, _)| e.from == from)
            .map(|(e, (_, cl))| {
                p.weights(&s.maps, e.to, q, &mut w);
                pq.reset(&p.sim, q, &w);
                cl.as_ref()
                    .or(e.clusters())
                    .map_or(0.0, |cl| cl.score(&sc, Query::new(q, &pq), &mut scratch))
            })
            .collect();
        let total: f64 = v.iter().sum();
        if total > 0.0 {
            v.iter_mut().for_each(|x| *x /= total);
        }
        v
    };
    let exact: Vec<(u16, Option<crowdfit_cluster::Clusters>)> =
        c.edges.iter().map(|e| (e.to, None)).collect();
    let exact_dists: Vec<Vec<Vec<f64>>> = sets
        .iter()
        .map(|(_, queries)| {
            queries
                .iter()
                .map(|(from, q)| dist(&exact, *from, q))
                .collect()
        })
        .collect();
    println!();
    println!(
        "| coarsening threshold | representatives | {} |",
        sets.iter()
            .map(|(l, _)| format!("{l} ms | {l} TV mean | {l} TV max"))
            .collect::<Vec<_>>()
            .join(" | ")
    );
    println!("|---:|---:|{}", "---:|---:|---:|".repeat(sets.len()));
    for threshold in [
        None,
        Some(0.95),
        Some(0.93),
        Some(0.9),
        Some(0.87),
        Some(0.85),
    ] {
        let edges: Vec<(u16, Option<crowdfit_cluster::Clusters>)> = match threshold {
            None => exact.clone(),
            Some(t) => c
                .edges
                .iter()
                .map(|e| {
                    (
                        e.to,
                        e.clusters()
                            .map(|cl| cl.coarsen(e.to, &s.maps, &c.topology, p, t)),
                    )
                })
                .collect(),
        };
        let reps: usize = c
            .edges
            .iter()
            .zip(&edges)
            .map(|(e, (_, cl))| cl.as_ref().map_or(e.reps_len(), |cl| cl.reps.len()))
            .sum();
        let mut cells = Vec::new();
        for ((_, queries), exact_dist) in sets.iter().zip(&exact_dists) {
            let start = Instant::now();
            let mut dists = Vec::new();
            for _ in 0..LOOPS / 3 {
                dists.clear();
                dists.extend(queries.iter().map(|(from, q)| dist(&edges, *from, q)));
            }
            let ms = start.elapsed().as_secs_f64() * 1e3 / (LOOPS / 3) as f64;
            let tv: Vec<f64> = dists
                .iter()
                .zip(exact_dist)
                .map(|(a, b)| 0.5 * a.iter().zip(b).map(|(x, y)| (x - y).abs()).sum::<f64>())
                .collect();
            let mean = tv.iter().sum::<f64>() / tv.len().max(1) as f64;
            let max = tv.iter().copied().fold(0.0, f64::max);
            cells.push((ms, mean, max));
        }
        let label = threshold.map_or("exact".to_string(), |t| t.to_string());
        println!(
            "| {label} | {reps} | {} |",
            cells
                .iter()
                .map(|(ms, mean, max)| format!("{ms:.2} | {mean:.4} | {max:.4}"))
                .collect::<Vec<_>>()
                .join(" | ")
        );
    }
}
