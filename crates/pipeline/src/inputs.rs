//! Loading scenes from any supported input.

use std::path::Path;

use crowdfit_artifact::{Artifact, Digest, Provenance};
use crowdfit_traj::{
    CsvOptions, EthOptions, ImportReport, Scene, SceneBody, VspOptions, attach_groups, read_csv,
    read_eth, read_eth_str, read_groups, read_vsp, read_vsp_str,
};

pub use crate::format::Format;
use crate::params::{ImportParams, PixelParams, provenance_of};
use crate::{Error, Result};

/// A scene read from a file, with where it came from.
#[derive(Debug)]
pub struct LoadedScene {
    pub scene: Scene,
    pub report: ImportReport,
    /// Digest of the input file (of its payload for artifacts).
    pub digest: Digest,
    pub format: Format,
    /// What else the import has to say, a line each (the pixel formats' dropped boxes,
    /// a speed that suggests a wrong homography).
    pub notes: Vec<String>,
}

/// The pixel formats' import parameters from their files, read once for `crowdfit
/// import`, `preprocess`, `fit` and Python's `read`.
#[derive(Debug, Clone, Default)]
pub struct PixelFiles<'a> {
    /// The image-to-ground homography (`H.txt`), read under `order`.
    pub homography: Option<&'a Path>,
    pub order: crowdfit_traj::PixelOrder,
    /// A KRTD camera model (instead of a homography).
    pub camera: Option<&'a Path>,
    /// A CVAT export's or a KPF file's action map.
    pub actions: Option<&'a Path>,
}

impl PixelFiles<'_> {
    /// Sets `p`'s pixel fields from the files: the homography's nine numbers, the camera's
    /// numbers and the action map's text (checked here, so that errors name its file and
    /// line).
    pub fn apply(&self, p: &mut PixelParams) -> Result<()> {
        if let (Some(h), Some(c)) = (self.homography, self.camera) {
            return Err(Error::input(
                c,
                format!(
                    "give a homography ({}) or a camera model, not both",
                    h.display()
                ),
            ));
        }
        p.pixel_order = self.order;
        p.homography = self
            .homography
            .map(|h| crowdfit_traj::read_homography(h, self.order).map(|h| h.values()))
            .transpose()?;
        p.camera = self.camera.map(crowdfit_traj::read_krtd).transpose()?;
        p.action_map = self
            .actions
            .map(|a| {
                let text = std::fs::read_to_string(a).map_err(|e| Error::io("reading", a, e))?;
                crowdfit_traj::ActionMap::parse(a, &text)?;
                Ok::<_, Error>(text)
            })
            .transpose()?;
        Ok(())
    }

    /// The files, named by their flags, for [`check_outputs`].
    pub fn named(&self) -> Vec<Named<'_>> {
        [
            ("--homography", self.homography),
            ("--camera", self.camera),
            ("--actions", self.actions),
        ]
        .into_iter()
        .filter_map(|(f, p)| Some((f, p?)))
        .collect()
    }
}

/// The walking speeds a homography that is right gives (median over people, m/s).
pub const PLAUSIBLE_SPEED_MPS: (f64, f64) = (0.3, 2.5);

/// Reads a pixel format (CVAT, MOTChallenge, KPF) onto the ground through `p.pixels`;
/// returns the scene, its report and the notes (dropped boxes, an implausible speed).
fn read_pixels(
    path: &Path,
    text: Option<&str>,
    format: Format,
    p: &ImportParams,
) -> Result<(Scene, ImportReport, Vec<String>)> {
    let px = &p.pixels;
    let ground: crowdfit_traj::Ground = match (&px.camera, px.homography) {
        (Some(c), _) => c.clone().into(),
        (None, Some(values)) => crowdfit_traj::Homography::new(values, px.pixel_order)
            .map_err(|m| Error::input(path, m))?
            .into(),
        (None, None) => {
            return Err(Error::input(
                path,
                format!(
                    "a {} is in image pixels: give the camera's image-to-ground homography \
                     (--homography H.txt) or its camera model (--camera FILE.krtd) to put \
                     it on the ground (`crowdfit import FILE --homography H.txt --fps FPS \
                     --out tracks.csv`, docs/own-video.md)",
                    format.description()
                ),
            ));
        }
    };
    if !(px.smooth_s >= 0.0 && px.smooth_s <= 60.0) {
        return Err(Error::param(
            "--smooth",
            "a window of 0 (no smoothing) to 60 seconds",
            px.smooth_s,
        ));
    }
    let o = crowdfit_traj::PixelOptions {
        source_fps: p.source_fps.unwrap_or(p.fps),
        fps: p.fps,
        max_gap_s: p.max_gap_frames as f64 / p.fps,
        smooth_s: px.smooth_s,
        join: px.join_fragments,
    };
    let map = px
        .action_map
        .as_deref()
        .map(|t| crowdfit_traj::ActionMap::parse(Path::new("<action map>"), t))
        .transpose()?;
    let text = || -> Result<String> {
        Ok(match text {
            Some(t) => t.to_owned(),
            None => crowdfit_traj::read_text(
                path,
                std::fs::File::open(path).map_err(|e| Error::io("reading", path, e))?,
            )?,
        })
    };
    let (scene, report, pixels) = match format {
        Format::Cvat => crowdfit_traj::read_cvat_str(path, &text()?, map.as_ref(), &ground, o)?,
        Format::Kpf => crowdfit_traj::read_kpf(path, map.as_ref(), &ground, o)?,
        _ => crowdfit_traj::read_mot_str(path, &text()?, &ground, o)?,
    };
    let mut notes = pixels.lines();
    if let Some(v) = median_speed(&scene)
        && !(PLAUSIBLE_SPEED_MPS.0..=PLAUSIBLE_SPEED_MPS.1).contains(&v)
    {
        notes.push(format!(
            "warning: people walk at a median {v:.2} m/s on the ground, outside the {}–{} m/s \
             people walk at: is the homography (and its pixel order) right, and --fps the \
             video's?",
            PLAUSIBLE_SPEED_MPS.0, PLAUSIBLE_SPEED_MPS.1
        ));
    }
    Ok((scene, report, notes))
}

/// The median over people of each one's mean speed, m/s (`None` without a moving track).
fn median_speed(scene: &Scene) -> Option<f64> {
    let mut v: Vec<f64> = scene
        .people
        .iter()
        .filter(|t| t.positions.len() > 1)
        .map(|t| {
            let d: f64 = t.positions.windows(2).map(|w| (w[1] - w[0]).length()).sum();
            d * scene.fps / (t.positions.len() - 1) as f64
        })
        .collect();
    if v.is_empty() {
        return None;
    }
    v.sort_by(f64::total_cmp);
    Some(v[v.len() / 2])
}

/// The CSV reader's options under `p` (files and stdin alike).
fn csv_options(p: &ImportParams) -> CsvOptions {
    CsvOptions {
        fps: p.fps,
        max_gap_frames: p.max_gap_frames,
    }
}

/// The ndjson reader's options under `p` (files and stdin alike).
fn trajnet_options(p: &ImportParams) -> crowdfit_traj::TrajnetOptions {
    crowdfit_traj::TrajnetOptions {
        fps: p.fps,
        source_fps: p.source_fps,
        max_gap_s: (p.max_gap_frames as f64 / p.fps).max(1.0),
    }
}

/// The format of `path`: the one given, else the one its name suggests, else (for a
/// `.txt` or a name that says nothing) the one its first bytes show (MOTChallenge, CVAT).
pub fn resolve_format(path: &Path, p: &ImportParams) -> Result<Format> {
    if let Some(f) = p.format.or_else(|| Format::guess(path)) {
        return Ok(f);
    }
    let head = sniff_head(path);
    head.as_deref().and_then(Format::sniff).ok_or_else(|| {
        Error::input(
            path,
            format!(
                "cannot tell the format from the name or the content; pass --format {}",
                Format::ALL.map(Format::name).join("|")
            ),
        )
    })
}

/// The first 4 KiB of a regular file, as text (`None` for a stream, which can be read
/// once, or a file that cannot be read).
fn sniff_head(path: &Path) -> Option<String> {
    use std::io::Read;
    if !std::fs::metadata(path).ok()?.is_file() {
        return None;
    }
    let mut buf = Vec::new();
    std::fs::File::open(path)
        .ok()?
        .take(4096)
        .read_to_end(&mut buf)
        .ok()?;
    Some(String::from_utf8_lossy(&buf).into_owned())
}

/// The `target` column of a CSV file, aligned with `scene` (read from that file); `None`
/// for other formats or a CSV without the column.
pub fn load_targets(path: &Path, scene: &Scene) -> Result<Option<crate::fit::Targets>> {
    if path == Path::new("-") || resolve_format(path, &ImportParams::default())? != Format::Csv {
        return Ok(None);
    }
    let text = std::fs::read_to_string(path).map_err(|e| Error::io("reading", path, e))?;
    Ok(crowdfit_traj::read_targets_str(path, &text, scene)?)
}

/// Reads a scene from CSV, vsp, obsmat or a scene artifact, and attaches `groups` (a
/// group file) when given.
pub fn load_scene(path: &Path, p: &ImportParams, groups: Option<&Path>) -> Result<LoadedScene> {
    if path == Path::new("-") {
        return load_stdin(p, groups);
    }
    let format = resolve_format(path, p)?;
    // A named pipe (`<(cat a.csv)`) or a device can be read once: digesting it first
    // emptied it, and a second open of a FIFO waits for ever.
    if std::fs::metadata(path).is_ok_and(|m| !m.is_file()) {
        let file = std::fs::File::open(path).map_err(|e| Error::io("reading", path, e))?;
        return load_stream(path, file, format, p, groups);
    }
    let mut notes = Vec::new();
    let (mut scene, mut report, digest) = match format {
        Format::Scene => {
            let a: Artifact<SceneBody> = crowdfit_artifact::read(path)?;
            let d = crowdfit_artifact::read_header(path)?.checksum;
            (a.body.scene, a.body.report, d)
        }
        _ => {
            let digest = source_digest(path, format)?;
            let (s, r) = match format {
                Format::Csv => read_csv(path, csv_options(p))?,
                Format::Vsp => read_vsp(
                    path,
                    VspOptions {
                        fps: p.fps,
                        px_to_m: p.px_to_m,
                    },
                )?,
                Format::Eth => read_eth(
                    path,
                    EthOptions {
                        fps: p.fps,
                        max_gap_s: p.max_gap_frames as f64 / p.fps,
                        source_fps: p.source_fps,
                    },
                )?,
                Format::Jupedsim => crowdfit_traj::read_jupedsim(
                    path,
                    crowdfit_traj::JupedsimOptions {
                        fps: p.fps,
                        max_gap_s: p.max_gap_frames as f64 / p.fps,
                    },
                )?,
                Format::Trajnet => crowdfit_traj::read_trajnet(path, trajnet_options(p))?,
                Format::Cvat | Format::Mot | Format::Kpf => {
                    let (s, r, n) = read_pixels(path, None, format, p)?;
                    notes = n;
                    (s, r)
                }
                // (Scene artifacts were read above.)
                Format::Vadere | Format::Scene => crowdfit_traj::read_vadere(
                    path,
                    crowdfit_traj::VadereOptions {
                        fps: p.fps,
                        max_gap_s: (p.max_gap_frames as f64 / p.fps).max(2.0),
                    },
                )?,
            };
            let mut s = s;
            if format != Format::Csv {
                s.name_numbered_people();
            }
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
        notes,
    })
}

/// The digest of what an input of `format` is read from: the file, or for KPF its
/// files (geometry, types, activities) together.
pub fn source_digest(path: &Path, format: Format) -> Result<Digest> {
    if format != Format::Kpf {
        return Ok(crowdfit_artifact::digest_file(path)?);
    }
    let files = crowdfit_traj::KpfFiles::of(path)?;
    let mut bytes = Vec::new();
    for f in files.paths() {
        let name = f.file_name().map(|n| n.to_string_lossy().into_owned());
        bytes.extend(name.unwrap_or_default().as_bytes());
        bytes.push(0);
        bytes.extend(std::fs::read(f).map_err(|e| Error::io("reading", f, e))?);
        bytes.push(0);
    }
    Ok(crowdfit_artifact::digest_bytes(&bytes))
}

/// The files an input is read from, for [`check_outputs`]: the file, and for KPF the
/// annotation's other files beside it (geometry, types, activities).
pub fn source_files(path: &Path) -> Vec<std::path::PathBuf> {
    let mut v = vec![path.to_path_buf()];
    if crowdfit_traj::is_kpf_name(path)
        && let Ok(k) = crowdfit_traj::KpfFiles::of(path)
    {
        v.extend(k.paths().into_iter().map(Path::to_path_buf));
    }
    v
}

/// A scene from stdin: annotated CSV, or TrajNet++ ndjson with `--format ndjson`.
fn load_stdin(p: &ImportParams, groups: Option<&Path>) -> Result<LoadedScene> {
    let name = Path::new("<stdin>");
    let format = p.format.unwrap_or(Format::Csv);
    let mut loaded = load_stream(name, std::io::stdin().lock(), format, p, groups)?;
    loaded.scene.name = "stdin".to_owned();
    Ok(loaded)
}

/// A scene from a stream that can be read once (stdin, a named pipe, a device): its text
/// is read whole, under the line limit, then parsed; SQLite and artifacts need a file.
fn load_stream(
    name: &Path,
    input: impl std::io::Read,
    format: Format,
    p: &ImportParams,
    groups: Option<&Path>,
) -> Result<LoadedScene> {
    if matches!(format, Format::Jupedsim | Format::Scene | Format::Kpf) {
        return Err(Error::input(
            name,
            format!(
                "{} cannot be read from a stream; give a regular file{}",
                format.description(),
                if format == Format::Kpf {
                    " (its geometry, with its types and activities beside it)"
                } else {
                    ""
                }
            ),
        ));
    }
    // Under the line limit: a 1 GB id on stdin is an error, not a 1 GB buffer.
    let text = crowdfit_traj::read_text(name, input)?;
    let mut notes = Vec::new();
    let (mut scene, mut report) = match format {
        Format::Cvat | Format::Mot | Format::Kpf => {
            let (s, r, n) = read_pixels(name, Some(&text), format, p)?;
            notes = n;
            (s, r)
        }
        Format::Csv => crowdfit_traj::read_csv_str(name, &text, csv_options(p))?,
        Format::Vsp => read_vsp_str(
            name,
            &text,
            VspOptions {
                fps: p.fps,
                px_to_m: p.px_to_m,
            },
        )?,
        Format::Eth => read_eth_str(
            name,
            &text,
            EthOptions {
                fps: p.fps,
                max_gap_s: p.max_gap_frames as f64 / p.fps,
                source_fps: p.source_fps,
            },
        )?,
        Format::Trajnet => crowdfit_traj::read_trajnet_str(name, &text, trajnet_options(p))?,
        Format::Vadere | Format::Jupedsim | Format::Scene => crowdfit_traj::read_vadere_str(
            name,
            &text,
            crowdfit_traj::VadereOptions {
                fps: p.fps,
                max_gap_s: (p.max_gap_frames as f64 / p.fps).max(2.0),
            },
        )?,
    };
    if format != Format::Csv {
        scene.name_numbered_people();
    }
    if let Some(g) = groups {
        attach_groups(&mut scene, &read_groups(g)?, &mut report);
    }
    Ok(LoadedScene {
        digest: crowdfit_artifact::digest_bytes(text.as_bytes()),
        scene,
        report,
        format,
        notes,
    })
}

/// Attaches the groups of group file `path` to `scene` (replacing those it had); returns
/// how many of its ids name no track. Errors name the file.
pub fn attach_group_file(scene: &mut Scene, path: &Path) -> Result<u64> {
    let mut report = ImportReport::default();
    attach_groups(scene, &read_groups(path)?, &mut report);
    Ok(report.unknown_group_ids)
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
pub fn file_name(path: &Path) -> String {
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
/// report) or tracks in any writable format ([`write_scene`]).
pub fn import(
    input: &Path,
    p: &ImportParams,
    groups: Option<&Path>,
    out: &Path,
) -> Result<LoadedScene> {
    import_with(input, p, groups, None, None, out)
}

/// [`import`], adding the POIs of `pois` (a CSV of `id,x,y`), writing `out_format` when
/// given (else the format `out`'s name says).
pub fn import_with(
    input: &Path,
    p: &ImportParams,
    groups: Option<&Path>,
    pois: Option<&Path>,
    out_format: Option<Format>,
    out: &Path,
) -> Result<LoadedScene> {
    let mut loaded = load_scene(input, p, groups)?;
    if let Some(f) = pois {
        attach_pois(&mut loaded.scene, f)?;
    }
    let ext = out
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase());
    match ext.as_deref() {
        Some("bin") => {
            let mut provenance = import_provenance(input, p, loaded.format, loaded.digest, groups)?;
            if let Some(f) = pois {
                provenance = provenance.input("pois", crowdfit_artifact::digest_file(f)?);
            }
            let artifact = Artifact {
                provenance,
                body: SceneBody {
                    scene: loaded.scene.clone(),
                    report: loaded.report.clone(),
                },
            };
            crowdfit_artifact::write(out, &artifact)?;
        }
        _ => write_scene_as(out, out_format, &loaded.scene, None)?,
    }
    Ok(loaded)
}

/// Adds the POIs of a CSV file with columns `id,x,y` (metres; a header line first) to
/// `scene`; an id the scene has already is an error naming the line.
pub fn attach_pois(scene: &mut crowdfit_traj::Scene, path: &Path) -> Result<()> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::io("reading", path, e))?;
    let mut lines = text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty());
    let Some((_, head)) = lines.next() else {
        return Err(Error::input(
            path,
            "empty POI file: expected a header `id,x,y`",
        ));
    };
    let cols: Vec<&str> = head.split(',').map(str::trim).collect();
    let col = |n: &str| cols.iter().position(|c| *c == n);
    let (Some(ci), Some(cx), Some(cy)) = (col("id"), col("x"), col("y")) else {
        return Err(Error::input(
            path,
            format!("line 1: expected a header with `id`, `x` and `y`, found `{head}`"),
        ));
    };
    let mut ids: std::collections::HashSet<String> = scene
        .people
        .iter()
        .map(|t| t.id.clone())
        .chain(scene.pois.iter().map(|p| p.id.clone()))
        .collect();
    for (i, l) in lines {
        let v: Vec<&str> = l.split(',').map(str::trim).collect();
        let line = i + 1;
        let num = |c: usize, name: &str| -> Result<f64> {
            v.get(c)
                .and_then(|s| s.parse::<f64>().ok())
                .filter(|x| x.is_finite())
                .ok_or_else(|| {
                    Error::input(
                        path,
                        format!(
                            "line {line}: column `{name}`: expected a finite number, found `{}`",
                            v.get(c).unwrap_or(&"")
                        ),
                    )
                })
        };
        let id = v.get(ci).copied().unwrap_or("").to_owned();
        if id.is_empty() {
            return Err(Error::input(path, format!("line {line}: empty `id`")));
        }
        if !ids.insert(id.clone()) {
            return Err(Error::input(
                path,
                format!("line {line}: id `{id}` is already a person or POI of the scene"),
            ));
        }
        scene.pois.push(crowdfit_traj::Poi {
            id,
            pos: crowdfit_traj::Vec2::new(num(cx, "x")?, num(cy, "y")?),
        });
    }
    scene.canonicalize();
    Ok(())
}

/// Where the groups of a CSV output go: `NAME.groups.txt` beside `NAME.csv`.
pub fn groups_path(csv: &Path) -> std::path::PathBuf {
    csv.with_extension("groups.txt")
}

/// The formats tagged tracks can be written in, by the output's name.
pub const WRITABLE: &str = ".csv (annotated CSV), .ndjson (TrajNet++), .sqlite or .db (JuPedSim)";

/// A command's file, named by the flag that gave it (`--out`, `--input`, or the
/// positional argument's name), for [`check_outputs`]'s messages.
pub type Named<'a> = (&'a str, &'a Path);

/// The one rule every command's outputs go through (`docs/reliability.md`): no output
/// is one of the inputs, and no two outputs are the same file, by whatever name or link.
/// A run that broke it would replace what it reads (what the output does not rewrite, a
/// JuPedSim file's geometry or a CSV's true tags, would be lost) or write one output over
/// another. `-` is stdout as an output, at most once, and stdin as an input. A character
/// device (`/dev/null`) may take several outputs. A file that does not exist yet is
/// compared by its folder and name.
pub fn check_outputs(inputs: &[Named<'_>], outputs: &[Named<'_>]) -> Result<()> {
    let stdout: Vec<&str> = outputs
        .iter()
        .filter(|(_, p)| *p == Path::new("-"))
        .map(|(f, _)| *f)
        .collect();
    if let [a, b, ..] = stdout[..] {
        return Err(Error::input(
            Path::new("-"),
            format!("{a} and {b} both go to stdout; give one of them a file"),
        ));
    }
    let ids: Vec<_> = outputs
        .iter()
        .map(|&(f, p)| (f, p, FileId::of(p)))
        .filter(|(_, p, _)| *p != Path::new("-"))
        .collect();
    for &(flag, path) in inputs {
        if path == Path::new("-") {
            continue;
        }
        let Some(input) = FileId::of(path).filter(|i| i.exists) else {
            continue;
        };
        for (of, out, id) in &ids {
            if id.as_ref().is_some_and(|o| o.key == input.key) {
                return Err(Error::input(
                    out,
                    format!(
                        "is the input `{}` too ({of} over {flag}); crowdfit never replaces \
                         what it reads: write the output to another file",
                        path.display()
                    ),
                ));
            }
        }
    }
    for (i, (fa, a, ia)) in ids.iter().enumerate() {
        for (fb, b, ib) in &ids[i + 1..] {
            let same = matches!((ia, ib), (Some(x), Some(y)) if x.key == y.key && !x.device);
            if same {
                return Err(Error::input(
                    b,
                    format!(
                        "is also the {fa} output `{}`; give {fb} a file of its own",
                        a.display()
                    ),
                ));
            }
        }
    }
    Ok(())
}

/// What makes two paths the same file: the device and inode of an existing one (Unix;
/// elsewhere its canonical path), or the canonical folder and name of one not there yet.
#[derive(Debug)]
struct FileId {
    key: FileKey,
    exists: bool,
    /// A character device: `/dev/null` and its kind may take several outputs.
    device: bool,
}

#[derive(Debug, PartialEq)]
enum FileKey {
    #[cfg(unix)]
    Inode(u64, u64),
    Path(std::path::PathBuf),
}

impl FileId {
    fn of(path: &Path) -> Option<Self> {
        match std::fs::metadata(path) {
            Ok(m) => Some(Self {
                key: Self::existing(path, &m)?,
                exists: true,
                device: Self::is_char_device(&m),
            }),
            Err(_) => {
                let name = path.file_name()?;
                let dir = match path.parent() {
                    Some(d) if !d.as_os_str().is_empty() => d,
                    _ => Path::new("."),
                };
                Some(Self {
                    key: FileKey::Path(std::fs::canonicalize(dir).ok()?.join(name)),
                    exists: false,
                    device: false,
                })
            }
        }
    }

    #[cfg(unix)]
    fn existing(_: &Path, m: &std::fs::Metadata) -> Option<FileKey> {
        use std::os::unix::fs::MetadataExt;
        Some(FileKey::Inode(m.dev(), m.ino()))
    }

    #[cfg(not(unix))]
    fn existing(path: &Path, _: &std::fs::Metadata) -> Option<FileKey> {
        std::fs::canonicalize(path).ok().map(FileKey::Path)
    }

    #[cfg(unix)]
    fn is_char_device(m: &std::fs::Metadata) -> bool {
        use std::os::unix::fs::FileTypeExt;
        m.file_type().is_char_device()
    }

    #[cfg(not(unix))]
    fn is_char_device(_: &std::fs::Metadata) -> bool {
        false
    }
}

/// The files a scene written to `out` (given by `flag`) takes, for [`check_outputs`]:
/// `out` itself and, for a CSV, the group file beside it ([`groups_path`]).
pub fn scene_outputs(
    flag: &'static str,
    out: &Path,
    format: Option<Format>,
) -> Vec<(&'static str, std::path::PathBuf)> {
    let mut v = vec![(flag, out.to_path_buf())];
    if out != Path::new("-") && format.or_else(|| Format::guess(out)) == Some(Format::Csv) {
        v.push(("the group file beside the output", groups_path(out)));
    }
    v
}

/// Owned named files as [`Named`] ones.
pub fn named<'a>(files: &'a [(&'static str, std::path::PathBuf)]) -> Vec<Named<'a>> {
    files.iter().map(|(f, p)| (*f, p.as_path())).collect()
}

/// Writes tagged tracks (and their targets) in the format `out`'s name says: `.csv`,
/// `.ndjson` (TrajNet++) or `.sqlite`/`.db` (JuPedSim); `-` is CSV on stdout. Atomic.
pub fn write_scene(
    out: &Path,
    scene: &crowdfit_traj::Scene,
    targets: Option<&[Vec<Option<String>>]>,
) -> Result<()> {
    write_scene_as(out, None, scene, targets)
}

/// [`write_scene`] in `format` when given (`-` then writes that format to stdout: CSV or
/// ndjson), else in the one `out`'s name says.
pub fn write_scene_as(
    out: &Path,
    format: Option<Format>,
    scene: &crowdfit_traj::Scene,
    targets: Option<&[Vec<Option<String>>]>,
) -> Result<()> {
    if out == Path::new("-") {
        let text = match format.unwrap_or(Format::Csv) {
            Format::Csv => crowdfit_traj::write_csv_string(scene, targets)?,
            Format::Trajnet => crowdfit_traj::write_trajnet_string(scene, targets),
            other => {
                return Err(Error::input(
                    out,
                    format!(
                        "{} cannot go to stdout; write CSV or ndjson to `-`, or give a file",
                        other.description()
                    ),
                ));
            }
        };
        use std::io::Write;
        let mut o = std::io::stdout().lock();
        return o
            .write_all(text.as_bytes())
            .and_then(|()| o.flush())
            .map_err(|e| Error::io("writing", Path::new("<stdout>"), e));
    }
    match format.or_else(|| Format::guess(out)) {
        Some(Format::Csv) => {
            crowdfit_traj::write_csv(out, scene, targets)?;
            // The CSV has no place for groups: they go beside it, in the group-file format
            // `--groups` reads (one group per line, member ids separated by spaces).
            if !scene.groups.is_empty() {
                let mut text = String::new();
                for g in &scene.groups {
                    text.push_str(&g.join(" "));
                    text.push('\n');
                }
                crowdfit_artifact::write_atomic(&groups_path(out), text.as_bytes())?;
            }
        }
        Some(Format::Trajnet) => crowdfit_artifact::write_atomic(
            out,
            crowdfit_traj::write_trajnet_string(scene, targets).as_bytes(),
        )?,
        Some(Format::Jupedsim) => crowdfit_traj::write_jupedsim(out, scene, targets)?,
        _ => {
            return Err(Error::input(
                out,
                format!("cannot write tracks in this format; the output must end in {WRITABLE}"),
            ));
        }
    }
    Ok(())
}
