//! Where the fast query's time goes, on the query bench's 64 held-out decisions (the same
//! setup as `benches/query.rs`): per number of query stimuli, the time per decision with
//! each choice of search levels, the representatives on the edges asked about and how
//! many were scored; the time by the size of the edge queried; and how often each
//! direction of the symmetric similarity rejects.
//!
//! Run: `cargo run --release -p crowdfit_cluster --example query_profile [-- SECONDS]`
//! (SECONDS of training scene, default 420: about 50k examples). Wall-clock times, so
//! expect a few percent of noise between runs.

#[path = "../benches/common/mod.rs"]
#[allow(dead_code)]
mod common;

use std::time::Instant;

use crowdfit_cluster::{Levels, Prepared, QueryScratch, sim};

const LOOPS: usize = 50;
/// Queries with this many stimuli or more share the last row.
const ROWS: usize = 6;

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
    println!(
        "{} training examples, {} representatives, {} held-out decisions, {LOOPS} loops",
        s.ex.examples.len(),
        c.total_reps(),
        s.queries.len()
    );
    let mut w = Vec::new();
    let mut pq = Prepared::default();
    println!();
    println!(
        "| stimuli | decisions | representatives | scored (auto) | auto ms | intersection ms | union ms |"
    );
    println!("|---:|---:|---:|---:|---:|---:|---:|");
    let mut totals = [0.0; 3];
    for row in 0..ROWS {
        let qs: Vec<&(u16, crowdfit_extract::Config)> = s
            .queries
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
            let mut scratch = QueryScratch::default();
            scratch.levels = levels;
            let t = Instant::now();
            for _ in 0..LOOPS {
                for (from, q) in &qs {
                    for e in c.edges.iter().filter(|e| e.from == *from) {
                        p.weights(&s.maps, e.to, q, &mut w);
                        pq.reset(&p.sim, q, &w);
                        std::hint::black_box(e.index.score(
                            &p.sim,
                            &c.topology,
                            &p.kernel,
                            &pq,
                            q,
                            &e.reps,
                            &e.weights,
                            &e.prepared,
                            &mut scratch,
                        ));
                        if m == 0 {
                            reps += e.reps.len();
                            scored += scratch.evaluated;
                        }
                    }
                }
            }
            ms[m] = t.elapsed().as_secs_f64() * 1e3 / LOOPS as f64;
            totals[m] += ms[m];
        }
        let label = if row == ROWS - 1 {
            format!("{row}+")
        } else {
            row.to_string()
        };
        println!(
            "| {label} | {} | {} | {} | {:.2} | {:.2} | {:.2} |",
            qs.len(),
            reps / LOOPS,
            scored / LOOPS,
            ms[0],
            ms[1],
            ms[2]
        );
    }
    println!(
        "| all | {} | | | {:.2} | {:.2} | {:.2} |",
        s.queries.len(),
        totals[0],
        totals[1],
        totals[2]
    );
    // Time by the size of the edge queried (default levels).
    const SIZES: [(usize, usize); 5] = [
        (0, 50),
        (51, 200),
        (201, 800),
        (801, 2000),
        (2001, usize::MAX),
    ];
    let mut by_size = [(0usize, 0usize, 0.0f64); SIZES.len()];
    let mut scratch = QueryScratch::default();
    for _ in 0..LOOPS {
        for (from, q) in &s.queries {
            for e in c.edges.iter().filter(|e| e.from == *from) {
                p.weights(&s.maps, e.to, q, &mut w);
                pq.reset(&p.sim, q, &w);
                let t = Instant::now();
                std::hint::black_box(e.index.score(
                    &p.sim,
                    &c.topology,
                    &p.kernel,
                    &pq,
                    q,
                    &e.reps,
                    &e.weights,
                    &e.prepared,
                    &mut scratch,
                ));
                let ms = t.elapsed().as_secs_f64() * 1e3;
                if let Some(b) = SIZES
                    .iter()
                    .position(|&(lo, hi)| (lo..=hi).contains(&e.reps.len()))
                {
                    by_size[b].0 += 1;
                    by_size[b].1 += e.reps.len();
                    by_size[b].2 += ms;
                }
            }
        }
    }
    println!();
    println!("| representatives on the edge | edge queries | representatives | ms |");
    println!("|---|---:|---:|---:|");
    for (&(lo, hi), &(n, reps, ms)) in SIZES.iter().zip(&by_size) {
        let range = if hi == usize::MAX {
            format!("{lo}+")
        } else {
            format!("{lo}–{hi}")
        };
        println!(
            "| {range} | {} | {} | {:.2} |",
            n / LOOPS,
            reps / LOOPS,
            ms / LOOPS as f64
        );
    }
    // Which direction of min(Sim(Q, E), Sim(E, Q)) rejects, over every representative of
    // the edges asked about (exhaustively).
    let floor = p.kernel.floor;
    let (mut fwd_ok, mut both_ok, mut all) = (0, 0, 0);
    for (from, q) in &s.queries {
        for e in c.edges.iter().filter(|e| e.from == *from) {
            p.weights(&s.maps, e.to, q, &mut w);
            pq.reset(&p.sim, q, &w);
            for (r, rep) in e.reps.iter().enumerate() {
                all += 1;
                if sim(&p.sim, &c.topology, &pq, q, rep) >= floor {
                    fwd_ok += 1;
                    if e.prepared
                        .get(r)
                        .is_none_or(|pe| sim(&p.sim, &c.topology, pe, rep, q) >= floor)
                    {
                        both_ok += 1;
                    }
                }
            }
        }
    }
    println!();
    println!(
        "of {all} representatives on the edges asked about, {fwd_ok} have Sim(Q, E) >= {floor}, \
         {both_ok} of them also Sim(E, Q) >= {floor}"
    );
}
