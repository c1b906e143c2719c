//! `crowdfit fit`: tag any trajectories with actions from a graph.

use std::collections::HashMap;
use std::path::PathBuf;

use anyhow::{Context, Result, bail};
use crowdfit_runtime::{Fitter, FitterParams, Graph, Method, SceneFeed, TargetId, id_of};
use crowdfit_traj::{Scene, write_csv};

use crate::inputs::{ReadOptions, load_scene};

/// How actions are chosen.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum MethodArg {
    /// the action graph
    Graph,
    /// baseline: random actions with the training frequencies
    Random,
    /// baseline: random actions filtered by the validity maps
    RandomVm,
}

/// Fit actions to trajectories with an action graph.
///
/// Reads any trajectories in the annotated CSV format (their tags are ignored; scene
/// artifacts, .vsp and obsmat work too) and writes the same rows, in canonical order,
/// with the fitted action in `action` and the agent or POI it is directed at in `target`.
/// The same input and seed give byte-identical output at any thread count and in any row
/// order.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Graph artifact (crowdfit preprocess writes DIR/graph.bin).
    #[arg(long)]
    pub graph: PathBuf,
    /// Trajectories to tag.
    #[arg(long)]
    pub input: PathBuf,
    /// Output annotated CSV with a `target` column.
    #[arg(long)]
    pub out: PathBuf,
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// W_none: scales the score of `none` (higher: fewer actions; 0: act whenever possible).
    #[arg(long, default_value_t = 1.0)]
    pub none_weight: f64,
    /// Scale one action's weight for every agent, `ACTION=W` (repeatable). Validity holds
    /// whatever the weights.
    #[arg(long = "weight", value_name = "ACTION=W")]
    pub weights: Vec<String>,
    /// Decide every this many frames (0: the graph's Δ). Leaving probabilities are scaled
    /// so action lengths stay those of the data.
    #[arg(long, default_value_t = 0)]
    pub decide_every: u32,
    #[arg(long, value_enum, default_value_t = MethodArg::Graph)]
    pub method: MethodArg,
}

/// Fits `scene` and returns it with fitted tags, and the per-track per-frame targets.
pub fn fit_scene(
    graph: Graph,
    scene: &Scene,
    params: FitterParams,
    weights: &[(String, f64)],
) -> Result<(Scene, Vec<Vec<Option<String>>>)> {
    let mut fitter = Fitter::new(graph, params)?;
    for (a, w) in weights {
        fitter.set_action_weight(a, *w)?;
    }
    let mut out = scene.clone();
    out.actions = fitter.graph().actions.clone();
    let names: HashMap<u64, &str> = scene
        .people
        .iter()
        .map(|t| (id_of(&t.id), t.id.as_str()))
        .chain(scene.pois.iter().map(|p| (id_of(&p.id), p.id.as_str())))
        .collect();
    if names.len() != scene.people.len() + scene.pois.len() {
        bail!("two ids of the input hash alike; rename one");
    }
    let feed = SceneFeed::new(scene);
    let index: HashMap<u64, usize> = feed
        .ids
        .iter()
        .enumerate()
        .map(|(i, &id)| (id, i))
        .collect();
    let mut targets: Vec<Vec<Option<String>>> =
        scene.people.iter().map(|t| vec![None; t.len()]).collect();
    let (f0, f1) = scene.frame_range();
    let mut input = Vec::new();
    for f in f0..f1 {
        feed.agents_at(f, &mut input);
        for (id, tag) in fitter.step(f, &input, &feed.pois) {
            let ti = index[id];
            let k = (f - out.people[ti].start_frame) as usize;
            out.people[ti].tags[k] = tag.action;
            targets[ti][k] = tag.target.map(|t| match t {
                TargetId::Agent(a) | TargetId::Poi(a) => names
                    .get(&a)
                    .map_or_else(|| a.to_string(), |s| (*s).to_owned()),
            });
        }
    }
    // Keep only the actions used, in canonical order (tracks are already canonical).
    out.canonicalize();
    Ok((out, targets))
}

pub fn parse_weights(list: &[String]) -> Result<Vec<(String, f64)>> {
    list.iter()
        .map(|kv| {
            let (k, v) = kv
                .split_once('=')
                .with_context(|| format!("--weight expects ACTION=W, found `{kv}`"))?;
            let v: f64 = v
                .parse()
                .with_context(|| format!("--weight `{kv}`: expected a number"))?;
            Ok((k.to_owned(), v))
        })
        .collect()
}

pub fn run(a: Args) -> Result<()> {
    let graph = Graph::load(&a.graph)?;
    let loaded = load_scene(
        &a.input,
        &ReadOptions {
            fps: graph.fps,
            ..ReadOptions::default()
        },
    )?;
    let params = FitterParams {
        seed: a.seed,
        decide_every: a.decide_every,
        none_weight: a.none_weight,
        method: match a.method {
            MethodArg::Graph => Method::Graph,
            MethodArg::Random => Method::Random,
            MethodArg::RandomVm => Method::RandomValidity,
        },
        ..FitterParams::default()
    };
    let start = std::time::Instant::now();
    let (scene, targets) = fit_scene(graph, &loaded.scene, params, &parse_weights(&a.weights)?)?;
    write_csv(&a.out, &scene, Some(&targets))
        .with_context(|| format!("writing {}", a.out.display()))?;
    let st = scene.action_stats();
    eprintln!(
        "fitted {} people over {} frames in {:.2} s: {} action instances; wrote {}",
        scene.people.len(),
        scene.frame_range().1 - scene.frame_range().0,
        start.elapsed().as_secs_f64(),
        st.total_action_instances(),
        a.out.display()
    );
    Ok(())
}
