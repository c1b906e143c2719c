//! `crowdfit simulate`: the built-in scenes and crowds, written as annotated CSV.

use std::path::PathBuf;

use anyhow::{Context, Result, bail};
use crowdfit_sim::World;
use crowdfit_sim::flock::FlockParams;
use crowdfit_sim::rules::RulesParams;
use crowdfit_sim::storefront::{BehaviourParams, StorefrontParams};
use crowdfit_traj::write_csv;

/// What to generate.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Kind {
    /// the annotated store-front scene (the built-in training input)
    Storefront,
    /// one large group walking together (boids)
    Flock,
    /// individuals crossing both ways (social forces)
    Rules,
    /// agents steering by the most similar stored example (needs --examples)
    ExampleBased,
}

/// Generate a scene or crowd, deterministically from a seed, as annotated CSV.
///
/// `storefront` is tagged by the behaviour model of docs/storefront.md and gets a
/// `target` column naming whom or what each action is directed at. `flock` and `rules`
/// are untagged crowds to fit behaviours to. All share one world: a sidewalk along +x
/// with window POIs along its far edge.
#[derive(Debug, clap::Args)]
pub struct Args {
    pub kind: Kind,
    /// Random seed: the same seed gives a byte-identical file.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Duration in seconds [default: 300 for storefront, 120 otherwise].
    #[arg(long)]
    pub seconds: Option<f64>,
    /// Number of agents (flock, rules) or most people at once (storefront) [default: 12
    /// flock, 10 rules, 18 storefront].
    #[arg(long)]
    pub agents: Option<usize>,
    /// Frames per second.
    #[arg(long, default_value_t = 25.0)]
    pub fps: f64,
    /// Sidewalk length and width, metres.
    #[arg(long, default_value_t = 24.0)]
    pub length_m: f64,
    #[arg(long, default_value_t = 4.0)]
    pub width_m: f64,
    /// x positions of the window POIs, comma separated.
    #[arg(long, value_delimiter = ',', default_values_t = [7.0, 10.0, 14.0, 17.0])]
    pub window_x: Vec<f64>,
    /// Storefront: people arriving per second, both ends together.
    #[arg(long, default_value_t = 0.24)]
    pub arrivals_per_s: f64,
    /// Storefront: share of arriving parties that are groups of 2-4.
    #[arg(long, default_value_t = 0.45)]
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
    /// Output CSV.
    #[arg(long)]
    pub out: PathBuf,
}

fn parse_kv(s: &str) -> Result<(String, f64)> {
    let Some((k, v)) = s.split_once('=') else {
        bail!("expected NAME=VALUE, found `{s}`");
    };
    let v: f64 = v
        .parse()
        .with_context(|| format!("`{s}`: expected a number after `=`"))?;
    if !v.is_finite() || v < 0.0 {
        bail!("`{s}`: expected a finite non-negative number");
    }
    Ok((k.to_owned(), v))
}

pub fn run(a: Args) -> Result<()> {
    if !(a.fps > 0.0 && a.fps.is_finite()) {
        bail!("--fps must be positive, found {}", a.fps);
    }
    if a.seconds.is_some_and(|s| !(s > 0.0 && s.is_finite())) {
        bail!("--seconds must be positive");
    }
    let world = World {
        length_m: a.length_m,
        width_m: a.width_m,
        window_x_m: a.window_x.clone(),
        ..World::default()
    };
    let (scene, targets) = match a.kind {
        Kind::Storefront => {
            let mut behaviour = BehaviourParams::default();
            for (list, is_rate) in [(&a.rates, true), (&a.mean_frames, false)] {
                for kv in list {
                    let (k, v) = parse_kv(kv)?;
                    let Some(rule) = behaviour.rule_mut(&k) else {
                        bail!(
                            "unknown behaviour rule `{k}`; rules are {}",
                            BehaviourParams::RULE_NAMES.join(", ")
                        );
                    };
                    if is_rate {
                        rule.rate_per_s = v;
                    } else {
                        rule.mean_frames = v.max(1.0);
                    }
                }
            }
            let p = StorefrontParams {
                seconds: a.seconds.unwrap_or(300.0),
                fps: a.fps,
                world,
                arrivals_per_s: a.arrivals_per_s,
                max_people: a.agents.unwrap_or(18),
                group_share: a.group_share.clamp(0.0, 1.0),
                behaviour,
                ..StorefrontParams::default()
            };
            let g = crowdfit_sim::storefront::generate(&p, a.seed);
            (g.scene, Some(g.targets))
        }
        Kind::Flock => {
            let p = FlockParams {
                seconds: a.seconds.unwrap_or(120.0),
                fps: a.fps,
                world,
                agents: a.agents.unwrap_or(12),
                ..FlockParams::default()
            };
            (crowdfit_sim::flock::generate(&p, a.seed), None)
        }
        Kind::Rules => {
            let p = RulesParams {
                seconds: a.seconds.unwrap_or(120.0),
                fps: a.fps,
                world,
                agents: a.agents.unwrap_or(10),
                ..RulesParams::default()
            };
            (crowdfit_sim::rules::generate(&p, a.seed), None)
        }
        Kind::ExampleBased => {
            if a.examples.is_empty() {
                bail!(
                    "example-based needs --examples FILE ... (annotated scenes to learn steering from)"
                );
            }
            let mut sources = Vec::new();
            for f in &a.examples {
                sources.push(
                    crate::inputs::load_scene(
                        f,
                        &crate::inputs::ReadOptions {
                            fps: a.fps,
                            ..Default::default()
                        },
                    )?
                    .scene,
                );
            }
            let refs: Vec<_> = sources.iter().collect();
            let p = crate::example_crowd::ExampleCrowdParams {
                seconds: a.seconds.unwrap_or(120.0),
                fps: a.fps,
                world,
                max_people: a.agents.unwrap_or(18),
                group_share: a.group_share.clamp(0.0, 1.0),
                ..Default::default()
            };
            (crate::example_crowd::generate(&refs, &p, a.seed)?, None)
        }
    };
    write_csv(&a.out, &scene, targets.as_deref())?;
    let (f0, f1) = scene.frame_range();
    eprintln!(
        "simulated {:?} (seed {}): {} people, {} groups, {} POIs, frames {f0}..{f1}; wrote {}",
        a.kind,
        a.seed,
        scene.people.len(),
        scene.groups.len(),
        scene.pois.len(),
        a.out.display()
    );
    Ok(())
}
