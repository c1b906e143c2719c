//! `crowdfit eval`: the Table 1 comparison of fitted files against the truth.

use std::path::PathBuf;

use anyhow::{Result, bail};
use crowdfit_lab::matrix::{self, MatrixOptions};
use crowdfit_pipeline::eval::{Measured, ReportFormat, report};
use crowdfit_pipeline::inputs::{load_scene, load_targets};
use crowdfit_pipeline::params::{ImportParams, PreprocessOptions};

use crate::flags::TuneFlags;
use crate::progress::Progress;

crate::flags::library_values!(
    /// Report formats: the pipeline's [`ReportFormat`].
    FormatArg(ReportFormat)
);

/// Compare fitted actions with the true ones (the paper's Table 1).
///
/// Per action: share of action instances (%) and mean length (frames) in the truth and in
/// each fitted file; then the total-variation distance between the frequency
/// distributions, the mean relative error of mean lengths (actions with at least 5 true
/// instances; each action's own error follows), the thin-air rate and the ratio of fitted
/// to true action instances.
///
/// Thin air: the share of directed frames (talk, point, look left/right) whose target is
/// not on the named side within reach — the person or POI the `target` column names, or
/// anyone when it names none — judged with the centred heading of the recorded path, so
/// independently of the fitter's heading rule and validity maps.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The annotated truth.
    #[arg(long, required_unless_present = "matrix")]
    pub truth: Option<PathBuf>,
    /// Fitted files (one column group each), e.g. one per method.
    #[arg(long, required_unless_present = "matrix", num_args = 1..)]
    pub fitted: Vec<PathBuf>,
    /// The people's groups (one group per line, ids separated by spaces), for the truth
    /// and every fitted file: whom the talk is toward is judged by them. Default: the
    /// truth's own (a CSV's `group` column), for the fitted files too.
    #[arg(long, value_name = "FILE")]
    pub groups: Option<PathBuf>,
    /// Column labels for the fitted files [default: their file stems].
    #[arg(long, value_delimiter = ',')]
    pub labels: Vec<String>,
    /// Report format.
    #[arg(long, value_enum, default_value_t = FormatArg(ReportFormat::Md))]
    pub format: FormatArg,
    /// Instead of comparing files, run the fidelity matrix into this folder: train → test
    /// pairs from independent sources (store-front and plaza scenes, real UCY and ETH
    /// videos tagged by two rule annotators), each fitted with the default graph, the
    /// tuned graph, the paper's timing, the prior baseline, the random baselines, the
    /// same timing model decided on a clock, and on events with the exact query instead
    /// of the evidence table, with every fitter seed; writes matrix.md (means ± standard
    /// deviations, the context table, the targets each row misses), matrix.csv (a line
    /// per seed) and plots (docs/results.md).
    #[arg(long, value_name = "DIR", conflicts_with_all = ["truth", "fitted"])]
    pub matrix: Option<PathBuf>,
    /// Matrix: the real data folder (rows without their data are skipped with a note).
    #[arg(long, default_value = "../shared/data")]
    pub data: PathBuf,
    /// Matrix: length of the generated scenes, seconds.
    #[arg(long, default_value_t = MatrixOptions::default().seconds)]
    pub seconds: f64,
    /// Matrix: only the rows whose name contains one of these words (comma separated).
    #[arg(long, value_delimiter = ',')]
    pub rows: Vec<String>,
    /// Matrix: the fitter seeds every column is fitted with (comma separated); the
    /// tables give means and standard deviations over them.
    #[arg(long, value_delimiter = ',', default_values_t = MatrixOptions::default().fit_seeds)]
    pub fit_seeds: Vec<u64>,
    #[command(flatten)]
    pub tuning: TuneFlags,
}

pub fn run(a: Args) -> Result<()> {
    if let Some(dir) = &a.matrix {
        let o = MatrixOptions {
            data: a.data.clone(),
            seconds: a.seconds,
            only: a.rows.clone(),
            fit_seeds: a.fit_seeds.clone(),
            tune: a.tuning.options(PreprocessOptions::default())?,
            ..MatrixOptions::default()
        };
        let r = matrix::run(&o, dir, &Progress::default())?;
        let files = matrix::write_matrix(&r, dir)?;
        print!("{}", r.to_markdown());
        crate::say!(
            "matrix: {} rows in {:.1} s; wrote {}",
            r.rows.len(),
            r.seconds,
            files
                .iter()
                .map(|p| p.display().to_string())
                .collect::<Vec<_>>()
                .join(", ")
        );
        return Ok(());
    }
    let Some(truth) = &a.truth else {
        bail!("--truth is required (or --matrix DIR)");
    };
    if !a.labels.is_empty() && a.labels.len() != a.fitted.len() {
        bail!(
            "--labels has {} names for {} fitted files",
            a.labels.len(),
            a.fitted.len()
        );
    }
    let label = |p: &PathBuf| {
        p.file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default()
    };
    let p = ImportParams::default();
    let (truth_m, truth_ids, truth_groups) =
        measure("truth", truth, &p, Groups::File(a.groups.as_deref()))?;
    let mut fitted = Vec::new();
    for (i, f) in a.fitted.iter().enumerate() {
        let name = a.labels.get(i).cloned().unwrap_or_else(|| label(f));
        let (m, ids, _) = measure(&name, f, &p, Groups::Of(&truth_groups))?;
        let shared = ids.intersection(&truth_ids).count();
        if shared * 2 < truth_ids.len().max(ids.len()) {
            eprintln!(
                "warning: {} shares {} with the truth {} ({} there, {} here); the scores compare different tracks",
                f.display(),
                crowdfit_pipeline::count(shared, "person id", "person ids"),
                truth.display(),
                truth_ids.len(),
                ids.len()
            );
        }
        fitted.push(m);
    }
    let truth = truth_m;
    let format = a.format.0;
    print!("{}", report(&truth, &fitted, format)?);
    Ok(())
}

/// Measures one file, with its `target` column when it has one; and its people's ids.
fn measure(
    label: &str,
    path: &std::path::Path,
    p: &ImportParams,
    groups: Groups<'_>,
) -> Result<(
    Measured,
    std::collections::BTreeSet<String>,
    Vec<Vec<String>>,
)> {
    let mut scene = load_scene(path, p, None)?.scene;
    match groups {
        Groups::File(Some(g)) => {
            crowdfit_pipeline::inputs::attach_group_file(&mut scene, g)?;
        }
        Groups::File(None) => {}
        Groups::Of(g) => scene.groups = g.to_vec(),
    }
    let targets = load_targets(path, &scene)?;
    let ids = scene.people.iter().map(|t| t.id.clone()).collect();
    Ok((
        Measured::of(label, &scene, targets.as_ref()),
        ids,
        scene.groups.clone(),
    ))
}

/// Whose groups a file is judged by: a group file's (or its own), or the truth's.
enum Groups<'a> {
    File(Option<&'a std::path::Path>),
    Of(&'a [Vec<String>]),
}
