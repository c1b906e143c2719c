//! `crowdfit extract`, `maps`, `cluster`, `graph` and `preprocess`: the preprocessing
//! stages one by one, and all of them make-style into one folder.

use std::path::PathBuf;

use anyhow::Result;
use crowdfit_pipeline::artifact::Artifact;
use crowdfit_pipeline::cluster::ClustersBody;
use crowdfit_pipeline::extract::ExamplesBody;
use crowdfit_pipeline::inputs::check_outputs;
use crowdfit_pipeline::maps::MapsBody;
use crowdfit_pipeline::runtime::Graph;
use crowdfit_pipeline::{stages, summary, tune};

use crate::flags::{ClusterFlags, ExtractFlags, GraphFlags, MapFlags, PreprocessFlags, TuneFlags};
use crate::progress::Progress;

/// Extract training examples from annotated scenes (CSV or scene artifacts).
///
/// Several inputs are several videos: each is its own scene (nobody in one is a stimulus
/// in another) and their examples are pooled. Prints the examples per transition. The
/// output is rewritten only when an input or a parameter changed.
#[derive(Debug, clap::Args)]
pub struct ExtractArgs {
    /// Annotated scenes: .csv or scene .bin.
    #[arg(required = true)]
    pub scenes: Vec<PathBuf>,
    #[command(flatten)]
    pub flags: ExtractFlags,
    /// Recompute even when the output is up to date.
    #[arg(long)]
    pub force: bool,
    /// Output examples artifact.
    #[arg(long)]
    pub out: PathBuf,
}

pub fn run_extract(a: ExtractArgs) -> Result<()> {
    let read: Vec<_> = a.scenes.iter().map(|p| ("SCENES", p.as_path())).collect();
    check_outputs(&read, &[("--out", &a.out)])?;
    let o = a.flags.options();
    stages::extract_stage(&a.scenes, &o, &a.out, a.force, &Progress::default())?;
    let body: Artifact<ExamplesBody> = crowdfit_pipeline::artifact::read(&a.out)?;
    print!("{}", summary::examples(&body.body));
    Ok(())
}

/// Build the stimuli maps and validity maps of every action from an examples artifact.
///
/// Prints which actions got a validity region (a place where a person or POI must be).
#[derive(Debug, clap::Args)]
pub struct MapsArgs {
    /// Examples artifact made by `crowdfit extract`.
    pub examples: PathBuf,
    #[command(flatten)]
    pub flags: MapFlags,
    /// Recompute even when the output is up to date.
    #[arg(long)]
    pub force: bool,
    /// Output maps artifact.
    #[arg(long)]
    pub out: PathBuf,
}

pub fn run_maps(a: MapsArgs) -> Result<()> {
    check_outputs(&[("EXAMPLES", &a.examples)], &[("--out", &a.out)])?;
    let p = a.flags.params();
    stages::maps_stage(&a.examples, &p, &a.out, a.force, &Progress::default())?;
    let m: Artifact<MapsBody> = crowdfit_pipeline::artifact::read(&a.out)?;
    print!("{}", summary::maps(&m.body.maps));
    Ok(())
}

/// Cluster each edge's examples into weighted representatives and index them for the
/// fast query.
///
/// Prints examples and clusters per edge.
#[derive(Debug, clap::Args)]
pub struct ClusterArgs {
    /// Examples artifact (crowdfit extract).
    pub examples: PathBuf,
    /// Maps artifact made from the same examples (crowdfit maps).
    #[arg(long)]
    pub maps: PathBuf,
    #[command(flatten)]
    pub flags: ClusterFlags,
    /// Recompute even when the output is up to date.
    #[arg(long)]
    pub force: bool,
    /// Output clusters artifact.
    #[arg(long)]
    pub out: PathBuf,
}

pub fn run_cluster(a: ClusterArgs) -> Result<()> {
    check_outputs(
        &[("EXAMPLES", &a.examples), ("--maps", &a.maps)],
        &[("--out", &a.out)],
    )?;
    let o = a.flags.options();
    stages::cluster_stage(
        &a.examples,
        &a.maps,
        &o,
        &a.out,
        a.force,
        &Progress::default(),
    )?;
    let c: Artifact<ClustersBody> = crowdfit_pipeline::artifact::read(&a.out)?;
    print!("{}", summary::clusters(&c.body));
    Ok(())
}

/// Build the action graph from examples, maps and clusters.
#[derive(Debug, clap::Args)]
pub struct GraphArgs {
    /// Examples artifact (crowdfit extract).
    pub examples: PathBuf,
    /// Maps artifact (crowdfit maps).
    #[arg(long)]
    pub maps: PathBuf,
    /// Clusters artifact (crowdfit cluster).
    #[arg(long)]
    pub clusters: PathBuf,
    #[command(flatten)]
    pub flags: GraphFlags,
    /// Recompute even when the output is up to date.
    #[arg(long)]
    pub force: bool,
    /// Output graph artifact.
    #[arg(long)]
    pub out: PathBuf,
}

pub fn run_graph(a: GraphArgs) -> Result<()> {
    check_outputs(
        &[
            ("EXAMPLES", &a.examples),
            ("--maps", &a.maps),
            ("--clusters", &a.clusters),
        ],
        &[("--out", &a.out)],
    )?;
    let p = a.flags.params()?;
    stages::graph_stage(
        &a.examples,
        &a.maps,
        &a.clusters,
        &p,
        &a.out,
        a.force,
        &Progress::default(),
    )?;
    print!("{}", summary::graph(&Graph::load(&a.out)?));
    Ok(())
}

/// Run the whole preprocessing pipeline: import → extract → maps → cluster → graph.
///
/// Each input is one video: its own scene (nobody interacts across files); their
/// examples are pooled into one graph. Every artifact is written into DIR. Run again with
/// nothing changed and nothing is recomputed; change a parameter and only the stages
/// after it rerun.
#[derive(Debug, clap::Args)]
pub struct PreprocessArgs {
    /// Annotated inputs: CSV, scene artifacts, any format `crowdfit import` reads (tags
    /// none where it has none), or a video's annotation in pixels (CVAT XML, KPF) with
    /// --homography or --camera, and --fps the video's rate.
    #[arg(required = true)]
    pub inputs: Vec<PathBuf>,
    /// Output folder for every artifact.
    #[arg(long)]
    pub out: PathBuf,
    /// Groups of an input's people, one group per line, ids separated by spaces (the
    /// ETH/UCY format); repeat it, the first for the first input and so on (a CSV's
    /// `group` column does the same). With groups the graph learns companions, people
    /// in one's own group, as a stimulus type of their own (docs/method.md, "Companions").
    #[arg(long, value_name = "FILE")]
    pub groups: Vec<PathBuf>,
    #[command(flatten)]
    pub flags: PreprocessFlags,
    /// Recompute every stage.
    #[arg(long)]
    pub force: bool,
    /// Choose the scoring parameters by cross-validation on the inputs first (as
    /// `crowdfit tune` does, writing DIR/tune.md), then build the graph with them; the
    /// flags above give everything not tuned.
    #[arg(long)]
    pub tune: bool,
    #[command(flatten)]
    pub tuning: TuneFlags,
}

pub fn run_preprocess(a: PreprocessArgs) -> Result<()> {
    let start = std::time::Instant::now();
    let sources: Vec<_> = a
        .inputs
        .iter()
        .flat_map(|p| crowdfit_pipeline::inputs::source_files(p))
        .collect();
    let mut read: Vec<_> = sources.iter().map(|p| ("INPUTS", p.as_path())).collect();
    read.extend(a.groups.iter().map(|p| ("--groups", p.as_path())));
    let files = a.flags.pixels.files();
    read.extend(files.named());
    check_outputs(&read, &[("--out", &a.out)])?;
    let mut o = a.flags.options()?;
    let obs = Progress::default();
    if a.tune {
        let r = tune::tune(&a.inputs, &a.tuning.options(o)?, &a.out, a.force, &obs)?;
        let files = crowdfit_lab::chart::write_tune_report(&r, &a.out)?;
        crate::say!(
            "tune: {} candidates on {} folds in {:.1} s; chose {}; wrote {}",
            r.scored.len(),
            r.folds.len(),
            r.seconds,
            r.chosen().candidate.label(),
            files[0].display()
        );
        o = r.options;
    }
    let done = stages::preprocess_grouped(&a.inputs, &a.groups, &o, &a.out, a.force, &obs)?;
    print!("{}", summary::graph(&Graph::load(&done.graph)?));
    if done.recomputed {
        crate::say!(
            "preprocess: done in {:.2} s; graph at {}",
            start.elapsed().as_secs_f64(),
            done.graph.display()
        );
    } else {
        crate::say!(
            "preprocess: everything up to date, nothing recomputed ({:.3} s)",
            start.elapsed().as_secs_f64()
        );
    }
    Ok(())
}
