//! Where the fast query's time goes, on the query bench's 64 held-out decisions (the same
//! setup as `benches/query.rs`) and on 300 decisions of a dense crowd (40 agents of the
//! rule-based crowd in the store-front world, seed 8, every out-edge of `none`):
//! per number of query stimuli, the time with each choice of search levels, the
//! representatives on the edges asked about and how many were scored; the time by the
//! size of the edge queried; the time against how far below λ a union of searches
//! searches; and how often each direction of the symmetric similarity rejects.
//!
//! Run: `cargo run --release -p crowdfit_cluster --example query_profile [-- SECONDS]`
//! (SECONDS of training scene, default 420: about 50k examples). Wall-clock times, so
//! expect a few percent of noise between runs.

#[path = "../benches/common/mod.rs"]
#[allow(dead_code)]
mod common;

use std::time::Instant;

use crowdfit_cluster::{ClusteredEdge, Levels, Prepared, Query, QueryScratch, similarity};
use crowdfit_extract::{Config, ExtractParams, extract};
use crowdfit_sim::rules::RulesParams;

const LOOPS: usize = 30;
/// Queries with this many stimuli or more share the last row.
const ROWS: usize = 6;

/// Runs every query against every out-edge of its node `LOOPS` times; returns the mean
/// ms per loop, representatives per loop and those scored per loop, and calls `edge` with
/// each edge query's size and ms (first loop only).
fn time(
    s: &common::Setup,
    queries: &[&(u16, Config)],
    scratch: &mut QueryScratch,
    mut edge: impl FnMut(&ClusteredEdge, f64),
) -> (f64, usize, usize) {
    let (mut w, mut pq) = (Vec::new(), Prepared::default());
    let (mut reps, mut scored) = (0, 0);
    let start = Instant::now();
    for l in 0..LOOPS {
        for (from, q) in queries {
            for e in s.clusters.edges.iter().filter(|e| e.from == *from) {
                let t = Instant::now();
                std::hint::black_box(common::edge_score(s, e, q, scratch, &mut w, &mut pq));
                if l == 0 {
                    edge(e, t.elapsed().as_secs_f64() * 1e3);
                    reps += e.reps_len();
                    scored += scratch.evaluated;
                }
            }
        }
    }
    let ms = start.elapsed().as_secs_f64() * 1e3 / LOOPS as f64;
    (ms, reps, scored)
}

fn scratch(levels: Levels, union_drop: Option<f64>) -> QueryScratch {
    let mut s = QueryScratch::default();
    s.levels = levels;
    s.union_drop = union_drop;
    s
}

fn main() {
    let seconds = match std::env::args().nth(1).map(|a| a.parse::<f64>()) {
        None => 420.0,
        Some(Ok(s)) if s > 0.0 => s,
        Some(_) => {
            eprintln!("usage: query_profile [SECONDS > 0]");
            std::process::exit(2);
        }
    };
    let s = common::setup(seconds);
    let c = &s.clusters;
    let p = &c.params;
    let crowd = crowdfit_sim::rules::generate(
        &RulesParams {
            seconds: 60.0,
            agents: 40,
            ..RulesParams::default()
        },
        8,
    );
    let dense_ex = extract(&[&crowd], &ExtractParams::default()).expect("extract");
    let dense: Vec<(u16, Config)> = dense_ex
        .examples
        .iter()
        .step_by(7)
        .take(300)
        .map(|e| (0, e.config.clone()))
        .collect();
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
            "| stimuli | decisions | representatives | scored (auto) | auto ms | intersection ms | union ms |"
        );
        println!("|---:|---:|---:|---:|---:|---:|---:|");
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
            let (mut reps, mut scored) = (0, 0);
            for (m, levels) in [Levels::Auto, Levels::Intersection, Levels::Union]
                .into_iter()
                .enumerate()
            {
                let (t, r, sc) = time(&s, &qs, &mut scratch(levels, None), |_, _| {});
                ms[m] = t;
                totals[m] += t;
                if m == 0 {
                    (reps, scored) = (r, sc);
                }
            }
            let label = if row == ROWS - 1 {
                format!("{row}+")
            } else {
                row.to_string()
            };
            println!(
                "| {label} | {} | {reps} | {scored} | {:.2} | {:.2} | {:.2} |",
                qs.len(),
                ms[0],
                ms[1],
                ms[2]
            );
        }
        println!(
            "| all | {} | | | {:.2} | {:.2} | {:.2} |",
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
        let (a, _, sa) = time(
            &s,
            &bench,
            &mut scratch(Levels::Auto, Some(drop)),
            |_, _| {},
        );
        let (b, _, sb) = time(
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
    println!();
    println!(
        "store-front: of {all} representatives on the edges asked about, {fwd_ok} have \
         Sim(Q, E) >= {floor}, {both_ok} of them also Sim(E, Q) >= {floor}"
    );
}
