//! `crowdfit demo`: the main job on the built-in default, end to end.

use std::fmt::Write as _;
use std::path::PathBuf;
use std::time::Instant;

use anyhow::{Context, Result};
use clap::Parser;
use crowdfit_runtime::{FitterParams, Graph, Method};
use crowdfit_sim::flock::FlockParams;
use crowdfit_sim::rules::RulesParams;
use crowdfit_sim::storefront::StorefrontParams;
use crowdfit_traj::{Scene, write_csv};
use rayon::prelude::*;

use crate::cmd_eval::{Format, report};
use crate::cmd_fit::fit_scene;
use crate::eval::{Measured, actions, summary};
use crate::inputs::{ReadOptions, load_scene};
use crate::plot::grouped_bars;

/// Run the whole method on the built-in store-front scene and show what it made.
///
/// Generates a training store-front scene and a held-out one (another seed), a flock and
/// a rule-based crowd; preprocesses the training scene into an action graph; fits the
/// held-out scene with the graph and with the two random baselines (Table 1), sweeps
/// W_none (Table 2), fits the flock, the rule-based crowd and, when ../shared/data is
/// there, real UCY and ETH trajectories (§6.3); writes artifacts, tagged CSVs, map
/// pictures, plots and report.md into DIR.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Output folder.
    #[arg(long, default_value = "out/demo")]
    pub out: PathBuf,
    /// Length of the training and held-out store-front scenes, seconds.
    #[arg(long, default_value_t = 1200.0)]
    pub seconds: f64,
    /// Length of the flock and rule-based crowds, seconds.
    #[arg(long, default_value_t = 120.0)]
    pub crowd_seconds: f64,
    /// Seed of the training scene (the held-out one uses seed + 1, the crowds + 2, + 3).
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Real data folder for §6.3 (UCY zara01 and ETH hotel are fitted when present).
    #[arg(long, default_value = "../shared/data")]
    pub data: PathBuf,
}

#[derive(Parser)]
struct PreprocessArgv {
    #[command(flatten)]
    args: crate::cmd_preprocess::Args,
}

struct Crowd {
    label: String,
    scene: Scene,
}

pub fn run(a: Args) -> Result<()> {
    let start = Instant::now();
    let dir = &a.out;
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    let path = |n: &str| dir.join(n);
    let say = |msg: &str| eprintln!("[{:5.1} s] {msg}", start.elapsed().as_secs_f64());

    // 1. Scenes and crowds.
    say("simulating the store-front scenes, a flock and a rule-based crowd");
    let sf = |seed: u64| {
        crowdfit_sim::storefront::generate(
            &StorefrontParams {
                seconds: a.seconds,
                ..StorefrontParams::default()
            },
            seed,
        )
    };
    let (train, test) = rayon::join(|| sf(a.seed), || sf(a.seed + 1));
    write_csv(&path("train.csv"), &train.scene, Some(&train.targets))?;
    write_csv(&path("test.csv"), &test.scene, Some(&test.targets))?;
    let flock = crowdfit_sim::flock::generate(
        &FlockParams {
            seconds: a.crowd_seconds,
            ..FlockParams::default()
        },
        a.seed + 2,
    );
    let rules = crowdfit_sim::rules::generate(
        &RulesParams {
            seconds: a.crowd_seconds,
            ..RulesParams::default()
        },
        a.seed + 3,
    );
    let example_based = crate::example_crowd::generate(
        &[&train.scene],
        &crate::example_crowd::ExampleCrowdParams {
            seconds: a.crowd_seconds,
            ..Default::default()
        },
        a.seed + 4,
    )?;
    write_csv(&path("example-based.csv"), &example_based, None)?;
    write_csv(&path("flock.csv"), &flock, None)?;
    write_csv(&path("rules.csv"), &rules, None)?;

    // 2. Preprocess.
    say("preprocessing the training scene into an action graph");
    let graph_dir = path("graph");
    let argv = PreprocessArgv::try_parse_from([
        "preprocess",
        path("train.csv").to_str().unwrap_or("train.csv"),
        "--out",
        graph_dir.to_str().unwrap_or("graph"),
    ])?;
    let (graph_path, _) = crate::cmd_preprocess::preprocess(&argv.args)?;
    let graph = Graph::load(&graph_path)?;
    let maps_dir = path("maps");
    crate::cmd_render::render_maps(&graph.maps, &maps_dir, 1)?;

    // 3. Fits.
    say("fitting: Table 1 methods, the W_none sweep and the crowds");
    let mut crowds = vec![
        Crowd {
            label: "store-front (held out)".into(),
            scene: test.scene.clone(),
        },
        Crowd {
            label: "flock".into(),
            scene: flock,
        },
        Crowd {
            label: "example-based".into(),
            scene: example_based,
        },
        Crowd {
            label: "rule-based".into(),
            scene: rules,
        },
    ];
    for (label, file) in [
        ("UCY zara01", "ucy/crowds_zara01.vsp"),
        ("ETH hotel", "eth/seq_hotel/obsmat.txt"),
    ] {
        let p = a.data.join(file);
        if p.exists() {
            let s = load_scene(
                &p,
                &ReadOptions {
                    fps: graph.fps,
                    ..ReadOptions::default()
                },
            )?
            .scene;
            crowds.push(Crowd {
                label: label.into(),
                scene: s,
            });
        }
    }
    let sweep = [0.0, 1.0, 10.0, 40.0, 100.0];
    // (file name, scene index, params)
    let mut jobs: Vec<(String, usize, FitterParams)> = Vec::new();
    for (name, m) in [
        ("graph", Method::Graph),
        ("random", Method::Random),
        ("random-vm", Method::RandomValidity),
    ] {
        jobs.push((
            format!("fit-test-{name}.csv"),
            0,
            FitterParams {
                seed: a.seed,
                method: m,
                ..FitterParams::default()
            },
        ));
    }
    for w in sweep {
        jobs.push((
            format!("fit-test-wnone-{w}.csv"),
            0,
            FitterParams {
                seed: a.seed,
                none_weight: w,
                ..FitterParams::default()
            },
        ));
    }
    for (ci, c) in crowds.iter().enumerate().skip(1) {
        let name = c.label.to_lowercase().replace([' ', '(', ')'], "-");
        jobs.push((
            format!("fit-{name}.csv"),
            ci,
            FitterParams {
                seed: a.seed,
                ..FitterParams::default()
            },
        ));
    }
    let fitted: Vec<Result<Scene>> = jobs
        .par_iter()
        .map(|(file, ci, p)| {
            let (s, targets) = fit_scene(graph.clone(), &crowds[*ci].scene, p.clone(), &[])?;
            write_csv(&path(file), &s, Some(&targets))?;
            Ok(s)
        })
        .collect();
    let fitted: Vec<Scene> = fitted.into_iter().collect::<Result<_>>()?;

    // 4. Evaluate and draw.
    say("evaluating and drawing");
    let truth = Measured::of("truth", &test.scene);
    let methods: Vec<Measured> = ["graph", "random", "random-vm"]
        .iter()
        .zip(&fitted)
        .map(|(n, s)| Measured::of(n, s))
        .collect();
    let table1 = report(&truth, &methods, Format::Md);
    let all: Vec<&Measured> = std::iter::once(&truth).chain(methods.iter()).collect();
    let names = actions(&all);
    let sums: Vec<_> = methods.iter().map(|m| summary(&truth, m, &names)).collect();
    grouped_bars(
        &path("plot_frequency.png"),
        "ACTION FREQUENCY PER METHOD",
        "% OF INSTANCES",
        &names,
        &all.iter()
            .map(|m| {
                (
                    m.label.clone(),
                    names.iter().map(|n| 100.0 * m.share(n)).collect(),
                )
            })
            .collect::<Vec<_>>(),
    )?;
    grouped_bars(
        &path("plot_length.png"),
        "MEAN ACTION LENGTH PER METHOD",
        "FRAMES",
        &names,
        &all.iter()
            .map(|m| {
                (
                    m.label.clone(),
                    names.iter().map(|n| m.mean_len(n)).collect(),
                )
            })
            .collect::<Vec<_>>(),
    )?;
    let sweep_counts: Vec<u64> = fitted[3..3 + sweep.len()]
        .iter()
        .map(|s| s.action_stats().total_action_instances())
        .collect();
    let paper_t2 = [642.0, 625.0, 530.0, 245.0, 124.0];
    grouped_bars(
        &path("plot_wnone.png"),
        "ACTION INSTANCES AGAINST W_NONE",
        "INSTANCES",
        &sweep.iter().map(|w| format!("W={w}")).collect::<Vec<_>>(),
        &[
            (
                "crowdfit".to_owned(),
                sweep_counts.iter().map(|&c| c as f64).collect(),
            ),
            ("paper".to_owned(), paper_t2.to_vec()),
        ],
    )?;

    // 5. Report.
    let mut r = String::new();
    writeln!(r, "# crowdfit demo report\n")?;
    writeln!(
        r,
        "Made by `crowdfit demo --out {} --seconds {} --seed {}` in {:.1} s. Training scene: {} ({} people), held-out scene: {} ({} people), both {:.0} s of the built-in store-front scene.\n",
        dir.display(),
        a.seconds,
        a.seed,
        start.elapsed().as_secs_f64(),
        path("train.csv").display(),
        train.scene.people.len(),
        path("test.csv").display(),
        test.scene.people.len(),
        a.seconds
    )?;
    writeln!(
        r,
        "## Table 1: fitted actions against the held-out scene's true tags\n"
    )?;
    r.push_str(&table1);
    writeln!(
        r,
        "\nThe paper's own Table 1 (action graph against its real data): TV distance 0.173, mean length error 0.186.\n"
    )?;
    writeln!(
        r,
        "![frequency](plot_frequency.png)\n![length](plot_length.png)\n"
    )?;
    writeln!(r, "## Table 2: action instances against W_none\n")?;
    writeln!(r, "| W_none | crowdfit | paper |\n|---:|---:|---:|")?;
    for ((w, c), p) in sweep.iter().zip(&sweep_counts).zip(paper_t2) {
        writeln!(r, "| {w} | {c} | {p} |")?;
    }
    writeln!(r, "\n![W_none](plot_wnone.png)\n")?;
    writeln!(r, "## §6.3: one graph, different crowds\n")?;
    writeln!(
        r,
        "| crowd | people | action instances | talk % | solo % (phone, look down, watch) | mean talk length |\n|---|---:|---:|---:|---:|---:|"
    )?;
    let crowd_fits: Vec<&Scene> = std::iter::once(&fitted[0])
        .chain(fitted[3 + sweep.len()..].iter())
        .collect();
    let mut crowd_rows = Vec::new();
    for (c, s) in crowds.iter().zip(crowd_fits) {
        let row = crowd_row(s);
        writeln!(
            r,
            "| {} | {} | {} | {:.1} | {:.1} | {:.0} |",
            c.label,
            s.people.len(),
            row.0,
            row.1,
            row.2,
            row.3
        )?;
        crowd_rows.push((c.label.clone(), row));
    }
    writeln!(
        r,
        "\nThe held-out store-front row is the reference (a crowd like the one the graph was trained on). The paper: talk 52.8% (flock), 20.4% (example-based), 3.5% (rule-based); solo 10.4% / 12.3% / 23.6%.\n"
    )?;
    writeln!(
        r,
        "## Maps\n\nOne picture per action and stimulus type in `maps/` (heat: influence; blue: validity circles; arrow: the subject).\n"
    )?;
    for img in [
        "talk_left_person",
        "talk_right_person",
        "look_left_poi",
        "look_right_poi",
    ] {
        writeln!(r, "![{img}](maps/map_{img}.png)")?;
    }
    crowdfit_artifact::write_atomic(&path("report.md"), r.as_bytes())?;

    // 6. Summary on stdout.
    println!(
        "crowdfit demo: done in {:.1} s, everything in {}",
        start.elapsed().as_secs_f64(),
        dir.display()
    );
    println!("  held-out store-front, against its true tags:");
    for (m, s) in methods.iter().zip(&sums) {
        println!(
            "    {:<10} TV distance {:.3}  mean length error {:.3}  thin-air rate {:.3}  instances {:.2}x",
            m.label, s.tv_distance, s.mean_length_error, s.thin_air_rate, s.instance_ratio
        );
    }
    println!("    (the paper's action graph: TV 0.173, mean length error 0.186)");
    println!(
        "  W_none 0/1/10/40/100 -> action instances {sweep_counts:?} (paper: 642/625/530/245/124)"
    );
    for (label, row) in &crowd_rows {
        println!(
            "  {label:<24} talk {:5.1}%  solo {:5.1}%  mean talk {:3.0} frames",
            row.1, row.2, row.3
        );
    }
    println!("  report:   {}", path("report.md").display());
    println!("  graph:    {}", graph_path.display());
    println!("  tagged:   {}", path("fit-test-graph.csv").display());
    println!("  maps:     {}/", maps_dir.display());
    println!(
        "  plots:    {}, {}, {}",
        path("plot_frequency.png").display(),
        path("plot_length.png").display(),
        path("plot_wnone.png").display()
    );
    Ok(())
}

/// (action instances, talk %, solo %, mean talk length) of a fitted crowd.
fn crowd_row(s: &Scene) -> (u64, f64, f64, f64) {
    let st = s.action_stats();
    let total = st.total_action_instances();
    let ids = |names: &[&str]| -> Vec<usize> {
        names
            .iter()
            .filter_map(|n| s.actions.id(n))
            .map(|i| i as usize)
            .collect()
    };
    let talk = ids(&["talk_left", "talk_right"]);
    let solo = ids(&["phone", "look_down", "look_at_watch"]);
    let count = |v: &[usize]| v.iter().map(|&i| st.instances[i]).sum::<u64>();
    let frames = |v: &[usize]| v.iter().map(|&i| st.frames[i]).sum::<u64>();
    let pct = |x: u64| {
        if total == 0 {
            0.0
        } else {
            100.0 * x as f64 / total as f64
        }
    };
    let talk_n = count(&talk);
    (
        total,
        pct(talk_n),
        pct(count(&solo)),
        if talk_n == 0 {
            0.0
        } else {
            frames(&talk) as f64 / talk_n as f64
        },
    )
}
