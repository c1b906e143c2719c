//! `crowdfit fit`: tag any trajectories with actions from a graph.

use std::path::PathBuf;
use std::sync::Arc;

use anyhow::{Context, Result};
use crowdfit_pipeline::fit::fit_scene_explained;
use crowdfit_pipeline::params::parse_assignments;
use crowdfit_pipeline::runtime::{FitterParams, Graph, KernelQuery, Method};

use crate::progress::Progress;

fn d() -> FitterParams {
    FitterParams::default()
}

crate::flags::library_values!(
    /// How actions are chosen: the runtime's [`Method`].
    MethodArg(Method)
);

crate::flags::library_values!(
    /// How the kernel evidence is computed: the runtime's [`KernelQuery`].
    KernelArg(KernelQuery)
);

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
    /// Trajectories to tag: any input format (`-`: CSV from stdin).
    #[arg(long)]
    pub input: PathBuf,
    /// Output: `.csv` (annotated CSV with a `target` column), `.ndjson` (TrajNet++ with
    /// `action` and `target` on each track line), `.sqlite`/`.db` (JuPedSim, actions in
    /// the added `crowdfit_actions` table), or `-` for CSV on stdout.
    #[arg(long)]
    pub out: PathBuf,
    /// The output's format, whatever its name (default: from the name; CSV for `-`).
    #[arg(long, value_enum, value_name = "FORMAT")]
    pub out_format: Option<crate::flags::OutFormatArg>,
    /// POIs to add to the input, a CSV file with columns `id,x,y` (metres).
    #[arg(long, value_name = "FILE")]
    pub pois: Option<PathBuf>,
    /// Groups of the input's people, one group per line, ids separated by spaces (the
    /// ETH/UCY format; replaces a CSV's `group` column). Members of a group are each
    /// other's companions, and people in no group walk alone. Without groups, companions
    /// are inferred from how people walk, unless --no-infer-companions (docs/method.md,
    /// "Companions").
    #[arg(long, value_name = "FILE")]
    pub groups: Option<PathBuf>,
    /// Do not infer companions (for an input without groups).
    #[arg(long)]
    pub no_infer_companions: bool,
    /// Seed of every agent's generator.
    #[arg(long, default_value_t = d().seed)]
    pub seed: u64,
    /// W_none: scales the score of `none` (higher: fewer actions; 0: act whenever possible).
    #[arg(long, default_value_t = d().none_weight)]
    pub none_weight: f64,
    /// Scale one action's weight for every agent, `ACTION=W` (repeatable). Validity holds
    /// whatever the weights.
    #[arg(long = "weight", value_name = "ACTION=W")]
    pub weights: Vec<String>,
    /// Decide every this many frames (0: the graph's Δ), where decisions run on a clock
    /// (graphs built with `--timing clocked` or `paper`, the random baselines). Leaving
    /// probabilities are scaled so action lengths stay those of the data.
    #[arg(long, default_value_t = d().decide_every)]
    pub decide_every: u32,
    /// Decisions on events (the default timing): evaluate each agent's evidence at least
    /// every this many seconds, even when nothing it depends on changed.
    #[arg(long, value_name = "SECONDS", default_value_t = d().refresh_s)]
    pub refresh: f64,
    /// How the kernel evidence is computed (default: the evidence table on events, the
    /// exact query on a clock).
    #[arg(long, value_enum)]
    pub kernel: Option<KernelArg>,
    /// How actions are chosen.
    #[arg(long, value_enum, default_value = "graph")]
    pub method: MethodArg,
    /// Frames per second the input was recorded at (CSV rows carry no rate; .vsp and
    /// obsmat are resampled to it). Default: the graph's. At another rate than the
    /// graph's the fitter follows the frames' times, so actions keep their lengths in
    /// seconds.
    #[arg(long, value_name = "FPS")]
    pub fps: Option<f64>,
    /// Also write every decision explained, one JSON object per line: each candidate
    /// action's score, weight, probability and validity verdict, and the training
    /// examples behind its score (source video, person, frame). See docs/formats.md.
    #[arg(long, value_name = "FILE")]
    pub explain: Option<PathBuf>,
    #[command(flatten)]
    pub pixels: crate::flags::PixelFlags,
}

pub fn run(a: Args) -> Result<()> {
    let sources = crowdfit_pipeline::inputs::source_files(&a.input);
    let mut read: Vec<_> = sources.iter().map(|p| ("--input", p.as_path())).collect();
    read.push(("--graph", a.graph.as_path()));
    read.extend(a.pois.as_deref().map(|p| ("--pois", p)));
    read.extend(a.groups.as_deref().map(|p| ("--groups", p)));
    let files = a.pixels.files();
    read.extend(files.named());
    let mut outs = crowdfit_pipeline::inputs::scene_outputs(
        "--out",
        &a.out,
        a.out_format.map(crate::flags::OutFormatArg::format),
    );
    outs.extend(a.explain.clone().map(|p| ("--explain", p)));
    crowdfit_pipeline::inputs::check_outputs(&read, &crowdfit_pipeline::inputs::named(&outs))?;
    let graph = Arc::new(Graph::load(&a.graph)?);
    let fps = a.fps.unwrap_or(graph.fps());
    if !(fps > 0.0 && fps.is_finite()) {
        anyhow::bail!("--fps must be a positive number of frames per second, found {fps}");
    }
    let read = crowdfit_pipeline::params::ImportParams {
        fps,
        pixels: a.pixels.params()?,
        ..Default::default()
    };
    let loaded = crowdfit_pipeline::inputs::load_scene(&a.input, &read, None)?;
    for n in &loaded.notes {
        crate::say!("{n}");
    }
    let mut scene = loaded.scene;
    if let Some(p) = &a.pois {
        crowdfit_pipeline::inputs::attach_pois(&mut scene, p)?;
    }
    if let Some(g) = &a.groups {
        let unknown = crowdfit_pipeline::inputs::attach_group_file(&mut scene, g)?;
        if unknown > 0 {
            eprintln!(
                "warning: {} names {} that no track of {} has",
                g.display(),
                crowdfit_pipeline::count(unknown as usize, "id", "ids"),
                a.input.display()
            );
        }
    }
    if !(a.refresh > 0.0 && a.refresh <= 3600.0) {
        anyhow::bail!(
            "--refresh must be in (0, 3600] seconds, found {}",
            a.refresh
        );
    }
    let mut params = FitterParams::default()
        .with_seed(a.seed)
        .with_decide_every(a.decide_every)
        .with_refresh(a.refresh)
        .with_none_weight(a.none_weight)
        .with_method(a.method.0);
    if a.no_infer_companions {
        params = params.with_infer_companions(None);
    }
    params.kernel_query = a.kernel.map(|k| k.0);
    let weights = parse_assignments::<f64>("--weight", &a.weights)?;
    let start = std::time::Instant::now();
    let progress = Progress::default();
    crowdfit_pipeline::Observer::begin(&progress, "fit");
    let mut explained = a.explain.as_ref().map(|_| String::new());
    let fitted = fit_scene_explained(
        graph,
        &scene,
        params,
        &weights,
        &progress,
        explained.as_mut(),
    );
    crowdfit_pipeline::Observer::end(&progress);
    let (scene, targets) = fitted?;
    crowdfit_pipeline::inputs::write_scene_as(
        &a.out,
        a.out_format.map(crate::flags::OutFormatArg::format),
        &scene,
        Some(&targets),
    )
    .with_context(|| format!("writing {}", a.out.display()))?;
    if let (Some(path), Some(text)) = (&a.explain, &explained) {
        crowdfit_pipeline::artifact::write_atomic(path, text.as_bytes())?;
        crate::say!(
            "explained {} decisions in {}",
            text.lines().count(),
            path.display()
        );
    }
    let st = scene.action_stats();
    crate::say!(
        "fitted {} over {} frames in {:.2} s: {} action instances; wrote {}",
        crowdfit_pipeline::count(scene.people.len(), "person", "people"),
        scene.frame_range().1 - scene.frame_range().0,
        start.elapsed().as_secs_f64(),
        st.total_action_instances(),
        a.out.display()
    );
    Ok(())
}
