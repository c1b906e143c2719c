//! Make-style stages: an output is recomputed only when its provenance (parameters and
//! input digests) differs from what the stage would now record.

use std::path::Path;
use std::time::{Duration, Instant};

use anyhow::{Context, Result};
use crowdfit_artifact::{Artifact, Body, Digest, Provenance};
use indicatif::{ProgressBar, ProgressStyle};

/// What running a stage did.
#[derive(Debug, Clone, Copy)]
pub struct Outcome {
    /// True when the existing output was up to date and nothing was computed.
    pub up_to_date: bool,
}

/// Is `out` an artifact of kind `T` with exactly this provenance? Returns its digest.
pub fn fresh<T: Body>(out: &Path, prov: &Provenance) -> Option<Digest> {
    match crowdfit_artifact::read_provenance::<T>(out) {
        Ok((header, p)) if p == *prov => Some(header.checksum),
        _ => None,
    }
}

/// Runs a stage: skips when `out` is fresh (unless `force`), else computes and writes it.
pub fn run<T: Body>(
    name: &str,
    out: &Path,
    prov: Provenance,
    force: bool,
    compute: impl FnOnce(&ProgressBar) -> Result<T>,
) -> Result<Outcome> {
    let start = Instant::now();
    if !force && fresh::<T>(out, &prov).is_some() {
        eprintln!("{name}: {} is up to date", out.display());
        return Ok(Outcome { up_to_date: true });
    }
    let bar = spinner(name);
    let body = compute(&bar)?;
    bar.set_message(format!("writing {}", out.display()));
    if let Some(dir) = out.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    }
    let artifact = Artifact {
        provenance: prov,
        body,
    };
    crowdfit_artifact::write(out, &artifact)
        .with_context(|| format!("writing {}", out.display()))?;
    bar.finish_and_clear();
    eprintln!(
        "{name}: wrote {} in {:.2} s",
        out.display(),
        start.elapsed().as_secs_f64()
    );
    Ok(Outcome { up_to_date: false })
}

/// A spinner on stderr (drawn only when stderr is a terminal).
pub fn spinner(name: &str) -> ProgressBar {
    let bar = ProgressBar::new_spinner();
    bar.set_style(
        ProgressStyle::with_template("{spinner} {prefix}: {msg} [{elapsed}]")
            .unwrap_or_else(|_| ProgressStyle::default_spinner()),
    );
    bar.set_prefix(name.to_owned());
    bar.set_message("working");
    bar.enable_steady_tick(Duration::from_millis(120));
    bar
}

/// Digest of an input: the payload checksum of an artifact, else the file's bytes.
pub fn input_digest(path: &Path) -> Result<Digest> {
    let is_artifact = crowdfit_artifact::read_header(path)
        .ok()
        .and_then(|h| h.kind_name())
        .is_some();
    Ok(if is_artifact {
        crowdfit_artifact::read_header(path)?.checksum
    } else {
        crowdfit_artifact::digest_file(path)?
    })
}

/// Provenance with a set of described parameters.
pub fn provenance(stage: &str, params: &[(&'static str, String)]) -> Provenance {
    params
        .iter()
        .fold(Provenance::new(stage), |p, (k, v)| p.param(k, v))
}
