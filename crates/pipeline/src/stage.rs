//! Make-style stages: an output is recomputed only when its provenance (parameters and
//! input digests) differs from what the stage would now record.

use std::path::Path;
use std::time::Instant;

use crowdfit_artifact::{Artifact, Body, Digest, Provenance};

use crate::{Observer, Result};

/// What running a stage did.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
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
    obs: &dyn Observer,
    compute: impl FnOnce() -> Result<T>,
) -> Result<Outcome> {
    let start = Instant::now();
    if !force && fresh::<T>(out, &prov).is_some() {
        obs.note(&format!("{name}: {} is up to date", out.display()));
        return Ok(Outcome { up_to_date: true });
    }
    obs.begin(name);
    let body = compute();
    let body = match body {
        Ok(b) => b,
        Err(e) => {
            obs.end();
            return Err(e);
        }
    };
    obs.message(&format!("writing {}", out.display()));
    if let Some(dir) = out.parent().filter(|d| !d.as_os_str().is_empty()) {
        crate::create_dir(dir)?;
    }
    let artifact = Artifact {
        provenance: prov,
        body,
    };
    let written = crowdfit_artifact::write(out, &artifact);
    obs.end();
    written?;
    obs.note(&format!(
        "{name}: wrote {} in {:.2} s",
        out.display(),
        start.elapsed().as_secs_f64()
    ));
    Ok(Outcome { up_to_date: false })
}

/// Digest of an input: the payload checksum of an artifact, else the file's bytes.
pub fn input_digest(path: &Path) -> Result<Digest> {
    match crowdfit_artifact::read_header(path) {
        Ok(h) if h.kind_name().is_some() => Ok(h.checksum),
        _ => Ok(crowdfit_artifact::digest_file(path)?),
    }
}
