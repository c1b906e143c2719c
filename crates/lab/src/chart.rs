//! The tuning report with its chart: the pipeline's tables (`tune.md`, `tune.csv`) and
//! `tune.png` / `tune.svg` beside them, linked from `tune.md`.

use std::path::{Path, PathBuf};

use crowdfit_pipeline::Result;
use crowdfit_pipeline::tune::{TuneReport, write_tables};

use crate::plot::grouped_bars;

/// Writes `tune.md`, `tune.csv` and `tune.png` / `tune.svg` into `dir`.
pub fn write_tune_report(r: &TuneReport, dir: &Path) -> Result<Vec<PathBuf>> {
    let mut files = write_tables(r, dir, Some("tune.png"))?;
    let png = dir.join("tune.png");
    let names: Vec<String> = (1..=r.scored.len()).map(|i| format!("{i}")).collect();
    let series = vec![(
        "score (pooled over folds)".to_owned(),
        r.scored
            .iter()
            .map(|x| x.score().unwrap_or(0.0))
            .collect::<Vec<_>>(),
    )];
    grouped_bars(
        &png,
        &format!(
            "Cross-validation score per candidate (lower is better; #{} chosen)",
            r.chosen + 1
        ),
        "objective",
        &names,
        &series,
    )?;
    files.push(png);
    Ok(files)
}
