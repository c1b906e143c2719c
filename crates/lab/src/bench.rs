//! `bench scale`: the paper's §6.2 experiments and large crowds, each measured against a
//! crowd simulator's own step in the same run.
//!
//! Every live row steps an ORCA crowd (`crowdfit_sim::orca`, the `dodgy_2d` crate) and a
//! fitter on it frame by frame, as a game would: ORCA moves the agents, the fitter tags
//! them. Both are timed separately, interleaved in one process on the same thread pool,
//! so their ratio holds on a machine whose speed moves from day to day. Each row is
//! repeated and reported as the median with the range.

use std::fmt::Write as _;
use std::path::Path;
use std::sync::Arc;
use std::time::Instant;

use crowdfit_artifact::{Artifact, Provenance};
use crowdfit_cluster::{ClusterParams, cluster_examples};
use crowdfit_extract::{ExtractParams, extract};
use crowdfit_maps::{MapParams, build_maps};
use crowdfit_runtime::build::{
    GraphBody, GraphParams, build_graph, retimed, with_exhaustive_query,
};
use crowdfit_runtime::{
    AgentInput, Detail, Fitter, FitterParams, Graph, KernelQuery, Method, PoiInput, TimingMode,
    Vec2, id_of,
};
use crowdfit_sim::World;
use crowdfit_sim::orca::{OrcaCrowd, OrcaParams};
use crowdfit_sim::rules::RulesParams;
use crowdfit_sim::storefront::StorefrontParams;
use crowdfit_traj::Scene;

use crowdfit_pipeline::{Error, Observer, Quiet, Result};
use crowdfit_runtime::build::GraphParts;

/// What `bench scale` runs.
#[derive(Debug, Clone, PartialEq)]
pub struct ScaleOptions {
    /// A CI-sized run: the 5k graph, fewer frames, 1,000 agents at most.
    pub quick: bool,
    /// Repetitions of every row (the table gives the median and the range).
    pub reps: usize,
    /// Also build the 500k-example graph (ten store-front videos pooled) and run on it.
    pub huge_graph: bool,
    /// Also run 100,000 agents.
    pub hundred_thousand: bool,
    /// Run only the rows whose name contains this text (for profiling one row).
    pub only: Option<String>,
}

impl Default for ScaleOptions {
    fn default() -> Self {
        Self {
            quick: false,
            reps: 3,
            huge_graph: true,
            hundred_thousand: true,
            only: None,
        }
    }
}

/// The median and range of repeated measurements.
#[derive(Debug, Clone, Copy)]
struct Spread {
    median: f64,
    lo: f64,
    hi: f64,
}

fn spread(xs: &[f64]) -> Spread {
    let mut v = xs.to_vec();
    v.sort_by(f64::total_cmp);
    let n = v.len();
    let median = if n == 0 {
        f64::NAN
    } else if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    };
    Spread {
        median,
        lo: v.first().copied().unwrap_or(f64::NAN),
        hi: v.last().copied().unwrap_or(f64::NAN),
    }
}

/// One repetition of a row.
#[derive(Debug, Clone, Default)]
struct Rep {
    /// Seconds in the fitter (a live row: its steps; the file row: the whole `fit`).
    fit_s: f64,
    /// Seconds in ORCA's steps for the same agents and frames.
    orca_s: f64,
    /// Seconds in a fitter of the validity-checked random baseline on the same agents and
    /// frames: everything the fitter does but the query (`None`: the file row).
    random_s: Option<f64>,
    /// Decisions made (`None`: not counted, the file row).
    decisions: Option<u64>,
    agent_frames: u64,
    /// The slowest fitter frame, ms (`None`: the file row).
    max_frame_ms: Option<f64>,
    /// Over the first frames: (the fitter's s, the exact query's s, the exhaustive
    /// reference's s, whether the exact query's tags are the reference's).
    exhaustive: Option<(f64, f64, f64, bool)>,
    /// Seconds in the fitter over the second half of the frames.
    late_fit_s: f64,
    /// The share of evaluations whose evidence the graph's table held.
    table_hits: Option<f64>,
}

struct Row {
    name: String,
    examples: usize,
    /// Most agents at once.
    agents: usize,
    frames: usize,
    reps: Vec<Rep>,
    graph_mb: f64,
    peak_rss_mb: f64,
}

/// The process's peak resident memory since the last [`reset_peak_rss`], MB.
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

/// Starts a new peak of resident memory at the current use (Linux; elsewhere the peak
/// is that of the whole process so far).
fn reset_peak_rss() {
    let _ = std::fs::write("/proc/self/clear_refs", "5");
}

/// A graph of the bench with what the table says of it.
#[derive(Clone)]
struct BenchGraph {
    label: &'static str,
    graph: Arc<Graph>,
    examples: usize,
    mb: f64,
}

/// Preprocessing of one graph: (label, examples, seconds, MB).
type Prep = (&'static str, usize, f64, f64);

/// The store-front scene `seconds` long, `videos` times with seeds 1, 2, …, preprocessed
/// in memory into a graph.
fn graph_of(label: &'static str, seconds: f64, videos: u64) -> Result<(BenchGraph, Prep)> {
    let train: Vec<Scene> = (1..=videos)
        .map(|seed| {
            crowdfit_sim::storefront::generate(
                &StorefrontParams {
                    seconds,
                    ..StorefrontParams::default()
                },
                seed,
            )
            .scene
        })
        .collect();
    let refs: Vec<&Scene> = train.iter().collect();
    let t = Instant::now();
    let ex = extract(&refs, &ExtractParams::default())?;
    let maps = build_maps(&ex, &MapParams::default())?;
    let clusters = cluster_examples(&ex, &maps, &ClusterParams::defaults(ex.params.samples()));
    let n = ex.examples.len();
    let g = build_graph(&ex, maps, clusters, GraphParams::default())?;
    drop(ex);
    let secs = t.elapsed().as_secs_f64();
    let mb = encode_graph(&g)?.len() as f64 / (1024.0 * 1024.0);
    Ok((
        BenchGraph {
            label,
            graph: Arc::new(g),
            examples: n,
            mb,
        },
        (label, n, secs, mb),
    ))
}

/// The graph artifact's bytes (as `crowdfit preprocess` writes them).
fn encode_graph(g: &Graph) -> Result<Vec<u8>> {
    Ok(crowdfit_artifact::encode(&Artifact {
        provenance: Provenance::new("graph"),
        body: GraphBody { graph: g.clone() },
    })?)
}

/// A host's levels of detail as Unreal Mass sets them: by distance from a camera at the
/// world's centre, re-sorted every second, the nearest agents at full detail, the next
/// ones reduced to a look every 0.5 s and then every 1 s, the rest off.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DetailMix {
    pub full: usize,
    pub half_s: usize,
    pub one_s: usize,
}

impl DetailMix {
    /// Mass's default LOD tick rates: 100 full, 200 at 0.5 s, 300 at 1 s, the rest off.
    pub const MASS: DetailMix = DetailMix {
        full: 100,
        half_s: 200,
        one_s: 300,
    };

    /// The level of the agent `rank`-th nearest the camera.
    fn level(&self, rank: usize) -> Detail {
        if rank < self.full {
            Detail::Full
        } else if rank < self.full + self.half_s {
            Detail::Reduced(0.5)
        } else if rank < self.full + self.half_s + self.one_s {
            Detail::Reduced(1.0)
        } else {
            Detail::Off
        }
    }

    /// Sets every agent of `input` to its level by distance from `camera`, where it
    /// changed (the host's own work: not timed as the fitter's).
    fn apply(&self, fitter: &mut Fitter, input: &[AgentInput], camera: Vec2) -> Result<()> {
        let mut order: Vec<(f64, u64)> = input
            .iter()
            .map(|a| ((a.pos - camera).length_squared(), a.id))
            .collect();
        order.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        for (rank, &(_, id)) in order.iter().enumerate() {
            let d = self.level(rank);
            if fitter.detail(id) != Some(d) {
                fitter.set_detail(id, d)?;
            }
        }
        Ok(())
    }
}

/// Steps an ORCA crowd of `crowd`, a fitter and a fitter of the validity-checked random
/// baseline on it for `frames` frames; with `exhaustive_frames`, also a fitter with the
/// exact query and one with the exhaustive reference, until that many frames after the
/// agents first decide (before, nobody has the history to decide, so all cost alike),
/// and times them over those frames. With `mix`, the fitter's agents get a host's levels
/// of detail (and the random baseline, which decides on a clock, is not run).
#[allow(clippy::too_many_arguments)]
fn live_rep(
    g: &BenchGraph,
    crowd: &OrcaParams,
    seed: u64,
    frames: usize,
    exhaustive_frames: usize,
    params: &FitterParams,
    mix: Option<DetailMix>,
) -> Result<Rep> {
    // A graph of its own, so that every repetition starts with an empty evidence table
    // (a graph clone's table starts empty), as a game that just loaded its graph does.
    let graph = Arc::new((*g.graph).clone());
    let mut fast = Fitter::new(graph, params.clone())?;
    let exact_params = params.clone().with_kernel_query(KernelQuery::Exact);
    let mut reference = if exhaustive_frames > 0 {
        Some((
            Fitter::new(g.graph.clone(), exact_params.clone())?,
            Fitter::new(g.graph.clone(), with_exhaustive_query(exact_params))?,
        ))
    } else {
        None
    };
    // Everything but the query: the floor under any faster query.
    let mut random = if mix.is_none() {
        Some(Fitter::new(
            g.graph.clone(),
            params.clone().with_method(Method::RandomValidity),
        )?)
    } else {
        None
    };
    let mut random_s = 0.0;
    let mut orca = OrcaCrowd::new(crowd, seed);
    let camera = Vec2::new(crowd.world.length_m / 2.0, crowd.world.width_m / 2.0);
    let pois: Vec<PoiInput> = crowd
        .world
        .pois()
        .iter()
        .map(|p| PoiInput {
            id: id_of(&p.id),
            pos: p.pos,
        })
        .collect();
    let mut input: Vec<AgentInput> = Vec::new();
    let mut rep = Rep::default();
    let mut max_ms: f64 = 0.0;
    let (mut fast_first, mut exact_s, mut ex_s, mut same) = (0.0, 0.0, 0.0, true);
    let mut tags = Vec::new();
    // Agents decide once they have a full history.
    let warm = g.graph.extract_params().history_frames as usize + 1;
    let timed = warm..warm + exhaustive_frames;
    for fr in 0..frames {
        let t = Instant::now();
        orca.step();
        rep.orca_s += t.elapsed().as_secs_f64();
        input.clear();
        input.extend(orca.people().map(|(n, pos)| AgentInput {
            id: n,
            pos,
            heading: None,
        }));
        rep.agent_frames += input.len() as u64;
        let t = Instant::now();
        let step = fast.step(fr as i64, &input, &pois)?;
        let dt = t.elapsed().as_secs_f64();
        rep.fit_s += dt;
        if fr >= frames / 2 {
            rep.late_fit_s += dt;
        }
        max_ms = max_ms.max(dt * 1e3);
        if let Some(r) = random.as_mut() {
            let t = Instant::now();
            r.step(fr as i64, &input, &pois)?;
            random_s += t.elapsed().as_secs_f64();
        }
        if let Some((x, r)) = reference.as_mut().filter(|_| fr < timed.end) {
            tags.clear();
            tags.extend_from_slice(step.tags);
            let t = Instant::now();
            let exact = x.step(fr as i64, &input, &pois)?.tags.to_vec();
            let et = t.elapsed().as_secs_f64();
            let t = Instant::now();
            let other = r.step(fr as i64, &input, &pois)?;
            if timed.contains(&fr) {
                fast_first += dt;
                exact_s += et;
                ex_s += t.elapsed().as_secs_f64();
            }
            same &= other.tags == exact.as_slice();
        }
        if let Some(m) = &mix
            && fr % 25 == 0
        {
            // Once a second, after the step (the agents are present then): the levels
            // take effect from the next frame.
            m.apply(&mut fast, &input, camera)?;
        }
    }
    let st = fast.stats();
    rep.decisions = Some(st.decisions);
    let lookups = st.table_hits + st.table_misses;
    rep.table_hits = (lookups > 0).then(|| st.table_hits as f64 / lookups as f64);
    rep.random_s = random.map(|_| random_s);
    rep.max_frame_ms = Some(max_ms);
    rep.exhaustive = reference.map(|_| (fast_first, exact_s, ex_s, same));
    Ok(rep)
}

/// One live row: `reps` repetitions of the same crowd (seed `seed`) and fitters with
/// `params`.
#[allow(clippy::too_many_arguments)]
fn live_row(
    name: String,
    g: &BenchGraph,
    crowd: &OrcaParams,
    seed: u64,
    frames: usize,
    exhaustive_frames: usize,
    reps: usize,
    params: &FitterParams,
    mix: Option<DetailMix>,
    obs: &dyn Observer,
) -> Result<Row> {
    obs.note(&format!("bench scale: {name}"));
    reset_peak_rss();
    let mut out = Vec::new();
    for k in 0..reps {
        // The reference runs once: it is slow and its ratio moves little.
        let ef = if k == 0 { exhaustive_frames } else { 0 };
        out.push(live_rep(g, crowd, seed, frames, ef, params, mix)?);
    }
    Ok(Row {
        name,
        examples: g.examples,
        agents: crowd.agents,
        frames,
        reps: out,
        graph_mb: g.mb,
        peak_rss_mb: peak_rss_mb(),
    })
}

fn file_row_name(g: &BenchGraph, crowd: &RulesParams) -> String {
    format!(
        "`crowdfit fit`, {} at once with turnover, graph {}",
        crowd.agents, g.label
    )
}

/// The paper's densest case through the code path of `crowdfit fit`: the graph artifact
/// and a CSV are read from files, fitted and written, beside an ORCA crowd of as many
/// agents for as many frames.
fn file_row(
    g: &BenchGraph,
    crowd: &RulesParams,
    reps: usize,
    dir: &Path,
    obs: &dyn Observer,
) -> Result<Row> {
    let name = file_row_name(g, crowd);
    obs.note(&format!("bench scale: {name}"));
    let graph_path = dir.join("graph.bin");
    crowdfit_artifact::write_atomic(&graph_path, &encode_graph(&g.graph)?)?;
    let input = dir.join("crowd.csv");
    let scene = crowdfit_sim::rules::generate(crowd, 2);
    crowdfit_pipeline::inputs::write_scene(&input, &scene, None)?;
    let frames = (scene.frame_range().1 - scene.frame_range().0) as usize;
    let out = dir.join("fitted.csv");
    let orca_params = OrcaParams {
        agents: crowd.agents,
        world: crowd.world.clone(),
        ..OrcaParams::default()
    };
    reset_peak_rss();
    let mut list = Vec::new();
    for _ in 0..reps {
        let t = Instant::now();
        let graph = Arc::new(Graph::load(&graph_path)?);
        let scene = crowdfit_pipeline::inputs::scene_at(&input, graph.fps())?;
        let (fitted, targets) =
            crowdfit_pipeline::fit::fit_scene(graph, &scene, FitterParams::default(), &[], &Quiet)?;
        crowdfit_pipeline::inputs::write_scene(&out, &fitted, Some(&targets))?;
        let fit_s = t.elapsed().as_secs_f64();
        let agent_frames = scene.people.iter().map(|t| t.len() as u64).sum();
        let mut orca = OrcaCrowd::new(&orca_params, 2);
        let t = Instant::now();
        for _ in 0..frames {
            orca.step();
        }
        list.push(Rep {
            fit_s,
            orca_s: t.elapsed().as_secs_f64(),
            agent_frames,
            ..Rep::default()
        });
    }
    Ok(Row {
        name,
        examples: g.examples,
        agents: crowd.agents,
        frames,
        reps: list,
        graph_mb: g.mb,
        peak_rss_mb: peak_rss_mb(),
    })
}

/// A large area at about the store-front sidewalk's density (12 m² a person), without
/// windows.
fn large_world(agents: usize) -> World {
    let side = (agents as f64 * 12.0).sqrt();
    World {
        length_m: side * 2.0,
        width_m: side / 2.0,
        window_x_m: vec![],
        ..World::default()
    }
}

/// The bench's table as markdown and as CSV.
#[derive(Debug, Clone)]
pub struct ScaleReport {
    pub markdown: String,
    pub csv: String,
}

/// Replays the paper's §6.2 experiments (3000 frames; graphs from about 5k, 25k, 50k and
/// 500k examples; 6 to 40 agents with turnover in the store-front world, and the densest
/// case through `crowdfit fit`), plus 1,000, 10,000 and 100,000 agents in a large area;
/// every live row beside an ORCA crowd.
pub fn scale(o: &ScaleOptions, obs: &dyn Observer) -> Result<ScaleReport> {
    let quick = o.quick;
    let reps = o.reps.max(1);
    let frames = if quick { 250 } else { 3000 };
    let ex_frames = if quick { 50 } else { 500 };
    let mut rows = Vec::new();
    let mut prep = Vec::new();
    let wanted = |name: &str| o.only.as_ref().is_none_or(|w| name.contains(w.as_str()));
    let sizes: &[(&str, f64)] = if quick {
        &[("5k", 51.0)]
    } else {
        &[("5k", 51.0), ("25k", 255.0), ("50k", 420.0)]
    };
    let store = |agents: usize| OrcaParams {
        agents,
        ..OrcaParams::default()
    };
    let mut graphs = Vec::new();
    for &(label, s) in sizes {
        obs.note(&format!("bench scale: building the {label} graph"));
        let (g, p) = graph_of(label, s, 1)?;
        prep.push(p);
        graphs.push(g);
    }
    // Experiment 1: one crowd (20 agents) against graphs of growing size.
    for g in &graphs {
        let name = format!("graph {}, 20 agents", g.label);
        if !wanted(&name) {
            continue;
        }
        rows.push(live_row(
            name,
            g,
            &store(20),
            7,
            frames,
            ex_frames,
            reps,
            &FitterParams::default(),
            None,
            obs,
        )?);
    }
    let Some(g) = graphs.pop() else {
        return Err(Error::param("graphs", "at least one", "none"));
    };
    drop(graphs);
    // Experiment 2: density on the largest graph (its 20 agents are the row above).
    for agents in [6usize, 11, 40] {
        let name = format!("graph {}, {agents} agents", g.label);
        if (quick && agents != 40) || !wanted(&name) {
            continue;
        }
        rows.push(live_row(
            name,
            &g,
            &store(agents),
            8,
            frames,
            if agents == 40 { ex_frames } else { 0 },
            reps,
            &FitterParams::default(),
            None,
            obs,
        )?);
    }
    // The densest case as a user runs it.
    let densest = RulesParams {
        agents: 40,
        seconds: frames as f64 / 25.0,
        ..RulesParams::default()
    };
    if wanted(&file_row_name(&g, &densest)) {
        let dir = std::env::temp_dir().join(format!("crowdfit-bench-{}", std::process::id()));
        std::fs::create_dir_all(&dir).map_err(|e| Error::io("creating", &dir, e))?;
        let file = file_row(&g, &densest, reps, &dir, obs);
        let _ = std::fs::remove_dir_all(&dir);
        rows.push(file?);
    }
    // Large crowds in a large area.
    let mut large: Vec<(usize, usize, usize)> = if quick {
        vec![(1000, 50, 10)]
    } else {
        vec![(1000, 250, 50), (10_000, 250, 25)]
    };
    if o.hundred_thousand && !quick {
        large.push((100_000, 100, 10));
    }
    for (agents, big_frames, ef) in large {
        let crowd = OrcaParams {
            agents,
            world: large_world(agents),
            ..OrcaParams::default()
        };
        let name = format!("graph {}, {agents} agents, large area", g.label);
        let default = FitterParams::default();
        if wanted(&name) {
            rows.push(live_row(
                name, &g, &crowd, 9, big_frames, ef, reps, &default, None, obs,
            )?);
        }
        // A host's levels of detail, as Unreal Mass sets them by default.
        let name = format!(
            "graph {}, {agents} agents, large area, Mass detail (100 full, 200 at 0.5 s, \
             300 at 1 s, the rest off)",
            g.label
        );
        if agents == 100_000 && wanted(&name) {
            rows.push(live_row(
                name,
                &g,
                &crowd,
                9,
                big_frames,
                0,
                reps,
                &default,
                Some(DetailMix::MASS),
                obs,
            )?);
        }
        // The same timing model decided on a clock, every Δ (the matrix's `clocked`
        // column): what deciding on events bought.
        let name = format!("graph {}, {agents} agents, large area, clocked", g.label);
        if agents == 10_000 && wanted(&name) {
            let clocked = BenchGraph {
                graph: Arc::new(retimed(&g.graph, TimingMode::Clocked)),
                ..g.clone()
            };
            rows.push(live_row(
                name, &clocked, &crowd, 9, big_frames, ef, reps, &default, None, obs,
            )?);
        }
    }
    // Pooled videos: ten store-front videos of 420 s (last: building it leaves freed
    // memory the allocator keeps, which would count in the later rows' peak).
    if o.huge_graph && !quick && wanted("graph 500k") {
        obs.note("bench scale: building the 500k graph (ten videos pooled)");
        let (huge, p) = graph_of("500k", 420.0, 10)?;
        prep.push(p);
        for agents in [20usize, 40] {
            let name = format!("graph 500k, {agents} agents");
            if !wanted(&name) {
                continue;
            }
            rows.push(live_row(
                name,
                &huge,
                &store(agents),
                7,
                frames,
                if agents == 40 { 100 } else { 0 },
                reps,
                &FitterParams::default(),
                None,
                obs,
            )?);
        }
    }
    Ok(report(&prep, &rows, reps))
}

fn report(prep: &[Prep], rows: &[Row], reps: usize) -> ScaleReport {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "preprocessing (extract + maps + cluster + graph, in memory):"
    );
    for (label, n, t, mb) in prep {
        let _ = writeln!(
            out,
            "  {label}: {n} examples in {t:.2} s, graph artifact {mb:.1} MB"
        );
    }
    let _ = writeln!(
        out,
        "each row: median of {reps} runs, range in brackets; fit / ORCA is the fitter's time \
         over ORCA's for the same agents and frames, stepped interleaved; random-vm / ORCA the \
         same for the validity-checked random baseline, on a clock (what the fitter cost \
         without the query before decisions on events); decisions are evaluations and \
         changes on events; late frame ms is the mean over the second half of the frames; \
         table hits the share of evaluations whose evidence the graph's table held (every \
         run starts with an empty table); exact / fit and exhaustive / exact are the exact \
         query's time over the fitter's, and the exhaustive reference's over the exact \
         query's, over the first frames of decisions"
    );
    let _ = writeln!(
        out,
        "| run | examples | agents | frames | fit s | fit / ORCA | random-vm / ORCA | decisions/s | agent-frames/s | mean frame ms | late frame ms | max frame ms | graph MB | peak RSS MB | table hits | exact / fit | exhaustive / exact |"
    );
    let _ = writeln!(
        out,
        "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"
    );
    let mut csv = String::from(
        "run,examples,agents,frames,reps,fit_s,fit_s_min,fit_s_max,orca_s,fit_per_orca,fit_per_orca_min,fit_per_orca_max,decisions_per_s,agent_frames_per_s,mean_frame_ms,max_frame_ms,graph_mb,peak_rss_mb,exhaustive_ratio,exhaustive_same_tags,random_vm_per_orca,late_frame_ms,table_hits,exact_per_fit\n",
    );
    for r in rows {
        let of = |f: &dyn Fn(&Rep) -> Option<f64>| -> Option<Spread> {
            let v: Vec<f64> = r.reps.iter().filter_map(f).collect();
            (!v.is_empty()).then(|| spread(&v))
        };
        let fit = of(&|x| Some(x.fit_s));
        let orca = of(&|x| Some(x.orca_s));
        let ratio = of(&|x| Some(x.fit_s / x.orca_s.max(1e-12)));
        let random = of(&|x| x.random_s.map(|r| r / x.orca_s.max(1e-12)));
        let ds = of(&|x| x.decisions.map(|d| d as f64 / x.fit_s.max(1e-12)));
        let af = of(&|x| Some(x.agent_frames as f64 / x.fit_s.max(1e-12)));
        let mean = of(&|x| Some(x.fit_s * 1e3 / r.frames as f64));
        let late = of(&|x| Some(x.late_fit_s * 1e3 / (r.frames - r.frames / 2).max(1) as f64));
        let hits = of(&|x| x.table_hits);
        let max = r
            .reps
            .iter()
            .filter_map(|x| x.max_frame_ms)
            .reduce(f64::max);
        // (exhaustive / exact, same tags, exact / fit)
        let ex = r
            .reps
            .iter()
            .find_map(|x| x.exhaustive)
            .map(|(f, x, e, same)| (e / x.max(1e-12), same, x / f.max(1e-12)));
        let cell = |s: Option<Spread>, d: usize| {
            s.map_or(String::new(), |s| {
                format!("{:.d$} [{:.d$}–{:.d$}]", s.median, s.lo, s.hi)
            })
        };
        let plain =
            |s: Option<Spread>, d: usize| s.map_or(String::new(), |s| format!("{:.d$}", s.median));
        let _ = writeln!(
            out,
            "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {:.1} | {:.0} | {} | {} | {} |",
            r.name,
            r.examples,
            r.agents,
            r.frames,
            cell(fit, 2),
            cell(ratio, 2),
            plain(random, 2),
            plain(ds, 0),
            plain(af, 0),
            plain(mean, 2),
            plain(late, 2),
            max.map_or(String::new(), |m| format!("{m:.1}")),
            r.graph_mb,
            r.peak_rss_mb,
            hits.map_or(String::new(), |h| format!("{:.0}%", 100.0 * h.median)),
            ex.map_or(String::new(), |e| format!("{:.1}", e.2)),
            ex.map_or(String::new(), |(x, same, _)| format!(
                "{x:.1}{}",
                if same { "" } else { " (tags differ)" }
            )),
        );
        let num = |s: Option<f64>, d: usize| s.map_or(String::new(), |v| format!("{v:.d$}"));
        let fields = [
            r.reps.len().to_string(),
            num(fit.map(|s| s.median), 4),
            num(fit.map(|s| s.lo), 4),
            num(fit.map(|s| s.hi), 4),
            num(orca.map(|s| s.median), 4),
            num(ratio.map(|s| s.median), 4),
            num(ratio.map(|s| s.lo), 4),
            num(ratio.map(|s| s.hi), 4),
            num(ds.map(|s| s.median), 1),
            num(af.map(|s| s.median), 1),
            num(mean.map(|s| s.median), 4),
            num(max, 3),
            format!("{:.3}", r.graph_mb),
            format!("{:.1}", r.peak_rss_mb),
            num(ex.map(|e| e.0), 2),
            ex.map_or(String::new(), |e| e.1.to_string()),
            num(random.map(|s| s.median), 4),
            num(late.map(|s| s.median), 4),
            num(hits.map(|s| s.median), 4),
            num(ex.map(|e| e.2), 2),
        ];
        let _ = writeln!(
            csv,
            "\"{}\",{},{},{},{}",
            r.name.replace('"', "\"\""),
            r.examples,
            r.agents,
            r.frames,
            fields.join(",")
        );
    }
    ScaleReport { markdown: out, csv }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spread_is_the_median_and_range() {
        let s = spread(&[3.0, 1.0, 2.0]);
        assert_eq!((s.median, s.lo, s.hi), (2.0, 1.0, 3.0));
        let s = spread(&[4.0, 1.0, 2.0, 3.0]);
        assert_eq!(s.median, 2.5);
    }
}
