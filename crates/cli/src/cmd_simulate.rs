//! `crowdfit simulate`: the built-in scenes and crowds, written as annotated CSV.

use std::path::PathBuf;

use anyhow::Result;
use crowdfit_pipeline::params::parse_assignments;
use crowdfit_pipeline::sim::World;
use crowdfit_pipeline::simulate::{self, Kind, SimulateOptions};

fn d() -> SimulateOptions {
    SimulateOptions::default()
}

crate::flags::library_values!(
    /// What to generate: the pipeline's [`Kind`].
    KindArg(Kind)
);

/// Generate a scene or crowd, deterministically from a seed, as annotated CSV.
///
/// `storefront` is tagged by the behaviour model of docs/storefront.md, `plaza` by the
/// plaza convention of docs/annotators.md; both get a `target` column naming whom or what
/// each action is directed at. `corridor` is tagged too, with actions that slow or stop
/// their doers (train on it to close the loop: `orca --behaviour`). `flock`, `rules` and
/// `orca` are untagged crowds to fit behaviours to. All share one world: a sidewalk along +x
/// with window POIs along its far edge.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// What to generate.
    #[arg(value_enum)]
    pub kind: KindArg,
    /// Random seed: the same seed gives a byte-identical file.
    #[arg(long, default_value_t = d().seed)]
    pub seed: u64,
    /// Duration in seconds [default: 300 for storefront, plaza and corridor, 120 otherwise].
    #[arg(long)]
    pub seconds: Option<f64>,
    /// Number of agents (flock, rules, orca) or most people at once (storefront)
    /// [default: 12 flock, 10 rules and orca, 18 storefront].
    #[arg(long)]
    pub agents: Option<usize>,
    /// Frames per second.
    #[arg(long, default_value_t = d().fps)]
    pub fps: f64,
    /// Sidewalk length, metres.
    #[arg(long, default_value_t = d().world.length_m)]
    pub length_m: f64,
    /// Sidewalk width, metres.
    #[arg(long, default_value_t = d().world.width_m)]
    pub width_m: f64,
    /// x positions of the window POIs, comma separated.
    #[arg(long, value_delimiter = ',', default_value = window_default())]
    pub window_x: Vec<f64>,
    /// Storefront: people arriving per second, both ends together.
    #[arg(long, default_value_t = d().arrivals_per_s)]
    pub arrivals_per_s: f64,
    /// Storefront: share of arriving parties that are groups of 2-4.
    #[arg(long, default_value_t = d().group_share)]
    pub group_share: f64,
    /// Storefront: a behaviour rule's start rate per second, `RULE=R` (repeatable). Rules:
    /// talk, look_window, point, look_back_approach, look_back_random, phone, comb_hair,
    /// look_at_watch, look_down.
    #[arg(long = "rate", value_name = "RULE=R")]
    pub rates: Vec<String>,
    /// Storefront: a behaviour rule's mean duration in frames, `RULE=F` (repeatable).
    #[arg(long = "mean-frames", value_name = "RULE=F")]
    pub mean_frames: Vec<String>,
    /// Example-based: annotated scenes (CSV or scene .bin) whose people's next steps the
    /// agents follow.
    #[arg(long, num_args = 1..)]
    pub examples: Vec<PathBuf>,
    /// ORCA: close the loop with a behaviour graph (`preprocess` writes DIR/graph.bin).
    /// Its fitter tags the walkers in the same loop, and each walker's preferred speed
    /// follows its current action's learned locomotion: an instance stands with the
    /// standing the action adds over idling, or walks at the speed that keeps the
    /// action's mean (people on the phone slow down, or stop, as the training's did). The
    /// output then carries the actions and their targets.
    #[arg(long, value_name = "GRAPH")]
    pub behaviour: Option<PathBuf>,
    /// Output CSV.
    #[arg(long)]
    pub out: PathBuf,
}

pub fn run(a: Args) -> Result<()> {
    let kind = a.kind.0;
    // Flags another kind would use are ignored: say so rather than silently.
    let storefront_only = [
        ("--rate", !a.rates.is_empty()),
        ("--mean-frames", !a.mean_frames.is_empty()),
        ("--arrivals-per-s", a.arrivals_per_s != d().arrivals_per_s),
        ("--group-share", a.group_share != d().group_share),
    ];
    if kind != Kind::Storefront {
        for (flag, given) in storefront_only {
            if given {
                eprintln!(
                    "warning: {flag} applies to `storefront` only; `{}` ignores it",
                    kind.name()
                );
            }
        }
    }
    if kind != Kind::ExampleBased && !a.examples.is_empty() {
        eprintln!(
            "warning: --examples applies to `example-based` only; `{}` ignores it",
            kind.name()
        );
    }
    if kind != Kind::Orca && a.behaviour.is_some() {
        eprintln!(
            "warning: --behaviour applies to `orca` only; `{}` ignores it",
            kind.name()
        );
    }
    let mut read: Vec<_> = a
        .examples
        .iter()
        .map(|p| ("--examples", p.as_path()))
        .collect();
    read.extend(a.behaviour.as_deref().map(|p| ("--behaviour", p)));
    let outs = crowdfit_pipeline::inputs::scene_outputs("--out", &a.out, None);
    crowdfit_pipeline::inputs::check_outputs(&read, &crowdfit_pipeline::inputs::named(&outs))?;
    let o = SimulateOptions {
        seed: a.seed,
        seconds: a.seconds,
        agents: a.agents,
        fps: a.fps,
        world: World {
            length_m: a.length_m,
            width_m: a.width_m,
            window_x_m: a.window_x,
            ..World::default()
        },
        arrivals_per_s: a.arrivals_per_s,
        group_share: a.group_share,
        rates: parse_assignments("--rate", &a.rates)?,
        mean_frames: parse_assignments("--mean-frames", &a.mean_frames)?,
        examples: a.examples,
        behaviour: a.behaviour,
    };
    let (scene, targets) = simulate::simulate(kind, &o)?;
    if let Some(w) = simulate::shortfall(kind, &o, &scene) {
        eprintln!("warning: {w}");
    }
    crowdfit_pipeline::inputs::write_scene(&a.out, &scene, targets.as_deref())?;
    let (f0, f1) = scene.frame_range();
    crate::say!(
        "simulated {} (seed {}): {}, {}, {}, frames {f0}..{f1}; wrote {}",
        kind.name(),
        a.seed,
        crowdfit_pipeline::count(scene.people.len(), "person", "people"),
        crowdfit_pipeline::count(scene.groups.len(), "group", "groups"),
        crowdfit_pipeline::count(scene.pois.len(), "POI", "POIs"),
        a.out.display()
    );
    Ok(())
}

/// The window positions' default as `--window-x` parses it (`7,10,14,17`), so `--help`
/// shows what can be typed.
fn window_default() -> &'static str {
    static D: std::sync::OnceLock<String> = std::sync::OnceLock::new();
    D.get_or_init(|| {
        d().world
            .window_x_m
            .iter()
            .map(f64::to_string)
            .collect::<Vec<_>>()
            .join(",")
    })
}
