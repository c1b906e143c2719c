//! Tuning the scoring choices by cross-validation on the training inputs alone
//! (`crowdfit tune`, `crowdfit preprocess --tune`; `docs/tuning.md`).
//!
//! Folds come from the training inputs only: with two or more inputs, each input (one
//! video) is held out in turn and the graph is built from the others; with one input, its
//! tracks are cut by start time into [`TuneOptions::folds`] blocks of whole tracks, each
//! held out in turn. Each fold's extraction and maps are made once, and each fold's
//! clustering once per clustering choice, as cached stage artifacts under
//! `DIR/folds/`; a candidate only builds a graph in memory and fits the held-out part.
//!
//! The search has two stages over [`TuneGrid`]: first every combination of the choices
//! that shape the scores (similarity, stimulus weights, kernel floor and shape, how
//! `none` is scored), at the base W_none and minimal length; then, at the best of those,
//! every W_none × minimal length. Candidates run in parallel; the result does not depend on
//! the thread count. Each candidate's score is [`objective`] of its held-out fits pooled
//! over the folds; the base setting is left only for a candidate better by more than the
//! noise ([`significantly_better`]).

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Instant;

use crowdfit_artifact::Artifact;
use crowdfit_cluster::ClustersBody;
use crowdfit_extract::ExamplesBody;
use crowdfit_maps::MapsBody;
use crowdfit_runtime::FitterParams;
use crowdfit_runtime::build::build_graph;
use crowdfit_traj::{Scene, write_csv};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::eval::{Measured, Summary, actions, summary};
use crate::fit::{Targets, fit_scene};
use crate::inputs::{load_scene, load_targets};
use crate::params::{ImportParams, PreprocessOptions, Similarity, WeightSource};
use crate::stages::{cluster_stage, extract_stage, maps_stage};
use crate::{Error, Observer, Quiet, Result};

/// One setting of the tuned choices.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Candidate {
    pub similarity: Similarity,
    pub weights: WeightSource,
    pub kernel_floor: f64,
    /// The kernel's shape: κ = clamp((s − floor) / (1 − floor), 0, 1) ^ power.
    pub kernel_power: f64,
    /// `None`: `none` edges are scored like any other; `Some(c)`: the constant c.
    pub none_constant: Option<f64>,
    /// The graph's W_none.
    pub none_weight: f64,
    /// Minimal length of every action, frames.
    pub min_len_frames: u32,
    /// The timing model's evidence prior (training frames).
    pub evidence_prior: f64,
}

impl Candidate {
    /// The setting `o` has.
    pub fn of(o: &PreprocessOptions) -> Self {
        Self {
            similarity: o.cluster.similarity,
            weights: o.cluster.weights,
            kernel_floor: o.cluster.kernel_floor,
            kernel_power: o.cluster.kernel_power,
            none_constant: o.cluster.none_constant,
            none_weight: o.graph.none_weight,
            min_len_frames: o.graph.default_min_len_frames,
            evidence_prior: o.graph.timing.evidence_prior,
        }
    }

    /// `o` with this setting.
    pub fn apply(&self, o: &PreprocessOptions) -> PreprocessOptions {
        let mut o = o.clone();
        o.cluster.similarity = self.similarity;
        o.cluster.weights = self.weights;
        o.cluster.kernel_floor = self.kernel_floor;
        o.cluster.kernel_power = self.kernel_power;
        o.cluster.none_constant = self.none_constant;
        o.graph.none_weight = self.none_weight;
        o.graph.default_min_len_frames = self.min_len_frames;
        o.graph.timing.evidence_prior = self.evidence_prior;
        o
    }

    /// A short label: `symmetric uniform floor 0.80^1 none=scored W 1.00 min 12 ev 50`.
    pub fn label(&self) -> String {
        format!(
            "{} {} floor {:.2}^{} none={} W {:.2} min {} ev {}",
            match self.similarity {
                Similarity::Symmetric => "symmetric",
                Similarity::OneWay => "one-way",
            },
            match self.weights {
                WeightSource::Uniform => "uniform",
                WeightSource::Map => "map",
            },
            self.kernel_floor,
            self.kernel_power,
            self.none_constant
                .map_or_else(|| "scored".to_owned(), |c| format!("{c}")),
            self.none_weight,
            self.min_len_frames,
            self.evidence_prior
        )
    }

    /// How many of the choices differ from `base`'s.
    pub fn changes(&self, base: &Candidate) -> usize {
        [
            self.similarity != base.similarity,
            self.weights != base.weights,
            self.kernel_floor != base.kernel_floor,
            self.kernel_power != base.kernel_power,
            self.none_constant != base.none_constant,
            self.none_weight != base.none_weight,
            self.min_len_frames != base.min_len_frames,
            self.evidence_prior != base.evidence_prior,
        ]
        .iter()
        .filter(|&&x| x)
        .count()
    }

    /// What the clustering depends on (the kernel, W_none and lengths act after it).
    fn cluster_key(&self) -> String {
        format!(
            "{}-{}-{}",
            match self.similarity {
                Similarity::Symmetric => "sym",
                Similarity::OneWay => "oneway",
            },
            match self.weights {
                WeightSource::Uniform => "uniform",
                WeightSource::Map => "map",
            },
            self.none_constant
                .map_or_else(|| "scored".to_owned(), |c| format!("const{c}"))
        )
    }
}

/// The values each tuned choice takes. The first stage crosses the first five lists; the
/// second crosses `none_weight`, `min_len_frames` and `evidence_prior` at the first
/// stage's best.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TuneGrid {
    pub similarity: Vec<Similarity>,
    pub weights: Vec<WeightSource>,
    pub kernel_floor: Vec<f64>,
    pub kernel_power: Vec<f64>,
    pub none_constant: Vec<Option<f64>>,
    pub none_weight: Vec<f64>,
    pub min_len_frames: Vec<u32>,
    pub evidence_prior: Vec<f64>,
}

impl Default for TuneGrid {
    fn default() -> Self {
        Self {
            similarity: vec![Similarity::Symmetric, Similarity::OneWay],
            weights: vec![WeightSource::Uniform, WeightSource::Map],
            kernel_floor: vec![0.55, 0.7, 0.8],
            kernel_power: vec![1.0, 2.0],
            none_constant: vec![None],
            none_weight: vec![0.7, 1.0, 1.4],
            min_len_frames: vec![12],
            evidence_prior: vec![10.0, 50.0, 250.0],
        }
    }
}

impl TuneGrid {
    /// A tiny grid for tests and smoke runs: the two similarity modes, then W_none 1 or 1.4.
    pub fn tiny() -> Self {
        Self {
            similarity: vec![Similarity::Symmetric, Similarity::OneWay],
            weights: vec![WeightSource::Uniform],
            kernel_floor: vec![0.8],
            kernel_power: vec![1.0],
            none_constant: vec![None],
            none_weight: vec![1.0, 1.4],
            min_len_frames: vec![12],
            evidence_prior: vec![50.0],
        }
    }

    fn first_stage(&self, base: &Candidate) -> Vec<Candidate> {
        let mut out = Vec::new();
        for &similarity in &self.similarity {
            for &weights in &self.weights {
                for &kernel_floor in &self.kernel_floor {
                    for &kernel_power in &self.kernel_power {
                        for &none_constant in &self.none_constant {
                            out.push(Candidate {
                                similarity,
                                weights,
                                kernel_floor,
                                kernel_power,
                                none_constant,
                                ..base.clone()
                            });
                        }
                    }
                }
            }
        }
        out
    }

    fn second_stage(&self, best: &Candidate, done: &[Candidate]) -> Vec<Candidate> {
        let mut out = Vec::new();
        for &none_weight in &self.none_weight {
            for &min_len_frames in &self.min_len_frames {
                for &evidence_prior in &self.evidence_prior {
                    let c = Candidate {
                        none_weight,
                        min_len_frames,
                        evidence_prior,
                        ..best.clone()
                    };
                    if !done.contains(&c) && !out.contains(&c) {
                        out.push(c);
                    }
                }
            }
        }
        out
    }
}

/// What `tune` is asked to do.
#[derive(Debug, Clone, PartialEq)]
pub struct TuneOptions {
    /// Every parameter not tuned, and the base values of those tuned.
    pub base: PreprocessOptions,
    pub grid: TuneGrid,
    /// Folds of a single input (blocks of whole tracks by start time).
    pub folds: usize,
    /// Seed of the fits.
    pub seed: u64,
    /// Stop starting candidates after this many seconds (the result then depends on the
    /// machine's speed; without it, it does not).
    pub budget_s: Option<f64>,
}

impl Default for TuneOptions {
    fn default() -> Self {
        Self {
            base: PreprocessOptions::default(),
            grid: TuneGrid::default(),
            folds: 4,
            seed: 1,
            budget_s: None,
        }
    }
}

/// The weights of the objective: each figure divided by the value it should stay under.
pub const TV_SCALE: f64 = 0.08;
/// Context TV (`crate::context`): the matrix's rows reach 0.03-0.08.
pub const CONTEXT_SCALE: f64 = 0.05;
pub const LENGTH_SCALE: f64 = 0.15;
pub const THIN_AIR_SCALE: f64 = 0.01;
/// ln 1.25: an instance ratio of 1.25 (or 0.8) costs 1.
pub const RATIO_SCALE: f64 = 0.223_143_551_314_209_7;

/// The objective, lower is better: TV / 0.08 + context TV / 0.05 + mean length error /
/// 0.15 + thin-air / 0.01 + |ln instance ratio| / ln 1.25. Each term is about 1 at the
/// target the project holds itself to, so no figure can be traded away for free.
pub fn objective(s: &Summary) -> f64 {
    s.tv_distance / TV_SCALE
        + s.context.tv / CONTEXT_SCALE
        + s.mean_length_error / LENGTH_SCALE
        + s.thin_air_excess / THIN_AIR_SCALE
        + s.instance_ratio.max(1e-3).ln().abs() / RATIO_SCALE
}

/// One candidate's result on one fold.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct FoldScore {
    pub summary: Summary,
    pub objective: f64,
    /// The held-out truth and fit, measured (pooled over folds into the score).
    #[serde(skip)]
    measured: Option<(Measured, Measured)>,
}

/// One candidate's results.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Scored {
    pub candidate: Candidate,
    /// 1 or 2.
    pub stage: u8,
    /// Per fold; `None` where the budget ran out first.
    pub folds: Vec<Option<FoldScore>>,
    /// Every fold's held-out fit pooled and measured against every fold's truth pooled
    /// (`None` unless every fold ran): the candidate's score.
    pub pooled: Option<FoldScore>,
}

impl Scored {
    fn new(candidate: Candidate, stage: u8, folds: Vec<Option<FoldScore>>) -> Self {
        let parts: Option<Vec<&(Measured, Measured)>> = folds
            .iter()
            .map(|f| f.as_ref().and_then(|x| x.measured.as_ref()))
            .collect();
        let pooled = parts.filter(|p| !p.is_empty()).map(|p| {
            let truth = Measured::pooled("truth", &p.iter().map(|x| &x.0).collect::<Vec<_>>());
            let fit = Measured::pooled("fit", &p.iter().map(|x| &x.1).collect::<Vec<_>>());
            let names = actions(&[&truth, &fit]);
            let s = summary(&truth, &fit, &names);
            FoldScore {
                objective: objective(&s),
                summary: s,
                measured: None,
            }
        });
        Self {
            candidate,
            stage,
            folds,
            pooled,
        }
    }

    /// The score: the pooled objective (`None` unless every fold ran).
    pub fn score(&self) -> Option<f64> {
        self.pooled.as_ref().map(|p| p.objective)
    }

    /// Half the range of the fold objectives (how much the folds disagree).
    pub fn spread(&self) -> Option<f64> {
        let v: Vec<f64> = self.folds.iter().flatten().map(|x| x.objective).collect();
        if v.len() < self.folds.len() || v.is_empty() {
            return None;
        }
        let lo = v.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        Some(0.5 * (hi - lo))
    }

    /// One figure of the pooled summary (NaN when not every fold ran).
    pub fn pooled_of(&self, f: impl Fn(&Summary) -> f64) -> f64 {
        self.pooled.as_ref().map_or(f64::NAN, |p| f(&p.summary))
    }
}

/// A fold: the training scenes and the held-out truth.
#[derive(Debug, Clone)]
pub struct Fold {
    /// How the fold was made, e.g. `hold out zara02.csv` or `tracks 1-120 of 240`.
    pub label: String,
    pub train: Vec<PathBuf>,
    pub test: Scene,
    pub test_targets: Option<Targets>,
}

/// What `tune` found.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct TuneReport {
    pub folds: Vec<String>,
    pub scored: Vec<Scored>,
    /// Index into `scored` of the chosen candidate.
    pub chosen: usize,
    /// Index into `scored` of the lowest score (the chosen one unless it was
    /// not better than the base setting by more than the noise).
    pub best: usize,
    /// The base options with the chosen candidate.
    pub options: PreprocessOptions,
    pub seconds: f64,
    /// Candidates the budget left out.
    pub skipped: usize,
    pub threads: usize,
    /// True when this report was read from `tune.json` (inputs and options unchanged).
    #[serde(default)]
    pub cached: bool,
}

/// `DIR/tune.json`: a finished tune, keyed by its inputs' digests and its options.
#[derive(Debug, Serialize, Deserialize)]
struct Cached {
    key: String,
    report: TuneReport,
}

/// What a tune's result depends on: every input's digest and every option.
fn cache_key(inputs: &[PathBuf], o: &TuneOptions) -> Result<String> {
    let mut parts = Vec::new();
    for i in inputs {
        parts.push(format!(
            "{}={:016x}",
            crate::inputs::file_name(i),
            crate::stage::input_digest(i)?
        ));
    }
    let opts = serde_json::json!({
        "base": o.base,
        "grid": o.grid,
        "folds": o.folds,
        "seed": o.seed,
        "version": env!("CARGO_PKG_VERSION"),
    });
    parts.push(opts.to_string());
    Ok(parts.join(";"))
}

/// Makes the folds of `inputs` under `dir/folds` (one input: blocks of whole tracks by
/// start time, written as CSV with their targets; several: leave one input out).
pub fn folds(
    inputs: &[PathBuf],
    o: &TuneOptions,
    dir: &Path,
    obs: &dyn Observer,
) -> Result<Vec<Fold>> {
    let read = ImportParams {
        fps: o.base.extract.csv_fps,
        pixels: o.base.pixels.clone(),
        ..ImportParams::default()
    };
    if inputs.len() >= 2 {
        return inputs
            .iter()
            .enumerate()
            .map(|(k, held)| {
                let test = load_scene(held, &read, None)?.scene;
                let test_targets = load_targets(held, &test)?;
                Ok(Fold {
                    label: format!("hold out {}", crate::inputs::file_name(held)),
                    train: inputs
                        .iter()
                        .enumerate()
                        .filter(|&(i, _)| i != k)
                        .map(|(_, p)| p.clone())
                        .collect(),
                    test,
                    test_targets,
                })
            })
            .collect();
    }
    let Some(input) = inputs.first() else {
        return Err(Error::param("inputs", "at least one training input", 0));
    };
    let k = o.folds.max(2);
    let scene = load_scene(input, &read, None)?.scene;
    let targets = load_targets(input, &scene)?;
    if scene.people.len() < 2 * k {
        return Err(Error::input(
            input,
            format!(
                "{} tracks are too few for {k} folds of whole tracks",
                scene.people.len()
            ),
        ));
    }
    // Tracks by start time; block b holds tracks [b·n/k, (b+1)·n/k).
    let mut order: Vec<usize> = (0..scene.people.len()).collect();
    order.sort_by_key(|&i| (scene.people[i].start_frame, i));
    let n = order.len();
    let mut block = vec![0usize; n];
    for (r, &i) in order.iter().enumerate() {
        block[i] = r * k / n;
    }
    let part = |b: usize, want: bool| -> (Scene, Option<Targets>) {
        let keep: Vec<usize> = (0..n).filter(|&i| (block[i] == b) == want).collect();
        let mut s = scene.clone();
        s.people = keep.iter().map(|&i| scene.people[i].clone()).collect();
        let ids: std::collections::BTreeSet<&str> =
            s.people.iter().map(|t| t.id.as_str()).collect();
        s.groups = scene
            .groups
            .iter()
            .map(|g| {
                g.iter()
                    .filter(|m| ids.contains(m.as_str()))
                    .cloned()
                    .collect::<Vec<_>>()
            })
            .filter(|g| g.len() >= 2)
            .collect();
        let t = targets
            .as_ref()
            .map(|t| keep.iter().map(|&i| t[i].clone()).collect());
        (s, t)
    };
    (0..k)
        .map(|b| {
            let fd = dir.join("folds").join(format!("fold-{}", b + 1));
            crate::create_dir(&fd)?;
            let (train, train_t) = part(b, false);
            let (test, test_targets) = part(b, true);
            let train_csv = fd.join("train.csv");
            // Rewrite only when the content changed, so the stages downstream stay fresh.
            let text = crowdfit_traj::write_csv_string(&train, train_t.as_deref())?;
            if std::fs::read(&train_csv).ok().as_deref() != Some(text.as_bytes()) {
                crowdfit_artifact::write_atomic(&train_csv, text.as_bytes())?;
            } else {
                obs.note(&format!("tune: {} is up to date", train_csv.display()));
            }
            write_csv(&fd.join("test.csv"), &test, test_targets.as_deref())?;
            let lo = b * n / k + 1;
            let hi = (b + 1) * n / k;
            Ok(Fold {
                label: format!("tracks {lo}-{hi} of {n} by start time"),
                train: vec![train_csv],
                test,
                test_targets,
            })
        })
        .collect()
}

/// The stage artifacts of one fold.
struct FoldData {
    examples: Artifact<ExamplesBody>,
    maps: Artifact<MapsBody>,
    /// Clusterings by [`Candidate::cluster_key`].
    clusters: Vec<(String, Arc<ClustersBody>)>,
}

/// Tunes on `inputs` into `dir` (fold artifacts under `dir/folds`); returns the report.
/// Writes nothing else: [`write_tables`] writes `tune.md` and `tune.csv` (and the lab draws
/// the chart).
pub fn tune(
    inputs: &[PathBuf],
    o: &TuneOptions,
    dir: &Path,
    force: bool,
    obs: &dyn Observer,
) -> Result<TuneReport> {
    let start = Instant::now();
    crate::create_dir(dir)?;
    let _lock = crate::lock::DirLock::acquire(dir)?;
    let key = cache_key(inputs, o)?;
    let cache = dir.join("tune.json");
    if !force
        && let Ok(text) = std::fs::read_to_string(&cache)
        && let Ok(c) = serde_json::from_str::<Cached>(&text)
        && c.key == key
    {
        obs.note(&format!("tune: {} is up to date", cache.display()));
        return Ok(TuneReport {
            cached: true,
            ..c.report
        });
    }
    let folds = folds(inputs, o, dir, obs)?;
    let base = Candidate::of(&o.base);
    let first = o.grid.first_stage(&base);
    // Every clustering the first stage needs (the second reuses the winner's).
    let mut keys: Vec<(String, Candidate)> = Vec::new();
    for c in &first {
        if !keys.iter().any(|(k, _)| *k == c.cluster_key()) {
            keys.push((c.cluster_key(), c.clone()));
        }
    }
    obs.begin("tune: fold artifacts");
    let mut data: Vec<FoldData> = Vec::new();
    for (fi, f) in folds.iter().enumerate() {
        let fd = dir.join("folds").join(format!("fold-{}", fi + 1));
        let ex = fd.join("examples.bin");
        let maps = fd.join("maps.bin");
        obs.message(&format!("fold {}: extract and maps", fi + 1));
        extract_stage(&f.train, &o.base.extract, &ex, force, &Quiet)?;
        maps_stage(&ex, &o.base.maps, &maps, force, &Quiet)?;
        let paths: Vec<(String, PathBuf, crate::params::ClusterOptions)> = keys
            .iter()
            .map(|(k, c)| {
                (
                    k.clone(),
                    fd.join(format!("clusters-{k}.bin")),
                    c.apply(&o.base).cluster,
                )
            })
            .collect();
        obs.message(&format!("fold {}: {} clusterings", fi + 1, paths.len()));
        paths
            .par_iter()
            .map(|(_, p, co)| cluster_stage(&ex, &maps, co, p, force, &Quiet).map(|_| ()))
            .collect::<Result<Vec<()>>>()?;
        let mut clusters = Vec::new();
        for (k, p, _) in paths {
            let c: Artifact<ClustersBody> = crowdfit_artifact::read(&p)?;
            clusters.push((k, Arc::new(c.body)));
        }
        data.push(FoldData {
            examples: crowdfit_artifact::read(&ex)?,
            maps: crowdfit_artifact::read(&maps)?,
            clusters,
        });
    }
    obs.end();

    let total = (first.len() + o.grid.second_stage(&base, &first).len()) * folds.len();
    let done = AtomicU64::new(0);
    obs.begin("tune: candidates");
    obs.progress(0, total as u64);
    let over = || {
        o.budget_s
            .is_some_and(|b| start.elapsed().as_secs_f64() > b)
    };
    let run = |cands: &[Candidate], stage: u8| -> Result<Vec<Scored>> {
        let jobs: Vec<(usize, usize)> = (0..cands.len())
            .flat_map(|c| (0..folds.len()).map(move |f| (c, f)))
            .collect();
        let results: Vec<Result<Option<FoldScore>>> = jobs
            .par_iter()
            .map(|&(ci, fi)| {
                if over() {
                    return Ok(None);
                }
                let r = score(&cands[ci], &o.base, &data[fi], &folds[fi], o.seed).map(Some);
                let d = done.fetch_add(1, Ordering::Relaxed) + 1;
                obs.progress(d, total as u64);
                r
            })
            .collect();
        let mut per: Vec<Vec<Option<FoldScore>>> = vec![vec![None; folds.len()]; cands.len()];
        for (&(ci, fi), r) in jobs.iter().zip(results) {
            per[ci][fi] = r?;
        }
        Ok(cands
            .iter()
            .zip(per)
            .map(|(c, f)| Scored::new(c.clone(), stage, f))
            .collect())
    };
    let mut scored = run(&first, 1)?;
    let best_of = |s: &[Scored]| -> Option<usize> {
        // Lowest score; among equals the one that changes fewest base values, then the
        // earlier in grid order (an insensitive choice keeps its base value).
        s.iter()
            .enumerate()
            .filter_map(|(i, x)| x.score().map(|m| (i, m, x.candidate.changes(&base))))
            .min_by(|a, b| a.1.total_cmp(&b.1).then(a.2.cmp(&b.2)).then(a.0.cmp(&b.0)))
            .map(|(i, _, _)| i)
    };
    let Some(b1) = best_of(&scored) else {
        obs.end();
        return Err(Error::param(
            "--budget",
            "time for at least one candidate on every fold",
            o.budget_s
                .map_or_else(|| "no budget".to_owned(), |b| format!("a budget of {b} s")),
        ));
    };
    let second = o.grid.second_stage(&scored[b1].candidate, &first);
    // The second stage needs no clustering the first did not make.
    scored.extend(run(&second, 2)?);
    obs.end();
    let best = best_of(&scored).unwrap_or(b1);
    // The paired one-standard-error rule: leave the base setting only for a candidate
    // better by more than the noise of the difference over the folds.
    let base_i = scored.iter().position(|x| x.candidate == base);
    let chosen = match base_i {
        Some(bi)
            if significantly_better(&scored[best], &scored[bi])
                && better_on_every_fold(&scored[best], &scored[bi]) =>
        {
            best
        }
        Some(bi) if scored[bi].score().is_some() => bi,
        _ => best,
    };
    let skipped = scored.iter().filter(|s| s.score().is_none()).count();
    let report = TuneReport {
        folds: folds.iter().map(|f| f.label.clone()).collect(),
        options: scored[chosen].candidate.apply(&o.base),
        chosen,
        best,
        scored,
        seconds: start.elapsed().as_secs_f64(),
        skipped,
        threads: rayon::current_num_threads(),
        cached: false,
    };
    // A budgeted run that left candidates out is not a result to reuse.
    if skipped == 0 {
        let c = Cached {
            key,
            report: report.clone(),
        };
        let text = serde_json::to_string(&c).map_err(|e| Error::param("tune", "a report", e))?;
        crowdfit_artifact::write_atomic(&cache, text.as_bytes())?;
    }
    Ok(report)
}

/// Is `a`'s objective below `b`'s on every fold? Folds cut from one video by start time
/// do not see the shift to another video; a setting that loses on one of them is not
/// trusted to carry over (`docs/tuning.md`).
pub fn better_on_every_fold(a: &Scored, b: &Scored) -> bool {
    !a.folds.is_empty()
        && a.folds.iter().zip(&b.folds).all(|(x, y)| match (x, y) {
            (Some(x), Some(y)) => x.objective < y.objective,
            _ => false,
        })
}

/// Is `a` better than `b` by more than the noise: is the difference of their pooled
/// scores, plus one standard error of their paired per-fold differences, below zero?
pub fn significantly_better(a: &Scored, b: &Scored) -> bool {
    let (Some(sa), Some(sb)) = (a.score(), b.score()) else {
        return false;
    };
    let d: Option<Vec<f64>> = a
        .folds
        .iter()
        .zip(&b.folds)
        .map(|(x, y)| Some(x.as_ref()?.objective - y.as_ref()?.objective))
        .collect();
    let d = d.unwrap_or_default();
    let n = d.len() as f64;
    let se = if d.len() > 1 {
        let mean = d.iter().sum::<f64>() / n;
        (d.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt() / n.sqrt()
    } else {
        0.0
    };
    sa - sb + se < 0.0
}

/// One candidate on one fold: build the graph in memory, fit the held-out tracks, score.
fn score(
    c: &Candidate,
    base: &PreprocessOptions,
    d: &FoldData,
    f: &Fold,
    seed: u64,
) -> Result<FoldScore> {
    let o = c.apply(base);
    let key = c.cluster_key();
    let Some((_, clusters)) = d.clusters.iter().find(|(k, _)| *k == key) else {
        return Err(Error::param(
            "tune",
            "a clustering for every candidate",
            key,
        ));
    };
    let mut body = (**clusters).clone();
    let resolved = o.cluster.params(d.examples.body.params.samples())?;
    body.params.kernel = resolved.kernel;
    let graph = build_graph(
        &d.examples.body,
        d.maps.body.maps.clone(),
        body,
        o.graph.clone(),
    )?;
    let (fitted, targets) = fit_scene(
        Arc::new(graph),
        &f.test,
        FitterParams::default().with_seed(seed),
        &[],
        &Quiet,
    )?;
    let truth = Measured::of("truth", &f.test, f.test_targets.as_ref());
    let fit = Measured::of("fit", &fitted, Some(&targets));
    let names = actions(&[&truth, &fit]);
    let s = summary(&truth, &fit, &names);
    Ok(FoldScore {
        objective: objective(&s),
        summary: s,
        measured: Some((truth, fit)),
    })
}

impl TuneReport {
    /// The chosen candidate's results.
    pub fn chosen(&self) -> &Scored {
        &self.scored[self.chosen]
    }

    /// The candidate with the base options' setting, if the grid had it.
    pub fn base<'a>(&'a self, base: &Candidate) -> Option<&'a Scored> {
        self.scored.iter().find(|s| s.candidate == *base)
    }

    /// The chosen parameters as `name = value` lines.
    pub fn chosen_text(&self) -> String {
        let c = &self.chosen().candidate;
        let mut s = String::new();
        let _ = writeln!(s, "- similarity: {}", c.similarity.name());
        let _ = writeln!(s, "- stimulus weights: {}", c.weights.name());
        let _ = writeln!(s, "- kernel floor: {}", c.kernel_floor);
        let _ = writeln!(s, "- kernel power: {}", c.kernel_power);
        let _ = writeln!(
            s,
            "- none scored: {}",
            c.none_constant
                .map_or_else(|| "like every edge".to_owned(), |x| format!("constant {x}"))
        );
        let _ = writeln!(s, "- graph W_none: {}", c.none_weight);
        let _ = writeln!(s, "- minimal length: {} frames", c.min_len_frames);
        let _ = writeln!(s, "- evidence prior: {} frames", c.evidence_prior);
        s
    }

    /// The cross-validation table (markdown): every candidate, best first.
    pub fn table(&self) -> String {
        let mut s = String::new();
        let _ = write!(s, "| # | stage | candidate | objective | ± |");
        for k in 0..self.folds.len() {
            let _ = write!(s, " fold {} |", k + 1);
        }
        let _ = writeln!(s, " TV | length err | thin-air | instances |");
        let _ = writeln!(
            s,
            "|---:|---:|---|---:|---:|{}---:|---:|---:|---:|",
            "---:|".repeat(self.folds.len())
        );
        let mut order: Vec<usize> = (0..self.scored.len()).collect();
        order.sort_by(|&a, &b| {
            let ma = self.scored[a].score().unwrap_or(f64::INFINITY);
            let mb = self.scored[b].score().unwrap_or(f64::INFINITY);
            ma.total_cmp(&mb).then(a.cmp(&b))
        });
        let num = |x: Option<f64>| x.map_or_else(|| "—".to_owned(), |v| format!("{v:.2}"));
        for i in order {
            let x = &self.scored[i];
            let mark = if i == self.chosen {
                " **chosen**"
            } else if i == self.best {
                " (lowest score)"
            } else {
                ""
            };
            let _ = write!(
                s,
                "| {} | {} | {}{mark} | {} | {} |",
                i + 1,
                x.stage,
                x.candidate.label(),
                num(x.score()),
                num(x.spread())
            );
            for f in &x.folds {
                let _ = write!(s, " {} |", num(f.as_ref().map(|f| f.objective)));
            }
            let _ = writeln!(
                s,
                " {:.3} | {:.3} | {:.3} | {:.2} |",
                x.pooled_of(|m| m.tv_distance),
                x.pooled_of(|m| m.mean_length_error),
                x.pooled_of(|m| m.thin_air_rate),
                x.pooled_of(|m| m.instance_ratio)
            );
        }
        s
    }

    /// `tune.md`, linking the picture `chart` (a file name beside it) when one is drawn.
    pub fn to_markdown(&self, chart: Option<&str>) -> String {
        let mut s = String::new();
        let _ = writeln!(s, "# Tuning by cross-validation\n");
        let _ = writeln!(
            s,
            "{} candidates on {} folds in {:.1} s on {} threads{}.\n",
            self.scored.len(),
            self.folds.len(),
            self.seconds,
            self.threads,
            if self.skipped > 0 {
                format!("; the budget left {} candidates unfinished", self.skipped)
            } else {
                String::new()
            }
        );
        let _ = writeln!(s, "Folds:\n");
        for (k, f) in self.folds.iter().enumerate() {
            let _ = writeln!(s, "{}. {f}", k + 1);
        }
        let _ = writeln!(
            s,
            "\nObjective per fold (lower is better): TV / {TV_SCALE} + context TV / \
             {CONTEXT_SCALE} + mean length error / {LENGTH_SCALE} + thin-air / \
             {THIN_AIR_SCALE} + |ln instance ratio| / ln 1.25. A \
             candidate's score is that objective of its held-out fits pooled over all folds \
             against the pooled truth (the TV, length error, thin-air and instance columns \
             are the pooled figures); ± is half the range of the per-fold objectives. The \
             lowest score is chosen when it beats the base setting by more than one standard \
             error of their paired per-fold difference and on every fold; otherwise the base \
             setting stays. Stage 1 crosses similarity, weights, kernel floor and power and \
             the scoring of `none`; stage 2 crosses W_none, the minimal length and the \
             timing's evidence prior at stage 1's best.\n"
        );
        if self.best != self.chosen {
            let _ = writeln!(
                s,
                "The lowest score was #{} ({}), but it was not better than the base setting \
                 by more than one standard error of their paired per-fold difference and on \
                 every fold, so the base setting stays.\n",
                self.best + 1,
                self.scored[self.best].candidate.label()
            );
        }
        let _ = writeln!(s, "Chosen:\n\n{}", self.chosen_text());
        if let Some(chart) = chart {
            let _ = writeln!(s, "![score per candidate]({chart})\n");
        }
        s.push_str(&self.table());
        s
    }

    /// `tune.csv`: one row per candidate and fold, and one per candidate with fold
    /// `pooled` (its score).
    pub fn to_csv(&self) -> String {
        let mut s = String::from(
            "candidate,stage,similarity,weights,kernel_floor,kernel_power,none_constant,\
             none_weight,min_len_frames,evidence_prior,fold,objective,tv_distance,\
             context_tv,mean_length_error,thin_air_rate,instance_ratio,chosen\n",
        );
        for (i, x) in self.scored.iter().enumerate() {
            let c = &x.candidate;
            let rows = x
                .folds
                .iter()
                .enumerate()
                .map(|(k, f)| ((k + 1).to_string(), f.as_ref()))
                .chain(std::iter::once(("pooled".to_owned(), x.pooled.as_ref())));
            for (k, f) in rows {
                let Some(f) = f else { continue };
                let _ = writeln!(
                    s,
                    "{},{},{},{},{},{},{},{},{},{},{},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6},{}",
                    i + 1,
                    x.stage,
                    c.similarity.name(),
                    c.weights.name(),
                    c.kernel_floor,
                    c.kernel_power,
                    c.none_constant.map_or_else(String::new, |v| v.to_string()),
                    c.none_weight,
                    c.min_len_frames,
                    c.evidence_prior,
                    k,
                    f.objective,
                    f.summary.tv_distance,
                    f.summary.context.tv,
                    f.summary.mean_length_error,
                    f.summary.thin_air_rate,
                    f.summary.instance_ratio,
                    i == self.chosen
                );
            }
        }
        s
    }
}

/// Writes `tune.md` and `tune.csv` into `dir`; `tune.md` links `chart` (a picture the
/// caller draws beside them, as `crowdfit_lab::chart::write_tune_report` does).
pub fn write_tables(r: &TuneReport, dir: &Path, chart: Option<&str>) -> Result<Vec<PathBuf>> {
    let md = dir.join("tune.md");
    let csv = dir.join("tune.csv");
    crowdfit_artifact::write_atomic(&md, r.to_markdown(chart).as_bytes())?;
    crowdfit_artifact::write_atomic(&csv, r.to_csv().as_bytes())?;
    Ok(vec![md, csv])
}
