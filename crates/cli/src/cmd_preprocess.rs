//! `crowdfit graph` and `crowdfit preprocess`: the action graph, and the whole
//! make-style pipeline import → extract → maps → cluster → graph.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use crowdfit_artifact::Artifact;
use crowdfit_cluster::ClustersBody;
use crowdfit_extract::ExamplesBody;
use crowdfit_maps::MapsBody;
use crowdfit_runtime::{GraphBody, GraphParams, build_graph};
use crowdfit_traj::SceneBody;

use crate::cmd_cluster::ClusterFlags;
use crate::cmd_extract::ExtractFlags;
use crate::cmd_maps::MapFlags;
use crate::inputs::{Format, ReadOptions, import_provenance, load_scene, resolve_format};
use crate::stage::{self, Outcome};

/// Graph-building parameters.
#[derive(Debug, Clone, clap::Args)]
pub struct GraphFlags {
    /// Minimal length (frames) of one action, `ACTION=F` (repeatable): its shortest
    /// animation cycle. An action never ends earlier unless its validity fails.
    #[arg(long = "min-len", value_name = "ACTION=F")]
    pub min_len: Vec<String>,
    /// Minimal length of every other action, frames.
    #[arg(long, default_value_t = 12)]
    pub default_min_len_frames: u32,
}

impl GraphFlags {
    pub fn params(&self) -> Result<GraphParams> {
        let mut min_len = Vec::new();
        for kv in &self.min_len {
            let Some((k, v)) = kv.split_once('=') else {
                bail!("--min-len expects ACTION=FRAMES, found `{kv}`");
            };
            let v: u32 = v
                .parse()
                .with_context(|| format!("--min-len `{kv}`: expected whole frames"))?;
            min_len.push((k.to_owned(), v));
        }
        Ok(GraphParams {
            min_len_frames: min_len,
            default_min_len_frames: self.default_min_len_frames,
        })
    }
}

/// Build the action graph from examples, maps and clusters.
#[derive(Debug, clap::Args)]
pub struct GraphArgs {
    pub examples: PathBuf,
    #[arg(long)]
    pub maps: PathBuf,
    #[arg(long)]
    pub clusters: PathBuf,
    #[command(flatten)]
    pub flags: GraphFlags,
    #[arg(long)]
    pub force: bool,
    /// Output graph artifact.
    #[arg(long)]
    pub out: PathBuf,
}

/// Runs the graph stage.
pub fn graph_stage(
    examples: &Path,
    maps: &Path,
    clusters: &Path,
    flags: &GraphFlags,
    out: &Path,
    force: bool,
) -> Result<Outcome> {
    let params = flags.params()?;
    let prov = stage::provenance("graph", &params.describe())
        .input("examples", stage::input_digest(examples)?)
        .input("maps", stage::input_digest(maps)?)
        .input("clusters", stage::input_digest(clusters)?);
    stage::run::<GraphBody>("graph", out, prov, force, |bar| {
        bar.set_message("reading stage artifacts");
        let ex: Artifact<ExamplesBody> = crowdfit_artifact::read(examples)?;
        let m: Artifact<MapsBody> = crowdfit_artifact::read(maps)?;
        let c: Artifact<ClustersBody> = crowdfit_artifact::read(clusters)?;
        bar.set_message("building the action graph");
        Ok(GraphBody {
            graph: build_graph(ex.body.params, ex.body.fps, m.body.maps, c.body, params)?,
        })
    })
}

pub fn run_graph(a: GraphArgs) -> Result<()> {
    graph_stage(&a.examples, &a.maps, &a.clusters, &a.flags, &a.out, a.force)?;
    let g: Artifact<GraphBody> = crowdfit_artifact::read(&a.out)?;
    print!("{}", graph_summary(&g.body));
    Ok(())
}

/// Nodes, edges and validity regions of a graph.
pub fn graph_summary(g: &GraphBody) -> String {
    use std::fmt::Write as _;
    let g = &g.graph;
    let mut s = String::new();
    let reps: usize = g.edges.iter().map(|e| e.reps.len()).sum();
    let constrained = (0..g.actions.len() as u16)
        .filter(|&a| g.maps.constrained(a))
        .count();
    let _ = writeln!(
        s,
        "action graph: {} nodes, {} edges (self-edges included), {reps} representatives, {constrained} actions with a validity region",
        g.nodes.iter().filter(|n| !n.out_edges.is_empty()).count(),
        g.edge_count()
    );
    s
}

/// Run the whole preprocessing pipeline: import → extract → maps → cluster → graph.
///
/// Each input is one video: its own scene (nobody interacts across files); their
/// examples are pooled into one graph. Every artifact is written into DIR. Run again with
/// nothing changed and nothing is recomputed; change a parameter and only the stages
/// after it rerun.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Annotated inputs: CSV (or .vsp/obsmat with tags none) or scene artifacts.
    #[arg(required = true)]
    pub inputs: Vec<PathBuf>,
    /// Output folder for every artifact.
    #[arg(long)]
    pub out: PathBuf,
    #[command(flatten)]
    pub extract: ExtractFlags,
    #[command(flatten)]
    pub maps: MapFlags,
    #[command(flatten)]
    pub cluster: ClusterFlags,
    #[command(flatten)]
    pub graph: GraphFlags,
    /// Recompute every stage.
    #[arg(long)]
    pub force: bool,
}

/// Runs the pipeline; returns the graph path and whether anything was recomputed.
pub fn preprocess(a: &Args) -> Result<(PathBuf, bool)> {
    std::fs::create_dir_all(&a.out).with_context(|| format!("creating {}", a.out.display()))?;
    let mut scenes = Vec::new();
    let mut any = false;
    for (i, input) in a.inputs.iter().enumerate() {
        let stem = input
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default();
        if Format::guess(input) == Some(Format::Scene) {
            scenes.push(input.clone());
            continue;
        }
        let out = a.out.join(format!("scene-{i:02}-{stem}.bin"));
        let opts = ReadOptions {
            fps: a.extract.fps,
            ..ReadOptions::default()
        };
        // The import's provenance needs the input's digest only.
        let format = resolve_format(input, &opts)?;
        let prov = import_provenance(input, &opts, format, crowdfit_artifact::digest_file(input)?)?;
        let o = stage::run::<SceneBody>("import", &out, prov, a.force, |bar| {
            bar.set_message(format!("reading {}", input.display()));
            let loaded = load_scene(input, &opts)?;
            Ok(SceneBody {
                scene: loaded.scene,
                report: loaded.report,
            })
        })?;
        any |= !o.up_to_date;
        scenes.push(out);
    }
    let examples = a.out.join("examples.bin");
    let maps = a.out.join("maps.bin");
    let clusters = a.out.join("clusters.bin");
    let graph = a.out.join("graph.bin");
    let o = crate::cmd_extract::stage(&scenes, &a.extract, &examples, a.force)?;
    any |= !o.up_to_date;
    let o = crate::cmd_maps::stage(&examples, &a.maps, &maps, a.force)?;
    any |= !o.up_to_date;
    let o = crate::cmd_cluster::stage(&examples, &maps, &a.cluster, &clusters, a.force)?;
    any |= !o.up_to_date;
    let o = graph_stage(&examples, &maps, &clusters, &a.graph, &graph, a.force)?;
    any |= !o.up_to_date;
    Ok((graph, any))
}

pub fn run(a: Args) -> Result<()> {
    let start = std::time::Instant::now();
    let (graph, any) = preprocess(&a)?;
    let g: Artifact<GraphBody> = crowdfit_artifact::read(&graph)?;
    print!("{}", graph_summary(&g.body));
    if any {
        eprintln!(
            "preprocess: done in {:.2} s; graph at {}",
            start.elapsed().as_secs_f64(),
            graph.display()
        );
    } else {
        eprintln!(
            "preprocess: everything up to date, nothing recomputed ({:.3} s)",
            start.elapsed().as_secs_f64()
        );
    }
    Ok(())
}
