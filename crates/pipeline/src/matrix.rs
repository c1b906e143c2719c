//! The fidelity matrix (`crowdfit eval --matrix`, `just fidelity-matrix`): train → test
//! pairs from independent sources, each fitted with the default graph, the tuned graph
//! and the two random baselines, and measured against the held-out truth.
//!
//! Rows: the store-front scene (one seed → another), the plaza scene (a second family
//! whose behaviour model differs on purpose), and real videos from `../shared/data`
//! (zara01 → zara02, students001 → students003, ETH eth → hotel) tagged by the rule
//! annotators of [`crowdfit_sim::conventions`]: `groups` (built on the data's
//! human-annotated groups) and `abreast`. students001 has no group annotation, so that
//! pair is tagged by `abreast` only. Rows whose data is missing are skipped with a note.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use crowdfit_runtime::{FitterParams, Graph, Method};
use crowdfit_sim::plaza::PlazaParams;
use crowdfit_sim::storefront::StorefrontParams;
use crowdfit_traj::{Scene, write_csv};

use crate::annotate::{annotate_file, convention};
use crate::eval::{Measured, Summary, actions, summary};
use crate::fit::{Targets, fit_scene};
use crate::params::ImportParams;
use crate::stages::preprocess;
use crate::tune::{Candidate, TuneOptions, objective, tune, write_report};
use crate::{Observer, Quiet, Result};

/// Where a row's scenes come from.
#[derive(Debug, Clone, PartialEq)]
pub enum Source {
    /// The store-front scene with this seed.
    Storefront(u64),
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

/// What the matrix runs on.
#[derive(Debug, Clone, PartialEq)]
pub struct MatrixOptions {
    /// The real data folder.
    pub data: PathBuf,
    /// Length of the generated scenes, seconds.
    pub seconds: f64,
    /// Seed of the annotators and fits.
    pub seed: u64,
    /// Tuning (its `base` is the default graph's options).
    pub tune: TuneOptions,
    /// Only rows whose name contains one of these (all when empty).
    pub only: Vec<String>,
}

impl Default for MatrixOptions {
    fn default() -> Self {
        Self {
            data: PathBuf::from("../shared/data"),
            seconds: 600.0,
            seed: 1,
            tune: TuneOptions::default(),
            only: Vec::new(),
        }
    }
}

/// The columns. `every-2delta` is the default graph deciding every 2Δ frames instead of
/// every Δ (half the decisions: what a host can trade for cost).
pub const COLUMNS: [&str; 5] = ["default", "tuned", "random", "random-vm", "every-2delta"];

/// The decision interval of the `every-2delta` column (and of `bench scale`'s row of
/// the same trade): twice the graph's Δ.
pub(crate) fn every_2delta(g: &Graph) -> u32 {
    2 * g.extract_params().delta_frames
}

/// One row's results.
#[derive(Debug, Clone)]
pub struct Row {
    pub name: String,
    pub short: String,
    pub train_people: usize,
    pub test_people: usize,
    pub true_instances: u64,
    /// Per column of [`COLUMNS`].
    pub results: Vec<Summary>,
    /// The training tags themselves against the test's: how far the two sources differ
    /// before any fitting (TV and lengths; the instance ratio only compares sizes).
    pub reference: Summary,
    pub tuned: Candidate,
    pub tune_seconds: f64,
    /// Every stage-1 candidate's cross-validation objective on this row's training data.
    pub cv: Vec<(Candidate, Option<f64>)>,
}

/// The matrix.
#[derive(Debug, Clone)]
pub struct MatrixReport {
    pub rows: Vec<Row>,
    /// Rows left out, with why.
    pub skipped: Vec<(String, String)>,
    pub seconds: f64,
}

fn make(src: &Source, o: &MatrixOptions) -> Result<Option<(Scene, Targets)>> {
    Ok(Some(match src {
        Source::Storefront(seed) => {
            let g = crowdfit_sim::storefront::generate(
                &StorefrontParams {
                    seconds: o.seconds,
                    ..StorefrontParams::default()
                },
                *seed,
            );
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

/// Runs the matrix into `dir` (a folder per row: scenes, default and tuned graphs, fits,
/// `tune.md`); writes nothing else (see [`write_matrix`]).
pub fn run(o: &MatrixOptions, dir: &Path, obs: &dyn Observer) -> Result<MatrixReport> {
    let start = std::time::Instant::now();
    crate::create_dir(dir)?;
    let _lock = crate::lock::DirLock::acquire(dir)?;
    let mut out = MatrixReport {
        rows: Vec::new(),
        skipped: Vec::new(),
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
        let rd = dir.join(slug(spec.name));
        crate::create_dir(&rd)?;
        let train_csv = rd.join("train.csv");
        let test_csv = rd.join("test.csv");
        write_if_changed(&train_csv, &train.0, &train.1)?;
        write_if_changed(&test_csv, &test.0, &test.1)?;
        let inputs = [train_csv];
        let tuned = tune(&inputs, &o.tune, &rd.join("tuned"), false, obs)?;
        write_report(&tuned, &rd.join("tuned"))?;
        let graphs = [
            preprocess(&inputs, &o.tune.base, &rd.join("default"), false, &Quiet)?.graph,
            preprocess(&inputs, &tuned.options, &rd.join("tuned"), false, &Quiet)?.graph,
        ];
        let default_graph = Arc::new(Graph::load(&graphs[0])?);
        let tuned_graph = Arc::new(Graph::load(&graphs[1])?);
        let truth = Measured::of("truth", &test.0, Some(&test.1));
        // One fit per column: the array's length makes the compiler hold them equal.
        let fits: [(Arc<Graph>, Method, u32); COLUMNS.len()] = [
            (default_graph.clone(), Method::Graph, 0),
            (tuned_graph, Method::Graph, 0),
            (default_graph.clone(), Method::Random, 0),
            (default_graph.clone(), Method::RandomValidity, 0),
            (
                default_graph.clone(),
                Method::Graph,
                every_2delta(&default_graph),
            ),
        ];
        let measured: Vec<Measured> = fits
            .into_iter()
            .zip(COLUMNS)
            .map(|((g, m, de), label)| {
                let (s, t) = fit_scene(
                    g,
                    &test.0,
                    FitterParams::default()
                        .with_seed(o.seed)
                        .with_method(m)
                        .with_decide_every(de),
                    &[],
                    &Quiet,
                )?;
                write_csv(&rd.join(format!("fit-{label}.csv")), &s, Some(&t))?;
                Ok(Measured::of(label, &s, Some(&t)))
            })
            .collect::<Result<_>>()?;
        let train_tags = Measured::of("train", &train.0, Some(&train.1));
        let all: Vec<&Measured> = std::iter::once(&truth)
            .chain(measured.iter())
            .chain(std::iter::once(&train_tags))
            .collect();
        let names = actions(&all);
        out.rows.push(Row {
            name: spec.name.to_owned(),
            short: spec.short.to_owned(),
            train_people: train.0.people.len(),
            test_people: test.0.people.len(),
            true_instances: truth.stats.total_action_instances(),
            results: measured
                .iter()
                .map(|m| summary(&truth, m, &names))
                .collect(),
            reference: summary(&truth, &train_tags, &names),
            tuned: tuned.chosen().candidate.clone(),
            tune_seconds: tuned.seconds,
            cv: tuned
                .scored
                .iter()
                .filter(|x| x.stage == 1)
                .map(|x| (x.candidate.clone(), x.score()))
                .collect(),
        });
    }
    out.seconds = start.elapsed().as_secs_f64();
    Ok(out)
}

fn write_if_changed(path: &Path, s: &Scene, t: &Targets) -> Result<()> {
    let text = crowdfit_traj::write_csv_string(s, Some(t))?;
    if std::fs::read(path).ok().as_deref() != Some(text.as_bytes()) {
        crowdfit_artifact::write_atomic(path, text.as_bytes())?;
    }
    Ok(())
}

/// The project's targets for a tuned row, and whether it meets them.
pub fn verdict(r: &Row) -> Vec<&'static str> {
    let (d, t, rnd, rvm) = (&r.results[0], &r.results[1], &r.results[2], &r.results[3]);
    let mut miss = Vec::new();
    if t.tv_distance > 0.08 {
        miss.push("TV");
    }
    if t.mean_length_error > 0.15 {
        miss.push("length");
    }
    if t.thin_air_rate > 0.01 {
        miss.push("thin-air");
    }
    if !(0.8..=1.25).contains(&t.instance_ratio) {
        miss.push("instances");
    }
    if t.tv_distance >= rnd.tv_distance.min(rvm.tv_distance)
        || t.mean_length_error >= rnd.mean_length_error.min(rvm.mean_length_error)
    {
        miss.push("baselines");
    }
    if objective(d) > 1.5 * objective(t) {
        miss.push("default > 1.5× tuned");
    }
    miss
}

impl MatrixReport {
    /// Defaults for the worst row: each stage-1 candidate's regret on a row is its
    /// cross-validation objective over the row's best (on the row's training data only);
    /// returns every candidate with its worst regret and the row it is worst on, best first.
    pub fn worst_row_regret(&self) -> Vec<(Candidate, f64, String)> {
        let Some(first) = self.rows.first() else {
            return Vec::new();
        };
        let mut out: Vec<(Candidate, f64, String)> = first
            .cv
            .iter()
            .map(|(c, _)| {
                let mut worst = (0.0_f64, String::new());
                for r in &self.rows {
                    let best =
                        r.cv.iter()
                            .filter_map(|x| x.1)
                            .fold(f64::INFINITY, f64::min);
                    let mine = r.cv.iter().find(|x| x.0 == *c).and_then(|x| x.1);
                    let regret = match mine {
                        Some(m) if best > 0.0 => m / best,
                        Some(_) => 1.0,
                        None => f64::INFINITY,
                    };
                    if regret > worst.0 {
                        worst = (regret, r.name.clone());
                    }
                }
                (c.clone(), worst.0, worst.1)
            })
            .collect();
        out.sort_by(|a, b| a.1.total_cmp(&b.1));
        out
    }

    /// The matrix as markdown.
    pub fn to_markdown(&self) -> String {
        let mut s = String::new();
        let _ = writeln!(
            s,
            "| row | column | TV | mean length err | thin-air | instances fitted/true | objective | per-action length error |"
        );
        let _ = writeln!(s, "|---|---|---:|---:|---:|---:|---:|---|");
        for r in &self.rows {
            for (c, x) in COLUMNS.iter().zip(&r.results) {
                let per = x
                    .length_errors
                    .iter()
                    .map(|(n, e)| format!("{n} {e:.2}"))
                    .collect::<Vec<_>>()
                    .join(", ");
                let _ = writeln!(
                    s,
                    "| {} | {c} | {:.3} | {:.3} | {:.3} | {:.2} | {:.2} | {per} |",
                    if *c == "default" { r.name.as_str() } else { "" },
                    x.tv_distance,
                    x.mean_length_error,
                    x.thin_air_rate,
                    x.instance_ratio,
                    objective(x)
                );
            }
        }
        let _ = writeln!(s);
        let _ = writeln!(
            s,
            "| row | train / test people | true instances | train tags vs test tags: TV, length err | tuned choice | tune s | tuned misses |"
        );
        let _ = writeln!(s, "|---|---:|---:|---:|---|---:|---|");
        for r in &self.rows {
            let v = verdict(r);
            let _ = writeln!(
                s,
                "| {} | {} / {} | {} | {:.3}, {:.3} | {} | {:.1} | {} |",
                r.name,
                r.train_people,
                r.test_people,
                r.true_instances,
                r.reference.tv_distance,
                r.reference.mean_length_error,
                r.tuned.label(),
                r.tune_seconds,
                if v.is_empty() {
                    "none".to_owned()
                } else {
                    v.join(", ")
                }
            );
        }
        for (n, why) in &self.skipped {
            let _ = writeln!(s, "\nSkipped: {n} ({why}).");
        }
        let regret = self.worst_row_regret();
        if !regret.is_empty() {
            let _ = writeln!(
                s,
                "\nDefaults for the worst row: each scoring setting's cross-validation objective on a row's training data over the row's best, at its worst row (lower is better).\n"
            );
            let _ = writeln!(s, "| setting | worst regret | on row |\n|---|---:|---|");
            for (c, r, row) in regret {
                let _ = writeln!(s, "| {} | {r:.2} | {row} |", c.label());
            }
        }
        s
    }

    /// One CSV row per matrix row and column.
    pub fn to_csv(&self) -> String {
        let mut s = String::from(
            "row,column,tv_distance,mean_length_error,thin_air_rate,instance_ratio,objective\n",
        );
        for r in &self.rows {
            for (c, x) in COLUMNS.iter().zip(&r.results) {
                let _ = writeln!(
                    s,
                    "\"{}\",{c},{:.6},{:.6},{:.6},{:.6},{:.6}",
                    r.name,
                    x.tv_distance,
                    x.mean_length_error,
                    x.thin_air_rate,
                    x.instance_ratio,
                    objective(x)
                );
            }
        }
        s
    }
}

/// Writes `matrix.md`, `matrix.csv` and two plots (`matrix_tv.png`, `matrix_length.png`,
/// each also as SVG) into `dir`.
pub fn write_matrix(r: &MatrixReport, dir: &Path) -> Result<Vec<PathBuf>> {
    let md = dir.join("matrix.md");
    let csv = dir.join("matrix.csv");
    crowdfit_artifact::write_atomic(&md, r.to_markdown().as_bytes())?;
    crowdfit_artifact::write_atomic(&csv, r.to_csv().as_bytes())?;
    let mut out = vec![md, csv];
    if r.rows.is_empty() {
        return Ok(out);
    }
    let names: Vec<String> = r.rows.iter().map(|x| x.short.clone()).collect();
    for (file, title, axis, f) in [
        (
            "matrix_tv.png",
            "TV distance to the held-out truth, per row (lower is better)",
            "TV distance",
            (|x: &Summary| x.tv_distance) as fn(&Summary) -> f64,
        ),
        (
            "matrix_length.png",
            "Mean length error against the held-out truth, per row (lower is better)",
            "mean length error",
            |x: &Summary| x.mean_length_error,
        ),
    ] {
        let series: Vec<(String, Vec<f64>)> = COLUMNS
            .iter()
            .enumerate()
            .map(|(c, label)| {
                (
                    (*label).to_owned(),
                    r.rows.iter().map(|row| f(&row.results[c])).collect(),
                )
            })
            .collect();
        let p = dir.join(file);
        crate::plot::grouped_bars(&p, title, axis, &names, &series)?;
        out.push(p);
    }
    Ok(out)
}
