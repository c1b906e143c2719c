//! `bench scale`: the paper's §6.2 experiments and large crowds, measured.

use std::fmt::Write as _;
use std::sync::Arc;
use std::time::Instant;

use crowdfit_artifact::{Artifact, Provenance};
use crowdfit_cluster::{ClusterParams, cluster_examples};
use crowdfit_extract::{ExtractParams, extract};
use crowdfit_maps::{MapParams, build_maps};
use crowdfit_runtime::build::{GraphBody, GraphParams, build_graph, with_exhaustive_query};
use crowdfit_runtime::{Fitter, FitterParams, Graph, SceneFeed};
use crowdfit_sim::World;
use crowdfit_sim::rules::RulesParams;
use crowdfit_sim::storefront::StorefrontParams;
use crowdfit_traj::Scene;

use crate::{Observer, Result};

struct Row {
    name: String,
    examples: usize,
    agents: usize,
    frames: usize,
    wall_s: f64,
    decisions: u64,
    mean_frame_ms: f64,
    max_frame_ms: f64,
    graph_mb: f64,
    peak_rss_mb: f64,
    exhaustive_ratio: Option<f64>,
}

fn peak_rss_mb() -> f64 {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("VmHWM:"))
                .and_then(|l| l.split_whitespace().nth(1)?.parse::<f64>().ok())
        })
        .map_or(0.0, |kb| kb / 1024.0)
}

/// A graph of the bench with what the table says of it.
struct BenchGraph {
    label: &'static str,
    graph: Arc<Graph>,
    examples: usize,
    mb: f64,
}

fn graph_of(seconds: f64) -> Result<(Graph, usize, f64, f64)> {
    let train = crowdfit_sim::storefront::generate(
        &StorefrontParams {
            seconds,
            ..StorefrontParams::default()
        },
        1,
    )
    .scene;
    let t = Instant::now();
    let ex = extract(&[&train], &ExtractParams::default())?;
    let maps = build_maps(&ex, &MapParams::default())?;
    let clusters = cluster_examples(&ex, &maps, &ClusterParams::defaults(ex.params.samples()));
    let n = ex.examples.len();
    let g = build_graph(ex.params, ex.fps, maps, clusters, GraphParams::default())?;
    let secs = t.elapsed().as_secs_f64();
    let bytes = crowdfit_artifact::encode(&Artifact {
        provenance: Provenance::new("graph"),
        body: GraphBody { graph: g.clone() },
    })?;
    Ok((g, n, secs, bytes.len() as f64 / (1024.0 * 1024.0)))
}

/// Fits `scene` for `frames` frames; returns (wall s, decisions, mean ms, max ms).
fn run_fit(
    g: &Arc<Graph>,
    scene: &Scene,
    frames: usize,
    exhaustive: bool,
) -> Result<(f64, u64, f64, f64)> {
    let params = if exhaustive {
        with_exhaustive_query(FitterParams::default())
    } else {
        FitterParams::default()
    };
    let mut f = Fitter::new(g.clone(), params)?;
    let feed = SceneFeed::new(scene);
    let (f0, _) = scene.frame_range();
    let mut input = Vec::new();
    let mut max_ms: f64 = 0.0;
    let start = Instant::now();
    for fr in f0..f0 + frames as i64 {
        feed.agents_at(fr, &mut input);
        let t = Instant::now();
        f.step(fr, &input, &feed.pois)?;
        max_ms = max_ms.max(t.elapsed().as_secs_f64() * 1e3);
    }
    let wall = start.elapsed().as_secs_f64();
    Ok((
        wall,
        f.stats().decisions,
        wall * 1e3 / frames as f64,
        max_ms,
    ))
}

/// One row: fits `scene` for `frames` frames and, with `exhaustive_frames`, again for that
/// many frames with the exhaustive query, as a ratio of wall time per frame.
fn measure(
    name: String,
    g: &BenchGraph,
    scene: &Scene,
    agents: usize,
    frames: usize,
    exhaustive_frames: Option<usize>,
) -> Result<Row> {
    let (wall, decisions, mean, max) = run_fit(&g.graph, scene, frames, false)?;
    let exhaustive_ratio = match exhaustive_frames {
        Some(ef) => {
            Some(run_fit(&g.graph, scene, ef, true)?.0 / (wall * ef as f64 / frames as f64))
        }
        None => None,
    };
    Ok(Row {
        name,
        examples: g.examples,
        agents,
        frames,
        wall_s: wall,
        decisions,
        mean_frame_ms: mean,
        max_frame_ms: max,
        graph_mb: g.mb,
        peak_rss_mb: peak_rss_mb(),
        exhaustive_ratio,
    })
}

fn crowd(agents: usize, world: World, seconds: f64, seed: u64) -> Scene {
    crowdfit_sim::rules::generate(
        &RulesParams {
            seconds,
            agents,
            world,
            ..RulesParams::default()
        },
        seed,
    )
}

/// The bench's table as markdown and as CSV.
#[derive(Debug, Clone)]
pub struct ScaleReport {
    pub markdown: String,
    pub csv: String,
}

/// Replays the paper's §6.2 experiments (3000 frames; graphs from about 5k, 25k and 50k
/// examples; 6, 11, 20 and 40 agents in a small region) plus 1,000 and 10,000 agents in a
/// large area (`quick`: a CI-sized run, fewer frames, no 10,000-agent crowd).
pub fn scale(quick: bool, obs: &dyn Observer) -> Result<ScaleReport> {
    let frames = if quick { 250 } else { 3000 };
    let secs = frames as f64 / 25.0;
    let mut rows = Vec::new();
    let mut prep = Vec::new();
    let sizes: &[(&str, f64)] = if quick {
        &[("5k", 51.0)]
    } else {
        &[("5k", 51.0), ("25k", 255.0), ("50k", 420.0)]
    };
    let mut graphs = Vec::new();
    for &(label, s) in sizes {
        obs.note(&format!("bench scale: building the {label} graph"));
        let (g, n, t, mb) = graph_of(s)?;
        prep.push((label, n, t, mb));
        graphs.push(BenchGraph {
            label,
            graph: Arc::new(g),
            examples: n,
            mb,
        });
    }
    // Experiment 1: one crowd (20 agents) against graphs of growing size.
    let small = crowd(20, World::default(), secs, 7);
    for g in &graphs {
        obs.note(&format!("bench scale: 20 agents on the {} graph", g.label));
        rows.push(measure(
            format!("graph {}, 20 agents", g.label),
            g,
            &small,
            20,
            frames,
            (!quick).then_some(frames.min(500)),
        )?);
    }
    // Experiment 2: density on the largest graph.
    let Some(g) = graphs.last() else {
        return Ok(ScaleReport {
            markdown: String::new(),
            csv: String::new(),
        });
    };
    let label = g.label;
    for agents in [6usize, 11, 20, 40] {
        obs.note(&format!(
            "bench scale: {agents} agents on the {label} graph"
        ));
        let c = crowd(agents, World::default(), secs, 8);
        rows.push(measure(
            format!("graph {label}, {agents} agents"),
            g,
            &c,
            agents,
            frames,
            (!quick && agents == 40).then_some(500),
        )?);
    }
    // Large crowds in a large area (density about that of the store-front sidewalk).
    let large: &[usize] = if quick { &[1000] } else { &[1000, 10000] };
    for &agents in large {
        let big_frames = if quick { 50 } else { 250 };
        let side = (agents as f64 * 12.0).sqrt();
        let world = World {
            length_m: side * 2.0,
            width_m: side / 2.0,
            window_x_m: vec![],
            ..World::default()
        };
        obs.note(&format!("bench scale: simulating {agents} agents"));
        let c = crowd(agents, world, big_frames as f64 / 25.0 + 2.0, 9);
        obs.note(&format!(
            "bench scale: fitting {agents} agents for {big_frames} frames"
        ));
        rows.push(measure(
            format!("graph {label}, {agents} agents, large area"),
            g,
            &c,
            agents,
            big_frames,
            None,
        )?);
    }
    let mut out = String::new();
    let _ = writeln!(
        out,
        "preprocessing (extract + maps + cluster + graph, in memory):"
    );
    for (label, n, t, mb) in &prep {
        let _ = writeln!(
            out,
            "  {label}: {n} examples in {t:.2} s, graph artifact {mb:.1} MB"
        );
    }
    let _ = writeln!(
        out,
        "| run | examples | agents | frames | wall s | decisions/s | agent-frames/s | mean frame ms | max frame ms | graph MB | peak RSS MB | exhaustive / fast |"
    );
    let _ = writeln!(
        out,
        "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"
    );
    let mut csv_text = String::from(
        "run,examples,agents,frames,wall_s,decisions_per_s,agent_frames_per_s,mean_frame_ms,max_frame_ms,graph_mb,peak_rss_mb,exhaustive_ratio\n",
    );
    for r in &rows {
        let af = (r.agents * r.frames) as f64 / r.wall_s.max(1e-9);
        let ds = r.decisions as f64 / r.wall_s.max(1e-9);
        let ratio = r
            .exhaustive_ratio
            .map_or("-".to_owned(), |x| format!("{x:.1}"));
        // (value, decimals in the table, decimals in the CSV)
        let vals = [
            (r.wall_s, 2, 4),
            (ds, 0, 1),
            (af, 0, 1),
            (r.mean_frame_ms, 2, 4),
            (r.max_frame_ms, 1, 3),
            (r.graph_mb, 1, 3),
            (r.peak_rss_mb, 0, 1),
        ];
        let md: Vec<String> = vals.iter().map(|&(v, d, _)| format!("{v:.d$}")).collect();
        let cs: Vec<String> = vals.iter().map(|&(v, _, d)| format!("{v:.d$}")).collect();
        let _ = writeln!(
            out,
            "| {} | {} | {} | {} | {} | {ratio} |",
            r.name,
            r.examples,
            r.agents,
            r.frames,
            md.join(" | ")
        );
        let _ = writeln!(
            csv_text,
            "\"{}\",{},{},{},{},{}",
            r.name,
            r.examples,
            r.agents,
            r.frames,
            cs.join(","),
            r.exhaustive_ratio
                .map_or(String::new(), |x| format!("{x:.1}"))
        );
    }
    Ok(ScaleReport {
        markdown: out,
        csv: csv_text,
    })
}
