//! Loading scenes from any supported input.

use std::path::Path;

use crowdfit_artifact::{Artifact, Digest, Provenance};
use crowdfit_traj::{
    CsvOptions, EthOptions, ImportReport, Scene, SceneBody, VspOptions, attach_groups, read_csv,
    read_eth, read_groups, read_vsp,
};
use serde::{Deserialize, Serialize};

use crate::params::{ImportParams, provenance_of};
use crate::{Error, Result};

/// Input formats.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Format {
    /// crowdfit's annotated CSV (`frame,id,kind,x,y,action`)
    Csv,
    /// UCY "Crowds by Example" spline file
    Vsp,
    /// ETH/EWAP obsmat.txt
    Eth,
    /// a crowdfit scene artifact (`.bin`)
    Scene,
}

impl Format {
    /// The format a file name suggests.
    pub fn guess(path: &Path) -> Option<Self> {
        let name = path.file_name()?.to_string_lossy().to_ascii_lowercase();
        let ext = path
            .extension()
            .map(|e| e.to_string_lossy().to_ascii_lowercase());
        match ext.as_deref() {
            Some("csv") => Some(Self::Csv),
            Some("vsp") => Some(Self::Vsp),
            Some("bin") => Some(Self::Scene),
            _ if name.starts_with("obsmat") => Some(Self::Eth),
            _ => None,
        }
    }

    /// The format's name as the command line spells it.
    pub fn name(self) -> &'static str {
        match self {
            Self::Csv => "csv",
            Self::Vsp => "vsp",
            Self::Eth => "eth",
            Self::Scene => "scene",
        }
    }
}

/// A scene read from a file, with where it came from.
#[derive(Debug)]
pub struct LoadedScene {
    pub scene: Scene,
    pub report: ImportReport,
    /// Digest of the input file (of its payload for artifacts).
    pub digest: Digest,
    pub format: Format,
}

/// The format of `path`: the one given, else the one its name suggests.
pub fn resolve_format(path: &Path, p: &ImportParams) -> Result<Format> {
    p.format.or_else(|| Format::guess(path)).ok_or_else(|| {
        Error::input(
            path,
            "cannot tell the format from the name; pass --format csv|vsp|eth|scene",
        )
    })
}

/// The `target` column of a CSV file, aligned with `scene` (read from that file); `None`
/// for other formats or a CSV without the column.
pub fn load_targets(path: &Path, scene: &Scene) -> Result<Option<crate::fit::Targets>> {
    if resolve_format(path, &ImportParams::default())? != Format::Csv {
        return Ok(None);
    }
    let text = std::fs::read_to_string(path).map_err(|e| Error::io("reading", path, e))?;
    Ok(crowdfit_traj::read_targets_str(path, &text, scene)?)
}

/// Reads a scene from CSV, vsp, obsmat or a scene artifact, and attaches `groups` (a
/// group file) when given.
pub fn load_scene(path: &Path, p: &ImportParams, groups: Option<&Path>) -> Result<LoadedScene> {
    let format = resolve_format(path, p)?;
    let (mut scene, mut report, digest) = match format {
        Format::Scene => {
            let a: Artifact<SceneBody> = crowdfit_artifact::read(path)?;
            let d = crowdfit_artifact::read_header(path)?.checksum;
            (a.body.scene, a.body.report, d)
        }
        _ => {
            let digest = crowdfit_artifact::digest_file(path)?;
            let (s, r) = match format {
                Format::Csv => read_csv(
                    path,
                    CsvOptions {
                        fps: p.fps,
                        max_gap_frames: p.max_gap_frames,
                    },
                )?,
                Format::Vsp => read_vsp(
                    path,
                    VspOptions {
                        fps: p.fps,
                        px_to_m: p.px_to_m,
                    },
                )?,
                _ => read_eth(
                    path,
                    EthOptions {
                        fps: p.fps,
                        max_gap_s: p.max_gap_frames as f64 / p.fps,
                        ..EthOptions::default()
                    },
                )?,
            };
            (s, r, digest)
        }
    };
    if let Some(g) = groups {
        attach_groups(&mut scene, &read_groups(g)?, &mut report);
    }
    Ok(LoadedScene {
        scene,
        report,
        digest,
        format,
    })
}

/// Reads just the scene of `path` at `fps` (format from the name).
pub fn scene_at(path: &Path, fps: f64) -> Result<Scene> {
    let p = ImportParams {
        fps,
        ..ImportParams::default()
    };
    Ok(load_scene(path, &p, None)?.scene)
}

/// The last component of `path` as text (empty when it has none).
pub(crate) fn file_name(path: &Path) -> String {
    path.file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default()
}

/// The provenance of a scene artifact made from `path` (of digest `digest`) with `p`, the
/// format resolved, and `groups` when given.
pub fn import_provenance(
    path: &Path,
    p: &ImportParams,
    format: Format,
    digest: Digest,
    groups: Option<&Path>,
) -> Result<Provenance> {
    let name = file_name(path);
    let resolved = ImportParams {
        format: Some(format),
        ..p.clone()
    };
    let mut prov = provenance_of("import", &resolved)?.input(&name, digest);
    if let Some(g) = groups {
        prov = prov.input("groups", crowdfit_artifact::digest_file(g)?);
    }
    Ok(prov)
}

/// Imports `input` into `out`: a scene artifact (`.bin`, with provenance and import
/// report) or annotated CSV (`.csv`).
pub fn import(
    input: &Path,
    p: &ImportParams,
    groups: Option<&Path>,
    out: &Path,
) -> Result<LoadedScene> {
    let loaded = load_scene(input, p, groups)?;
    let ext = out
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase());
    match ext.as_deref() {
        Some("csv") => crowdfit_traj::write_csv(out, &loaded.scene, None)?,
        Some("bin") => {
            let provenance = import_provenance(input, p, loaded.format, loaded.digest, groups)?;
            let artifact = Artifact {
                provenance,
                body: SceneBody {
                    scene: loaded.scene.clone(),
                    report: loaded.report.clone(),
                },
            };
            crowdfit_artifact::write(out, &artifact)?;
        }
        _ => {
            return Err(Error::input(
                out,
                "output must end in .bin (scene artifact) or .csv (annotated CSV)",
            ));
        }
    }
    Ok(loaded)
}
