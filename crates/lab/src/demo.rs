//! The main job on the built-in default, end to end: simulate, preprocess, fit, evaluate,
//! draw; [`run`] returns a [`DemoReport`], rendered to markdown by
//! [`DemoReport::to_markdown`].

use std::fmt::Write as _;
use std::path::PathBuf;
use std::sync::Arc;
use std::time::Instant;

use crowdfit_runtime::{FitterParams, Graph, Method};
use crowdfit_sim::example_based::ExampleCrowdParams;
use crowdfit_sim::flock::FlockParams;
use crowdfit_sim::orca::OrcaParams;
use crowdfit_sim::rules::RulesParams;
use crowdfit_sim::storefront::StorefrontParams;
use crowdfit_traj::{Scene, write_csv};
use rayon::prelude::*;

use crate::chart::write_tune_report;
use crate::plot::grouped_bars;
use crate::render::render_maps;
use crate::viewer::{Panel, viewer_html};
use crowdfit_pipeline::eval::{Measured, ReportFormat, Summary, actions, report, summary};
use crowdfit_pipeline::fit::{Targets, fit_scene_explained};
use crowdfit_pipeline::inputs::{file_name, scene_at};
use crowdfit_pipeline::params::PreprocessOptions;
use crowdfit_pipeline::stages::preprocess;
use crowdfit_pipeline::tune::{TuneGrid, TuneOptions, TuneReport, tune};
use crowdfit_pipeline::{Observer, Quiet, Result, paper};
use crowdfit_runtime::build::GraphParts;

/// What the demo runs on.
#[derive(Debug, Clone, PartialEq)]
pub struct DemoConfig {
    /// Output folder.
    pub out: PathBuf,
    /// Length of the training and held-out store-front scenes, seconds.
    pub seconds: f64,
    /// Length of the flock, example-based and rule-based crowds, seconds.
    pub crowd_seconds: f64,
    /// Seed of the training scene (the held-out one uses seed + 1, the crowds + 2, + 3, + 4).
    pub seed: u64,
    /// Real data folder (UCY zara01 and ETH hotel are fitted when present).
    pub data: PathBuf,
    /// The grid the training scene is tuned over.
    pub tune_grid: TuneGrid,
}

impl Default for DemoConfig {
    fn default() -> Self {
        Self {
            out: PathBuf::from("out/demo"),
            seconds: 1200.0,
            crowd_seconds: 120.0,
            seed: 1,
            data: PathBuf::from("../shared/data"),
            tune_grid: TuneGrid::default(),
        }
    }
}

/// One crowd of §6.3 fitted with the graph.
#[derive(Debug, Clone, PartialEq)]
pub struct CrowdRow {
    pub label: String,
    pub people: usize,
    pub instances: u64,
    /// Talking as % of fitted action instances.
    pub talk_pct: f64,
    /// Solo actions (phone, look down, watch) as % of fitted action instances.
    pub solo_pct: f64,
    pub mean_talk_frames: f64,
}

/// What the demo made and measured.
#[derive(Debug, Clone)]
pub struct DemoReport {
    pub config: DemoConfig,
    /// Seconds from start to the report.
    pub seconds_taken: f64,
    pub train_people: usize,
    pub test_people: usize,
    /// Table 1 as `crowdfit eval` writes it (markdown).
    pub table1: String,
    /// Each method of Table 1 (graph, tuned, random, random-vm, prior) against the held-out
    /// truth.
    pub methods: Vec<(String, Summary)>,
    /// Table 2: W_none and the action instances it gave.
    pub wnone: Vec<(f64, u64)>,
    /// §6.3: the held-out store-front scene first, then the crowds.
    pub crowds: Vec<CrowdRow>,
    pub graph: PathBuf,
    /// Tuning by cross-validation on the training scene.
    pub tune: TuneReport,
    /// The tuned graph.
    pub tuned_graph: PathBuf,
    /// The held-out scene fitted with the graph.
    pub tagged: PathBuf,
    /// The held-out fit against the truth and random, to play in a browser.
    pub viewer: PathBuf,
    pub maps_dir: PathBuf,
    pub plots: Vec<PathBuf>,
    /// The closed loop beside the open one (`crowdfit simulate orca --behaviour`).
    pub closed_loop: ClosedLoop,
    pub report: PathBuf,
}

/// How one crowd of the closed-loop comparison walks on the corridor's actions.
#[derive(Debug, Clone, PartialEq)]
pub struct LoopRow {
    pub label: String,
    /// Mean speed while phoning over the mean speed idling.
    pub phone_speed: f64,
    /// Mean speed while waiting over the mean speed idling.
    pub wait_speed: f64,
    /// Share of the waiting frames standing.
    pub wait_standing: f64,
    /// Share of the idle frames standing.
    pub idle_standing: f64,
    /// Frames phoning and waiting.
    pub action_frames: u64,
}

/// The closed loop beside the open one: a graph of the built-in corridor (where phoning
/// halves the speed and half the waits stand), over one ORCA crowd fitted after it walked
/// and over the same crowd with the fitter in the loop.
#[derive(Debug, Clone, PartialEq)]
pub struct ClosedLoop {
    /// The corridor's graph.
    pub graph: PathBuf,
    /// The graph's learned phone and wait speed factors and the wait's stop chance.
    pub learned: (f64, f64, f64),
    /// The corridor's truth, the open loop, the closed loop.
    pub rows: Vec<LoopRow>,
    /// The closed loop's crowd, tagged.
    pub tagged: PathBuf,
    /// The closed loop, to play in a browser.
    pub viewer: PathBuf,
    pub plot: PathBuf,
}

/// A fit the demo runs.
enum Job {
    /// A Table 1 method on the held-out scene.
    Method(&'static str, Method),
    /// The tuned graph on the held-out scene (a Table 1 column).
    Tuned,
    /// The W_none sweep on the held-out scene.
    WNone(f64),
    /// A crowd of §6.3 (index into the crowds), with the default parameters.
    Crowd(usize),
}

/// Runs the demo; writes artifacts, tagged CSVs, map pictures, plots and `report.md`
/// into `c.out`.
pub fn run(c: &DemoConfig, obs: &dyn Observer) -> Result<DemoReport> {
    let start = Instant::now();
    let dir = &c.out;
    crowdfit_pipeline::create_dir(dir)?;
    let _lock = crowdfit_pipeline::lock::DirLock::acquire(dir)?;
    let path = |n: &str| dir.join(n);
    let phase = |msg: &str| obs.note(&format!("[{:5.1} s] {msg}", start.elapsed().as_secs_f64()));

    // 1. Scenes and crowds.
    phase("simulating the store-front scenes, a flock and a rule-based crowd");
    let Simulated {
        train,
        test,
        flock,
        rules,
        orca,
        example_based,
    } = simulate_inputs(c, &path)?;

    // 2. Preprocess, with every default, and tuned.
    let Graphs {
        pre,
        graph,
        maps_dir,
        tuned,
        tuned_pre,
        tuned_graph,
    } = build_graphs(c, &path, obs, &phase)?;

    // 3. Fits.
    phase("fitting: Table 1 methods, the W_none sweep and the crowds");
    let mut crowds: Vec<(String, Scene)> = vec![
        ("store-front (held out)".into(), test.scene.clone()),
        ("flock".into(), flock),
        ("example-based".into(), example_based),
        ("rule-based".into(), rules),
        ("ORCA".into(), orca),
    ];
    for (label, file) in [
        ("UCY zara01", "ucy/crowds_zara01.vsp"),
        ("ETH hotel", "eth/seq_hotel/obsmat.txt"),
    ] {
        let p = c.data.join(file);
        if p.exists() {
            crowds.push((label.into(), scene_at(&p, graph.fps())?));
        } else {
            obs.note(&format!(
                "note: {} is not there, so the {label} crowd is left out (pass --data DIR to \
                 name the folder that holds ucy/ and eth/)",
                p.display()
            ));
        }
    }
    let mut jobs: Vec<Job> = vec![
        Job::Method(Method::Graph.name(), Method::Graph),
        Job::Tuned,
        Job::Method(Method::Random.name(), Method::Random),
        Job::Method(Method::RandomValidity.name(), Method::RandomValidity),
        Job::Method(Method::Prior.name(), Method::Prior),
    ];
    jobs.extend(paper::TABLE2.iter().map(|&(w, _)| Job::WNone(w)));
    jobs.extend((1..crowds.len()).map(Job::Crowd));
    // A bar over the fits, as they finish (they run in parallel).
    obs.begin("demo: fitting");
    let finished = std::sync::atomic::AtomicU64::new(0);
    let fitted: Vec<Result<(Scene, Targets, Option<String>)>> = jobs
        .par_iter()
        .map(|job| {
            let base = FitterParams::default().with_seed(c.seed);
            let (file, scene, params) = match job {
                Job::Method(name, m) => (
                    format!("fit-test-{name}.csv"),
                    &test.scene,
                    base.with_method(*m),
                ),
                Job::Tuned => ("fit-test-tuned.csv".to_owned(), &test.scene, base.clone()),
                Job::WNone(w) => (
                    format!("fit-test-wnone-{w}.csv"),
                    &test.scene,
                    base.with_none_weight(*w),
                ),
                Job::Crowd(ci) => {
                    let (label, scene) = &crowds[*ci];
                    let name = label.to_lowercase().replace([' ', '(', ')'], "-");
                    (format!("fit-{name}.csv"), scene, base)
                }
            };
            let g = match job {
                Job::Tuned => tuned_graph.clone(),
                _ => graph.clone(),
            };
            // The graph's held-out fit is explained, for the viewer.
            let mut why = matches!(job, Job::Method("graph", _)).then(String::new);
            let (s, targets) = fit_scene_explained(g, scene, params, &[], &Quiet, why.as_mut())?;
            write_csv(&path(&file), &s, Some(&targets))?;
            if let Some(text) = &why {
                crowdfit_artifact::write_atomic(
                    &path("fit-test-graph.explain.jsonl"),
                    text.as_bytes(),
                )?;
            }
            let done = finished.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
            obs.progress(done, jobs.len() as u64);
            Ok((s, targets, why))
        })
        .collect();
    obs.end();
    let fitted: Vec<(Scene, Targets, Option<String>)> =
        fitted.into_iter().collect::<Result<_>>()?;
    let explained = fitted.iter().find_map(|f| f.2.clone());
    let fitted: Vec<(Scene, Targets)> = fitted.into_iter().map(|(s, t, _)| (s, t)).collect();
    // The viewer: the held-out fit against the truth and random, side by side.
    let viewer = path("viewer.html");
    write_viewer(&viewer, &jobs, &fitted, &test, &graph, explained.as_deref())?;
    let of = |want: fn(&Job) -> bool| -> Vec<&Scene> {
        jobs.iter()
            .zip(&fitted)
            .filter(|(j, _)| want(j))
            .map(|(_, (s, _))| s)
            .collect()
    };

    // 4. Evaluate and draw.
    phase("evaluating and drawing");
    let truth = Measured::of("truth", &test.scene, Some(&test.targets));
    let method_fits: Vec<Measured> = jobs
        .iter()
        .zip(&fitted)
        .filter_map(|(j, (s, t))| match j {
            Job::Method(name, _) => Some(Measured::of(name, s, Some(t))),
            Job::Tuned => Some(Measured::of("tuned", s, Some(t))),
            _ => None,
        })
        .collect();
    let table1 = report(&truth, &method_fits, ReportFormat::Md)?;
    let all: Vec<&Measured> = std::iter::once(&truth).chain(method_fits.iter()).collect();
    let names = actions(&all);
    let methods: Vec<(String, Summary)> = method_fits
        .iter()
        .map(|m| (m.label.clone(), summary(&truth, m, &names)))
        .collect();
    let plots = vec![
        path("plot_frequency.png"),
        path("plot_length.png"),
        path("plot_wnone.png"),
    ];
    let wnone: Vec<(f64, u64)> = paper::TABLE2
        .iter()
        .zip(of(|j| matches!(j, Job::WNone(_))))
        .map(|(&(w, _), s)| (w, s.action_stats().total_action_instances()))
        .collect();
    draw_plots(&plots, &names, &all, &wnone)?;
    phase("closing the loop: ORCA walking as a corridor's actions did");
    let closed_loop = close_the_loop(c, &path, obs)?;
    let mut plots = plots;
    plots.push(closed_loop.plot.clone());
    let crowd_fits = of(|j| matches!(j, Job::Method("graph", _) | Job::Crowd(_)));
    let crowds: Vec<CrowdRow> = crowds
        .iter()
        .zip(crowd_fits)
        .map(|((label, _), s)| crowd_row(label, s))
        .collect();
    let mut r = DemoReport {
        config: c.clone(),
        seconds_taken: 0.0,
        train_people: train.scene.people.len(),
        test_people: test.scene.people.len(),
        table1,
        methods,
        wnone,
        crowds,
        graph: pre.graph,
        tune: tuned,
        tuned_graph: tuned_pre.graph,
        tagged: path("fit-test-graph.csv"),
        viewer,
        maps_dir,
        plots,
        closed_loop,
        report: path("report.md"),
    };
    r.seconds_taken = start.elapsed().as_secs_f64();
    crowdfit_artifact::write_atomic(&r.report, r.to_markdown().as_bytes())?;
    Ok(r)
}

/// The demo's three charts: action frequency and mean length per method, and action
/// instances against W_none beside the paper's.
fn draw_plots(
    plots: &[PathBuf],
    names: &[String],
    all: &[&Measured],
    wnone: &[(f64, u64)],
) -> Result<()> {
    let per_method = |f: &dyn Fn(&Measured, &str) -> f64| -> Vec<(String, Vec<f64>)> {
        all.iter()
            .map(|m| (m.label.clone(), names.iter().map(|n| f(m, n)).collect()))
            .collect()
    };
    grouped_bars(
        &plots[0],
        "Action frequency per method",
        "% of action instances",
        names,
        &per_method(&|m, n| 100.0 * m.share(n)),
    )?;
    grouped_bars(
        &plots[1],
        "Mean action length per method",
        "frames",
        names,
        &per_method(&|m, n| m.mean_len(n)),
    )?;
    grouped_bars(
        &plots[2],
        "Action instances against W_none",
        "action instances",
        &wnone
            .iter()
            .map(|(w, _)| format!("W={w}"))
            .collect::<Vec<_>>(),
        &[
            (
                "crowdfit".to_owned(),
                wnone.iter().map(|&(_, n)| n as f64).collect(),
            ),
            (
                "paper".to_owned(),
                paper::TABLE2.iter().map(|&(_, n)| n).collect(),
            ),
        ],
    )?;
    Ok(())
}

/// The demo's scenes and crowds (phase 1).
struct Simulated {
    train: crowdfit_sim::storefront::Generated,
    test: crowdfit_sim::storefront::Generated,
    flock: Scene,
    rules: Scene,
    orca: Scene,
    example_based: Scene,
}

/// Phase 1: the training and held-out store-front scenes and the crowds of §6.3, each
/// written as CSV.
fn simulate_inputs(c: &DemoConfig, path: &dyn Fn(&str) -> PathBuf) -> Result<Simulated> {
    let sf = |seed: u64| {
        crowdfit_sim::storefront::generate(
            &StorefrontParams {
                seconds: c.seconds,
                ..StorefrontParams::default()
            },
            seed,
        )
    };
    let (train, test) = rayon::join(|| sf(c.seed), || sf(c.seed + 1));
    write_csv(&path("train.csv"), &train.scene, Some(&train.targets))?;
    write_csv(&path("test.csv"), &test.scene, Some(&test.targets))?;
    let flock = crowdfit_sim::flock::generate(
        &FlockParams {
            seconds: c.crowd_seconds,
            ..FlockParams::default()
        },
        c.seed + 2,
    );
    let rules = crowdfit_sim::rules::generate(
        &RulesParams {
            seconds: c.crowd_seconds,
            ..RulesParams::default()
        },
        c.seed + 3,
    );
    let orca = crowdfit_sim::orca::generate(
        &OrcaParams {
            seconds: c.crowd_seconds,
            ..OrcaParams::default()
        },
        c.seed + 5,
    );
    let example_based = crowdfit_sim::example_based::generate(
        &[&train.scene],
        &ExampleCrowdParams {
            seconds: c.crowd_seconds,
            ..ExampleCrowdParams::default()
        },
        c.seed + 4,
    )?;
    write_csv(&path("example-based.csv"), &example_based, None)?;
    write_csv(&path("flock.csv"), &flock, None)?;
    write_csv(&path("rules.csv"), &rules, None)?;
    write_csv(&path("orca.csv"), &orca, None)?;
    Ok(Simulated {
        train,
        test,
        flock,
        rules,
        orca,
        example_based,
    })
}

/// The demo's graphs (phase 2).
struct Graphs {
    pre: crowdfit_pipeline::stages::Preprocessed,
    graph: Arc<Graph>,
    maps_dir: PathBuf,
    tuned: TuneReport,
    tuned_pre: crowdfit_pipeline::stages::Preprocessed,
    tuned_graph: Arc<Graph>,
}

/// Phase 2: the default graph of the training scene (with its map pictures), the tuning
/// by cross-validation and the tuned graph.
fn build_graphs(
    c: &DemoConfig,
    path: &dyn Fn(&str) -> PathBuf,
    obs: &dyn Observer,
    phase: &dyn Fn(&str),
) -> Result<Graphs> {
    phase("preprocessing the training scene into an action graph");
    let pre = preprocess(
        &[path("train.csv")],
        &PreprocessOptions::default(),
        &path("graph"),
        false,
        obs,
    )?;
    let graph = Arc::new(Graph::load(&pre.graph)?);
    let maps_dir = path("maps");
    render_maps(graph.maps(), &maps_dir, 1)?;
    phase("tuning the scoring choices by cross-validation on the training scene");
    let tune_dir = path("tuned");
    let tuned = tune(
        &[path("train.csv")],
        &TuneOptions {
            seed: c.seed,
            grid: c.tune_grid.clone(),
            ..TuneOptions::default()
        },
        &tune_dir,
        false,
        obs,
    )?;
    write_tune_report(&tuned, &tune_dir)?;
    let tuned_pre = preprocess(&[path("train.csv")], &tuned.options, &tune_dir, false, obs)?;
    let tuned_graph = Arc::new(Graph::load(&tuned_pre.graph)?);
    Ok(Graphs {
        pre,
        graph,
        maps_dir,
        tuned,
        tuned_pre,
        tuned_graph,
    })
}

/// The viewer page: the held-out fit against the truth and random, side by side.
fn write_viewer(
    out: &std::path::Path,
    jobs: &[Job],
    fitted: &[(Scene, Targets)],
    test: &crowdfit_sim::storefront::Generated,
    graph: &Graph,
    explained: Option<&str>,
) -> Result<()> {
    fn panel<'a>(label: &str, name: &str, (s, t): (&'a Scene, &'a Targets)) -> Panel<'a> {
        Panel {
            label: label.to_owned(),
            name: name.to_owned(),
            scene: s,
            targets: Some(t),
        }
    }
    let find = |want: &str| {
        jobs.iter()
            .zip(fitted)
            .find(|(j, _)| matches!(j, Job::Method(n, _) if *n == want))
            .map(|(_, (s, t))| (s, t))
    };
    let mut panels = Vec::new();
    if let Some(f) = find("graph") {
        panels.push(panel("action graph", "fit-test-graph.csv", f));
    }
    panels.push(panel("truth", "test.csv", (&test.scene, &test.targets)));
    if let Some(f) = find("random") {
        panels.push(panel("random", "fit-test-random.csv", f));
    }
    let html = viewer_html(
        "crowdfit demo: the held-out scene, fitted",
        &panels,
        Some(graph),
        explained,
    )?;
    crowdfit_artifact::write_atomic(out, html.as_bytes())?;
    Ok(())
}

/// Phase 5: the closed loop beside the open one. The built-in corridor (its actions change
/// walking; the store-front's do not, ×0.97–1.07) is preprocessed into a graph; one ORCA
/// crowd of 30 walkers is fitted with it after it walked, and the same crowd runs with
/// the fitter in the loop (`simulate::orca_closed_loop`).
fn close_the_loop(
    c: &DemoConfig,
    path: &dyn Fn(&str) -> PathBuf,
    obs: &dyn Observer,
) -> Result<ClosedLoop> {
    use crowdfit_pipeline::simulate::{orca_closed_loop, walking_by_action};
    let corridor = crowdfit_sim::corridor::generate(
        &crowdfit_sim::corridor::CorridorParams::default(),
        c.seed + 6,
    );
    write_csv(&path("corridor.csv"), &corridor, None)?;
    let pre = preprocess(
        &[path("corridor.csv")],
        &PreprocessOptions::default(),
        &path("corridor"),
        false,
        obs,
    )?;
    let graph = Arc::new(Graph::load(&pre.graph)?);
    let p = OrcaParams {
        seconds: c.crowd_seconds,
        agents: 30,
        ..OrcaParams::default()
    };
    let seed = c.seed + 5;
    let walked = crowdfit_sim::orca::generate(&p, seed);
    let open = fit_scene_explained(
        Arc::clone(&graph),
        &walked,
        FitterParams::default().with_seed(seed),
        &[],
        &Quiet,
        None,
    )?;
    write_csv(&path("orca-open-loop.csv"), &open.0, Some(&open.1))?;
    let closed = orca_closed_loop(&p, seed, Arc::clone(&graph))?;
    write_csv(&path("orca-closed-loop.csv"), &closed.0, Some(&closed.1))?;
    let row = |label: &str, s: &Scene| {
        let by = walking_by_action(s);
        let get = |a: &str| by.get(a).copied().unwrap_or_default();
        let (none, phone, wait) = (get("none"), get("phone"), get("wait"));
        let over = |w: crowdfit_pipeline::simulate::Walking| {
            if none.mean_mps() > 0.0 {
                w.mean_mps() / none.mean_mps()
            } else {
                0.0
            }
        };
        LoopRow {
            label: label.to_owned(),
            phone_speed: over(phone),
            wait_speed: over(wait),
            wait_standing: wait.standing_share(),
            idle_standing: none.standing_share(),
            action_frames: phone.frames + wait.frames,
        }
    };
    let rows = vec![
        row("corridor (training)", &corridor),
        row("ORCA, open loop", &open.0),
        row("ORCA, closed loop", &closed.0),
    ];
    let id = |a: &str| graph.action_id(a).ok();
    let (phone, wait) = (id("phone"), id("wait"));
    let learned = (
        phone.map_or(1.0, |a| graph.walking(a).speed_ratio),
        wait.map_or(1.0, |a| graph.walking(a).speed_ratio),
        wait.map_or(0.0, |a| graph.walking(a).stop_chance),
    );
    let plot = path("plot_closed_loop.png");
    grouped_bars(
        &plot,
        "Walking on an action, open and closed loop",
        "speed over idle; share standing",
        &[
            "phone: speed over idle".to_owned(),
            "wait: speed over idle".to_owned(),
            "wait: share standing".to_owned(),
        ],
        &rows
            .iter()
            .map(|r| {
                (
                    r.label.clone(),
                    vec![r.phone_speed, r.wait_speed, r.wait_standing],
                )
            })
            .collect::<Vec<_>>(),
    )?;
    let viewer = path("viewer-closed-loop.html");
    let panels = [Panel {
        label: "ORCA, fitter in the loop".to_owned(),
        name: "orca-closed-loop.csv".to_owned(),
        scene: &closed.0,
        targets: Some(&closed.1),
    }];
    let html = viewer_html(
        "crowdfit demo: the closed loop (ORCA walking as the corridor's actions did)",
        &panels,
        Some(&graph),
        None,
    )?;
    crowdfit_artifact::write_atomic(&viewer, html.as_bytes())?;
    Ok(ClosedLoop {
        graph: pre.graph,
        learned,
        rows,
        tagged: path("orca-closed-loop.csv"),
        viewer,
        plot,
    })
}

/// The §6.3 row of a fitted crowd.
fn crowd_row(label: &str, s: &Scene) -> CrowdRow {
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
    CrowdRow {
        label: label.to_owned(),
        people: s.people.len(),
        instances: total,
        talk_pct: pct(talk_n),
        solo_pct: pct(count(&solo)),
        mean_talk_frames: if talk_n == 0 {
            0.0
        } else {
            frames(&talk) as f64 / talk_n as f64
        },
    }
}

impl DemoReport {
    /// `report.md`.
    pub fn to_markdown(&self) -> String {
        let c = &self.config;
        let dir = &c.out;
        let mut r = String::new();
        let _ = writeln!(r, "# crowdfit demo report\n");
        let _ = writeln!(
            r,
            "Made by `crowdfit demo --out {} --seconds {} --seed {}` in {:.1} s. Training scene: {} ({} people), held-out scene: {} ({} people), both {:.0} s of the built-in store-front scene.\n",
            dir.display(),
            c.seconds,
            c.seed,
            self.seconds_taken,
            dir.join("train.csv").display(),
            self.train_people,
            dir.join("test.csv").display(),
            self.test_people,
            c.seconds
        );
        let _ = writeln!(
            r,
            "## Table 1: fitted actions against the held-out scene's true tags\n"
        );
        r.push_str(&self.table1);
        let _ = writeln!(
            r,
            "\nThe paper's own Table 1 (action graph against its real data): TV distance {}, mean length error {}.\n",
            paper::TABLE1_GRAPH_TV,
            paper::TABLE1_GRAPH_LENGTH_ERROR
        );
        let _ = writeln!(
            r,
            "`tuned` is the graph whose scoring parameters were chosen by cross-validation on the training scene alone (below). `prior` knows the training's own start rates and lengths but not the stimuli: the context table (action shares per stimulus context) shows what the graph learned about *when* beyond it.\n"
        );
        let _ = writeln!(r, "## Tuning by cross-validation\n");
        let _ = writeln!(
            r,
            "{} candidates on {} folds of the training scene ({}) in {:.1} s. Chosen:\n\n{}\n![cross-validation](tuned/tune.png)\n",
            self.tune.scored.len(),
            self.tune.folds.len(),
            self.tune.folds.join("; "),
            self.tune.seconds,
            self.tune.chosen_text()
        );
        r.push_str(&self.tune.table());
        let _ = writeln!(r);
        let plot = |i: usize| file_name(&self.plots[i]);
        let _ = writeln!(r, "![frequency]({})\n![length]({})\n", plot(0), plot(1));
        let _ = writeln!(r, "## Table 2: action instances against W_none\n");
        let _ = writeln!(r, "| W_none | crowdfit | paper |\n|---:|---:|---:|");
        for (&(w, n), &(_, p)) in self.wnone.iter().zip(&paper::TABLE2) {
            let _ = writeln!(r, "| {w} | {n} | {p} |");
        }
        let _ = writeln!(r, "\n![W_none]({})\n", plot(2));
        let _ = writeln!(r, "## §6.3: one graph, different crowds\n");
        let _ = writeln!(
            r,
            "| crowd | people | action instances | talk % | solo % (phone, look down, watch) | mean talk length |\n|---|---:|---:|---:|---:|---:|"
        );
        for row in &self.crowds {
            let _ = writeln!(
                r,
                "| {} | {} | {} | {:.1} | {:.1} | {:.0} |",
                row.label,
                row.people,
                row.instances,
                row.talk_pct,
                row.solo_pct,
                row.mean_talk_frames
            );
        }
        let paper_crowds: Vec<String> = paper::CROWDS
            .iter()
            .map(|(l, t, _)| format!("{t}% ({l})"))
            .collect();
        let paper_solo: Vec<String> = paper::CROWDS
            .iter()
            .map(|(_, _, s)| format!("{s}%"))
            .collect();
        let _ = writeln!(
            r,
            "\nThe held-out store-front row is the reference (a crowd like the one the graph was trained on). The paper: talk {}; solo {}.\n",
            paper_crowds.join(", "),
            paper_solo.join(" / ")
        );
        self.closed_loop_markdown(&mut r);
        let _ = writeln!(
            r,
            "## Watch it\n\nOpen `viewer.html` in a browser: the held-out scene fitted by the action graph, its true tags and the random baseline, side by side; click an agent for its action, its validity region and why its last decision went as it did.\n"
        );
        let _ = writeln!(
            r,
            "## Maps\n\nOne picture per action and stimulus type in `maps/` (heat: influence; blue: validity circles; arrow: the subject).\n"
        );
        for img in [
            "talk_left_person",
            "talk_right_person",
            "look_left_poi",
            "look_right_poi",
        ] {
            let _ = writeln!(r, "![{img}](maps/map_{img}.png)");
        }
        r
    }

    /// The closed loop's section of `report.md`.
    fn closed_loop_markdown(&self, r: &mut String) {
        let l = &self.closed_loop;
        let _ = writeln!(r, "## The closed loop: actions that change walking\n");
        let _ = writeln!(
            r,
            "The store-front's actions leave walking as it was, so this part trains on the built-in corridor (`corridor.csv`: phoning halves the speed, half of the waits stand still), into `{}`. It learned phone ×{:.3}, wait ×{:.3} with a stop chance of {:.3}. One ORCA crowd of 30 walkers, {} s, is fitted with that graph after it walked (open loop, `orca-open-loop.csv`) and runs with the fitter in the loop (closed loop, `{}`, as `crowdfit simulate orca --behaviour` does): each walker's preferred speed follows its current action's learned gait.\n",
            l.graph
                .strip_prefix(&self.config.out)
                .unwrap_or(&l.graph)
                .display(),
            l.learned.0,
            l.learned.1,
            l.learned.2,
            self.config.crowd_seconds,
            file_name(&l.tagged)
        );
        let _ = writeln!(
            r,
            "| crowd | phone: speed over idle | wait: speed over idle | wait: standing | idle: standing | frames on an action |\n|---|---:|---:|---:|---:|---:|"
        );
        for row in &l.rows {
            let _ = writeln!(
                r,
                "| {} | {:.3} | {:.3} | {:.3} | {:.3} | {} |",
                row.label,
                row.phone_speed,
                row.wait_speed,
                row.wait_standing,
                row.idle_standing,
                row.action_frames
            );
        }
        let _ = writeln!(
            r,
            "\nIn the open loop the tags change nothing: phoners and waiters walk on at the crowd's speed. In the closed loop they slow down and stand as the corridor's people did. One run of a small crowd: the test `closed_loop` measures the same over four seeds (`docs/runtime.md`, \"The closed loop\"). Watch it in `{}`.\n\n![closed loop]({})\n",
            file_name(&l.viewer),
            file_name(&l.plot)
        );
    }

    /// The summary the command line prints.
    pub fn summary_text(&self) -> String {
        let mut s = String::new();
        let _ = writeln!(
            s,
            "crowdfit demo: done in {:.1} s, everything in {}",
            self.seconds_taken,
            self.config.out.display()
        );
        let _ = writeln!(s, "  held-out store-front, against its true tags:");
        for (label, x) in &self.methods {
            let _ = writeln!(
                s,
                "    {label:<10} TV distance {:.3}  mean length error {:.3}  thin-air rate {:.3}  instances {:.2}x  context TV {:.3}",
                x.tv_distance, x.mean_length_error, x.thin_air_rate, x.instance_ratio, x.context.tv
            );
        }
        let _ = writeln!(
            s,
            "  tuned by cross-validation in {:.1} s: {}",
            self.tune.seconds,
            self.tune.chosen().candidate.label()
        );
        let _ = writeln!(
            s,
            "    (the paper's action graph: TV {}, mean length error {})",
            paper::TABLE1_GRAPH_TV,
            paper::TABLE1_GRAPH_LENGTH_ERROR
        );
        let counts: Vec<u64> = self.wnone.iter().map(|&(_, n)| n).collect();
        let ws: Vec<String> = self.wnone.iter().map(|(w, _)| w.to_string()).collect();
        let ps: Vec<String> = paper::TABLE2.iter().map(|(_, p)| p.to_string()).collect();
        let _ = writeln!(
            s,
            "  W_none {} -> action instances {counts:?} (paper: {})",
            ws.join("/"),
            ps.join("/")
        );
        for row in &self.crowds {
            let _ = writeln!(
                s,
                "  {:<24} talk {:5.1}%  solo {:5.1}%  mean talk {:3.0} frames",
                row.label, row.talk_pct, row.solo_pct, row.mean_talk_frames
            );
        }
        for row in &self.closed_loop.rows {
            let _ = writeln!(
                s,
                "  {:<24} phone x{:.2}  wait x{:.2}, standing {:4.1}%",
                row.label,
                row.phone_speed,
                row.wait_speed,
                100.0 * row.wait_standing
            );
        }
        let _ = writeln!(s, "  report:   {}", self.report.display());
        let _ = writeln!(s, "  graph:    {}", self.graph.display());
        let _ = writeln!(s, "  tuned:    {}", self.tuned_graph.display());
        let _ = writeln!(s, "  tagged:   {}", self.tagged.display());
        let _ = writeln!(
            s,
            "  viewer:   {}  (open it in a browser)",
            self.viewer.display()
        );
        let _ = writeln!(
            s,
            "  loop:     {}  (the closed loop, in a browser)",
            self.closed_loop.viewer.display()
        );
        let _ = writeln!(s, "  maps:     {}/", self.maps_dir.display());
        let plots: Vec<String> = self.plots.iter().map(|p| p.display().to_string()).collect();
        let _ = writeln!(s, "  plots:    {}", plots.join(", "));
        s
    }
}
