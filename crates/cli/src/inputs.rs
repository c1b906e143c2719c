//! Loading scenes from any supported input, shared by the commands.

use std::path::Path;

use anyhow::{Context, Result, bail};
use crowdfit_artifact::{Artifact, Digest, Provenance};
use crowdfit_traj::{
    CsvOptions, EthOptions, ImportReport, PxToM, Scene, SceneBody, VspOptions, attach_groups,
    read_csv, read_eth, read_groups, read_vsp,
};

/// Input formats of `import`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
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
}

/// How a scene is read, as given on the command line.
#[derive(Debug, Clone)]
pub struct ReadOptions {
    pub format: Option<Format>,
    pub fps: f64,
    pub px_to_m: PxToM,
    pub max_gap_frames: i64,
    pub groups: Option<std::path::PathBuf>,
}

impl Default for ReadOptions {
    fn default() -> Self {
        Self {
            format: None,
            fps: 25.0,
            px_to_m: PxToM::TRAJNET,
            max_gap_frames: 25,
            groups: None,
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
pub fn resolve_format(path: &Path, opts: &ReadOptions) -> Result<Format> {
    match opts.format.or_else(|| Format::guess(path)) {
        Some(f) => Ok(f),
        None => bail!(
            "{}: cannot tell the format from the name; pass --format csv|vsp|eth|scene",
            path.display()
        ),
    }
}

/// Reads a scene from CSV, vsp, obsmat or a scene artifact.
pub fn load_scene(path: &Path, opts: &ReadOptions) -> Result<LoadedScene> {
    let format = resolve_format(path, opts)?;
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
                        fps: opts.fps,
                        max_gap_frames: opts.max_gap_frames,
                    },
                )?,
                Format::Vsp => read_vsp(
                    path,
                    VspOptions {
                        fps: opts.fps,
                        px_to_m: opts.px_to_m,
                    },
                )?,
                _ => read_eth(
                    path,
                    EthOptions {
                        fps: opts.fps,
                        max_gap_s: opts.max_gap_frames as f64 / opts.fps,
                        ..EthOptions::default()
                    },
                )?,
            };
            (s, r, digest)
        }
    };
    if let Some(gpath) = &opts.groups {
        let groups = read_groups(gpath)?;
        attach_groups(&mut scene, &groups, &mut report);
    }
    Ok(LoadedScene {
        scene,
        report,
        digest,
        format,
    })
}

/// The provenance of a scene artifact made from `path` with `opts`.
pub fn import_provenance(
    path: &Path,
    opts: &ReadOptions,
    format: Format,
    digest: Digest,
) -> Result<Provenance> {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let mut p = Provenance::new("import")
        .param("format", format!("{format:?}").to_lowercase())
        .param("fps", opts.fps)
        .param("px_to_m", format!("{:?}", opts.px_to_m))
        .param("max_gap_frames", opts.max_gap_frames)
        .input(&name, digest);
    if let Some(g) = &opts.groups {
        let d = crowdfit_artifact::digest_file(g)
            .with_context(|| format!("reading groups {}", g.display()))?;
        p = p.input("groups", d);
    }
    Ok(p)
}
