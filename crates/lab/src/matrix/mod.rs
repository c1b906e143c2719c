//! The fidelity matrix (`crowdfit eval --matrix`, `just fidelity-matrix`): train → test
//! pairs from independent sources, each fitted by every column of [`COLUMNS`] with
//! several fitter seeds, and measured against the held-out truth (means and standard
//! deviations over the seeds; [`report`] writes the tables).
//!
//! Rows: the store-front scene (one seed → another, and → a denser crowd), the plaza
//! scene (a second family whose behaviour model differs on purpose), and real videos from
//! `../shared/data` (zara01 → zara02, students001 → students003, ETH eth → hotel) tagged
//! by the rule annotators of [`crowdfit_sim::conventions`]: `groups` (built on the data's
//! human-annotated groups), `glances` (the same with untargeted glances, zara only) and
//! `abreast`. students001 has no group annotation, so that pair is tagged by `abreast`
//! only. Rows whose data is missing are skipped with a note.

mod report;

pub use crowdfit_pipeline::travel::{Pass, Travel, travel};
pub use report::{FIGURES, Figure, verdict, write_matrix};

use std::path::{Path, PathBuf};
use std::sync::Arc;

use crowdfit_runtime::{FitterParams, Graph, KernelQuery, Method, TimingMode};
use crowdfit_sim::plaza::PlazaParams;
use crowdfit_sim::storefront::StorefrontParams;
use crowdfit_traj::{Scene, write_csv};
use rayon::prelude::*;

use crate::chart::write_tune_report;
use crowdfit_pipeline::annotate::{annotate_file, convention};
use crowdfit_pipeline::eval::{MIN_INSTANCES_FOR_LENGTH, Measured, Summary, actions, summary};
use crowdfit_pipeline::fit::{Targets, fit_scene};
use crowdfit_pipeline::params::ImportParams;
use crowdfit_pipeline::stages::preprocess;
use crowdfit_pipeline::tune::{Candidate, TuneOptions, tune};
use crowdfit_pipeline::{Observer, Quiet, Result};

/// Where a row's scenes come from.
#[derive(Debug, Clone, PartialEq)]
pub enum Source {
    /// The store-front scene with this seed.
    Storefront(u64),
    /// The store-front scene with this seed and about four times the crowd
    /// ([`DENSE_ARRIVALS_PER_S`] people arriving per second).
    StorefrontDense(u64),
    /// The plaza scene with this seed.
    Plaza(u64),
    /// A real video under the data folder, tagged by a convention (with a group file
    /// under the data folder for `groups`).
    Real {
        file: &'static str,
        groups: Option<&'static str>,
        convention: &'static str,
    },
}

/// One row: train on one source, test on another.
#[derive(Debug, Clone, PartialEq)]
pub struct RowSpec {
    pub name: &'static str,
    /// A label short enough for a plot.
    pub short: &'static str,
    pub train: Source,
    pub test: Source,
}

const fn real(
    file: &'static str,
    groups: Option<&'static str>,
    convention: &'static str,
) -> Source {
    Source::Real {
        file,
        groups,
        convention,
    }
}

/// The matrix's rows.
pub fn rows() -> Vec<RowSpec> {
    vec![
        RowSpec {
            name: "store-front s1 → s2",
            short: "store-front",
            train: Source::Storefront(1),
            test: Source::Storefront(2),
        },
        RowSpec {
            name: "store-front s1 → dense s2",
            short: "dense store-front",
            train: Source::Storefront(1),
            test: Source::StorefrontDense(2),
        },
        RowSpec {
            name: "plaza s1 → s2",
            short: "plaza",
            train: Source::Plaza(1),
            test: Source::Plaza(2),
        },
        RowSpec {
            name: "zara01 → zara02, groups",
            short: "zara groups",
            train: real(
                "ucy/crowds_zara01.vsp",
                Some("ucy/yamaguchi/data_zara01/groups.txt"),
                "groups",
            ),
            test: real(
                "ucy/crowds_zara02.vsp",
                Some("ucy/yamaguchi/data_zara02/groups.txt"),
                "groups",
            ),
        },
        RowSpec {
            name: "zara01 → zara02, glances",
            short: "zara glances",
            train: real(
                "ucy/crowds_zara01.vsp",
                Some("ucy/yamaguchi/data_zara01/groups.txt"),
                "glances",
            ),
            test: real(
                "ucy/crowds_zara02.vsp",
                Some("ucy/yamaguchi/data_zara02/groups.txt"),
                "glances",
            ),
        },
        RowSpec {
            name: "zara01 → zara02, abreast",
            short: "zara abreast",
            train: real("ucy/crowds_zara01.vsp", None, "abreast"),
            test: real("ucy/crowds_zara02.vsp", None, "abreast"),
        },
        RowSpec {
            name: "students001 → students003, abreast",
            short: "students abreast",
            train: real("ucy/students001.vsp", None, "abreast"),
            test: real("ucy/students003.vsp", None, "abreast"),
        },
        RowSpec {
            name: "eth → hotel, groups",
            short: "ETH groups",
            train: real(
                "eth/seq_eth/obsmat.txt",
                Some("eth/seq_eth/groups.txt"),
                "groups",
            ),
            test: real(
                "eth/seq_hotel/obsmat.txt",
                Some("eth/seq_hotel/groups.txt"),
                "groups",
            ),
        },
        RowSpec {
            name: "eth → hotel, abreast",
            short: "ETH abreast",
            train: real("eth/seq_eth/obsmat.txt", None, "abreast"),
            test: real("eth/seq_hotel/obsmat.txt", None, "abreast"),
        },
    ]
}

/// People arriving per second in the dense store-front row (the default scene: 0.24).
pub const DENSE_ARRIVALS_PER_S: f64 = 1.0;

/// What the matrix runs on.
#[derive(Debug, Clone, PartialEq)]
pub struct MatrixOptions {
    /// The real data folder.
    pub data: PathBuf,
    /// Length of the generated scenes, seconds.
    pub seconds: f64,
    /// Seed of the annotators (the truth of the real rows).
    pub seed: u64,
    /// The fitter seeds every column is fitted with.
    pub fit_seeds: Vec<u64>,
    /// Tuning (its `base` is the default graph's options).
    pub tune: TuneOptions,
    /// Only rows whose name contains one of these (all when empty).
    pub only: Vec<String>,
}

/// Fitter seeds of a matrix run unless told otherwise.
pub const FIT_SEEDS: usize = 5;

impl Default for MatrixOptions {
    fn default() -> Self {
        Self {
            data: PathBuf::from("../shared/data"),
            seconds: 600.0,
            seed: 1,
            fit_seeds: (1..=FIT_SEEDS as u64).collect(),
            tune: TuneOptions::default(),
            only: Vec::new(),
        }
    }
}

/// The columns:
/// - `default`: the graph with every default;
/// - `tuned`: `preprocess --tune` on the training input alone;
/// - `paper`: the paper's method, the default graph but for its decision timing and its
///   form of the similarity (`--timing paper --alpha paper`);
/// - `prior`: the training's own start rates and durations, blind to the stimuli;
/// - `random`, `random-vm`: random actions, without and with the validity maps;
/// - `clocked`: the default graph's timing model decided on a clock, every Δ frames, with
///   the exact query (`--timing clocked`: the default of graph schema 8 and before);
/// - `exact`: the default graph on events with the exact query instead of the evidence
///   table (`fit --kernel exact`);
/// - `inferred`: the default graph fitted without the test scene's groups, its
///   companions inferred from motion (the same as `default` on a row without groups).
pub const COLUMNS: [&str; 9] = [
    "default",
    "tuned",
    "paper",
    "prior",
    "random",
    "random-vm",
    "clocked",
    "exact",
    "inferred",
];

/// One column's figures, one per fitter seed.
#[derive(Debug, Clone)]
pub struct Seeds {
    pub runs: Vec<Summary>,
}

impl Seeds {
    /// The mean of `f` over the seeds.
    pub fn mean(&self, f: impl Fn(&Summary) -> f64) -> f64 {
        let n = self.runs.len().max(1) as f64;
        self.runs.iter().map(&f).sum::<f64>() / n
    }

    /// The sample standard deviation of `f` over the seeds (0 for one seed).
    pub fn sd(&self, f: impl Fn(&Summary) -> f64) -> f64 {
        let n = self.runs.len();
        if n < 2 {
            return 0.0;
        }
        let m = self.mean(&f);
        (self.runs.iter().map(|x| (f(x) - m).powi(2)).sum::<f64>() / (n - 1) as f64).sqrt()
    }

    /// The standard error of the mean of `f`.
    pub fn se(&self, f: impl Fn(&Summary) -> f64) -> f64 {
        self.sd(&f) / (self.runs.len().max(1) as f64).sqrt()
    }
}

/// True when `a`'s mean of `f` is below `b`'s by more than 2 standard errors of the
/// difference: a difference the seeds' noise does not explain.
pub fn clearly_below(a: &Seeds, b: &Seeds, f: impl Fn(&Summary) -> f64 + Copy) -> bool {
    let gap = b.mean(f) - a.mean(f);
    gap > 2.0 * (a.se(f).powi(2) + b.se(f).powi(2)).sqrt()
}

/// One row's results.
#[derive(Debug, Clone)]
pub struct Row {
    pub name: String,
    pub short: String,
    pub train_people: usize,
    pub test_people: usize,
    pub true_instances: u64,
    /// The action with the longest true mean length (among those with a length error).
    pub longest: Option<String>,
    /// Per column of [`COLUMNS`], over the fitter seeds.
    pub results: Vec<Seeds>,
    /// The training tags themselves against the test's: how far the two sources differ
    /// before any fitting (TV and lengths; the instance ratio only compares sizes).
    pub reference: Summary,
    pub tuned: Candidate,
    pub tune_seconds: f64,
    /// Every stage-1 candidate's cross-validation objective on this row's training data.
    pub cv: Vec<(Candidate, Option<f64>)>,
    /// Whether the default graph's validity regions hold the true tags of the training
    /// and the test scene ([`travel`]).
    pub travel: Vec<Travel>,
    /// Whom the true talk of the test scene is toward, and the training's.
    pub truth_whom: crowdfit_pipeline::whom::Whom,
    pub train_whom: crowdfit_pipeline::whom::Whom,
}

impl Row {
    /// The results of column `name`.
    pub fn column(&self, name: &str) -> &Seeds {
        let i = COLUMNS.iter().position(|c| *c == name).unwrap_or(0);
        &self.results[i]
    }
}

/// The matrix.
#[derive(Debug, Clone)]
pub struct MatrixReport {
    pub rows: Vec<Row>,
    /// Rows left out, with why.
    pub skipped: Vec<(String, String)>,
    /// The fitter seeds.
    pub fit_seeds: Vec<u64>,
    pub seconds: f64,
}

fn make(src: &Source, o: &MatrixOptions) -> Result<Option<(Scene, Targets)>> {
    Ok(Some(match src {
        Source::Storefront(seed) | Source::StorefrontDense(seed) => {
            let mut p = StorefrontParams {
                seconds: o.seconds,
                ..StorefrontParams::default()
            };
            if matches!(src, Source::StorefrontDense(_)) {
                p.arrivals_per_s = DENSE_ARRIVALS_PER_S;
            }
            let g = crowdfit_sim::storefront::generate(&p, *seed);
            (g.scene, g.targets)
        }
        Source::Plaza(seed) => {
            let g = crowdfit_sim::plaza::generate(
                &PlazaParams {
                    seconds: o.seconds,
                    ..PlazaParams::default()
                },
                *seed,
            );
            (g.scene, g.targets)
        }
        Source::Real {
            file,
            groups,
            convention: c,
        } => {
            let path = o.data.join(file);
            let groups = groups.map(|g| o.data.join(g));
            if !path.exists() || groups.as_ref().is_some_and(|g| !g.exists()) {
                return Ok(None);
            }
            annotate_file(
                &path,
                &ImportParams::default(),
                groups.as_deref(),
                &convention(c)?,
                o.seed,
            )?
        }
    }))
}

fn slug(name: &str) -> String {
    name.chars()
        .map(|c| if c.is_ascii_alphanumeric() { c } else { '-' })
        .collect::<String>()
        .split('-')
        .filter(|s| !s.is_empty())
        .collect::<Vec<_>>()
        .join("-")
}

/// Runs the matrix into `dir` (a folder per row: scenes, default, tuned and paper
/// graphs, the first seed's fits, `tune.md`); writes nothing else (see
/// [`write_matrix`]). The fits of a row run in parallel; the result does not depend on
/// the thread count.
pub fn run(o: &MatrixOptions, dir: &Path, obs: &dyn Observer) -> Result<MatrixReport> {
    let start = std::time::Instant::now();
    if o.fit_seeds.is_empty() {
        return Err(crowdfit_pipeline::Error::param(
            "--fit-seeds",
            "at least one seed",
            "none",
        ));
    }
    crowdfit_pipeline::create_dir(dir)?;
    let _lock = crowdfit_pipeline::lock::DirLock::acquire(dir)?;
    let mut out = MatrixReport {
        rows: Vec::new(),
        skipped: Vec::new(),
        fit_seeds: o.fit_seeds.clone(),
        seconds: 0.0,
    };
    for spec in rows() {
        if !o.only.is_empty() && !o.only.iter().any(|w| spec.name.contains(w.as_str())) {
            continue;
        }
        let (Some(train), Some(test)) = (make(&spec.train, o)?, make(&spec.test, o)?) else {
            out.skipped.push((
                spec.name.to_owned(),
                format!("its data is not under {}", o.data.display()),
            ));
            obs.note(&format!("matrix: {} skipped (no data)", spec.name));
            continue;
        };
        obs.note(&format!("matrix: {}", spec.name));
        out.rows.push(run_row(
            &spec,
            &train,
            &test,
            o,
            &dir.join(slug(spec.name)),
            obs,
        )?);
    }
    out.seconds = start.elapsed().as_secs_f64();
    Ok(out)
}

/// One row: its graphs (cached by the stages' freshness), then every column × seed fit.
fn run_row(
    spec: &RowSpec,
    train: &(Scene, Targets),
    test: &(Scene, Targets),
    o: &MatrixOptions,
    rd: &Path,
    obs: &dyn Observer,
) -> Result<Row> {
    crowdfit_pipeline::create_dir(rd)?;
    let train_csv = rd.join("train.csv");
    let test_csv = rd.join("test.csv");
    write_if_changed(&train_csv, &train.0, &train.1)?;
    write_if_changed(&test_csv, &test.0, &test.1)?;
    let inputs = [train_csv];
    let tuned = tune(&inputs, &o.tune, &rd.join("tuned"), false, obs)?;
    write_tune_report(&tuned, &rd.join("tuned"))?;
    // The paper's method: its decision timing over its form of the similarity.
    let mut paper = o.tune.base.clone();
    paper.graph.timing.mode = TimingMode::Paper;
    paper.cluster.alpha = crowdfit_cluster::SimParams::paper(1).alpha;
    let load = |p: &Path| -> Result<Arc<Graph>> { Ok(Arc::new(Graph::load(p)?)) };
    let default_graph =
        load(&preprocess(&inputs, &o.tune.base, &rd.join("default"), false, &Quiet)?.graph)?;
    let tuned_graph =
        load(&preprocess(&inputs, &tuned.options, &rd.join("tuned"), false, &Quiet)?.graph)?;
    let paper_graph = load(&preprocess(&inputs, &paper, &rd.join("paper"), false, &Quiet)?.graph)?;
    // The same timing model on a clock.
    let mut clocked = o.tune.base.clone();
    clocked.graph.timing.mode = TimingMode::Clocked;
    let clocked_graph =
        load(&preprocess(&inputs, &clocked, &rd.join("clocked"), false, &Quiet)?.graph)?;
    let truth = Measured::of("truth", &test.0, Some(&test.1));
    let travel = travel(&default_graph, &train.0, &test.0)?;
    // One fit per column: the array's length makes the compiler hold them equal.
    let fits: [(Arc<Graph>, Method, Option<KernelQuery>); COLUMNS.len()] = [
        (default_graph.clone(), Method::Graph, None),
        (tuned_graph, Method::Graph, None),
        (paper_graph, Method::Graph, None),
        (default_graph.clone(), Method::Prior, None),
        (default_graph.clone(), Method::Random, None),
        (default_graph.clone(), Method::RandomValidity, None),
        (clocked_graph, Method::Graph, None),
        (
            default_graph.clone(),
            Method::Graph,
            Some(KernelQuery::Exact),
        ),
        (default_graph.clone(), Method::Graph, None),
    ];
    // The test scene as a host without groups sees it (its groups stay the measure).
    let bare = Scene {
        groups: Vec::new(),
        ..test.0.clone()
    };
    let jobs: Vec<(usize, usize)> = (0..COLUMNS.len())
        .flat_map(|c| (0..o.fit_seeds.len()).map(move |k| (c, k)))
        .collect();
    let done = std::sync::atomic::AtomicU64::new(0);
    let measured: Vec<Measured> = jobs
        .par_iter()
        .map(|&(c, k)| {
            let (g, m, kq) = &fits[c];
            let mut params = FitterParams::default()
                .with_seed(o.fit_seeds[k])
                .with_method(*m);
            params.kernel_query = *kq;
            let hidden = COLUMNS[c] == "inferred";
            let (mut s, t) = fit_scene(
                g.clone(),
                if hidden { &bare } else { &test.0 },
                params,
                &[],
                &Quiet,
            )?;
            s.groups.clone_from(&test.0.groups);
            if k == 0 {
                write_csv(&rd.join(format!("fit-{}.csv", COLUMNS[c])), &s, Some(&t))?;
            }
            let n = done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
            obs.progress(n, jobs.len() as u64);
            Ok(Measured::of(COLUMNS[c], &s, Some(&t)))
        })
        .collect::<Result<_>>()?;
    let train_tags = Measured::of("train", &train.0, Some(&train.1));
    let all: Vec<&Measured> = std::iter::once(&truth)
        .chain(measured.iter())
        .chain(std::iter::once(&train_tags))
        .collect();
    let names = actions(&all);
    let longest = names
        .iter()
        .filter(|n| truth.instances(n) >= MIN_INSTANCES_FOR_LENGTH)
        .max_by(|a, b| truth.mean_len(a).total_cmp(&truth.mean_len(b)))
        .cloned();
    let mut results: Vec<Seeds> = (0..COLUMNS.len())
        .map(|_| Seeds { runs: Vec::new() })
        .collect();
    for (&(c, _), m) in jobs.iter().zip(&measured) {
        results[c].runs.push(summary(&truth, m, &names));
    }
    Ok(Row {
        name: spec.name.to_owned(),
        short: spec.short.to_owned(),
        train_people: train.0.people.len(),
        test_people: test.0.people.len(),
        true_instances: truth.stats.total_action_instances(),
        longest,
        results,
        reference: summary(&truth, &train_tags, &names),
        tuned: tuned.chosen().candidate.clone(),
        tune_seconds: tuned.seconds,
        cv: tuned
            .scored
            .iter()
            .filter(|x| x.stage == 1)
            .map(|x| (x.candidate.clone(), x.score()))
            .collect(),
        travel,
        truth_whom: truth.whom,
        train_whom: train_tags.whom,
    })
}

fn write_if_changed(path: &Path, s: &Scene, t: &Targets) -> Result<()> {
    let text = crowdfit_traj::write_csv_string(s, Some(t))?;
    if std::fs::read(path).ok().as_deref() != Some(text.as_bytes()) {
        crowdfit_artifact::write_atomic(path, text.as_bytes())?;
    }
    Ok(())
}
