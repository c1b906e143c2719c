//! The preprocessing stages as library functions: import → extract → maps → cluster →
//! graph, each writing a versioned artifact and skipped when it is up to date.

use std::path::{Path, PathBuf};

use crowdfit_artifact::Artifact;
use crowdfit_cluster::{ClustersBody, cluster_examples};
use crowdfit_extract::{ExamplesBody, extract};
use crowdfit_maps::{MapParams, MapsBody, build_maps};
use crowdfit_runtime::build::{GraphBody, GraphParams, build_graph};
use crowdfit_traj::SceneBody;

use crate::inputs::{Format, file_name, import_provenance, load_scene, resolve_format};
use crate::params::{
    ClusterOptions, ExtractOptions, ImportParams, PreprocessOptions, provenance_of,
};
use crate::stage::{self, Outcome};
use crate::{Error, Observer, Result};

/// The extract stage: scenes (CSV, vsp, obsmat or scene artifacts; each its own video)
/// into the examples artifact `out` (paper §4.1).
pub fn extract_stage(
    scenes: &[PathBuf],
    o: &ExtractOptions,
    out: &Path,
    force: bool,
    obs: &dyn Observer,
) -> Result<Outcome> {
    o.extract.validate()?;
    let mut prov = provenance_of("extract", o)?;
    for s in scenes {
        prov = prov.input(&file_name(s), stage::input_digest(s)?);
    }
    let read = ImportParams {
        fps: o.csv_fps,
        ..ImportParams::default()
    };
    stage::run::<ExamplesBody>("extract", out, prov, force, obs, || {
        let mut loaded = Vec::new();
        for s in scenes {
            obs.message(&format!("reading {}", s.display()));
            loaded.push(load_scene(s, &read, None)?.scene);
        }
        obs.message("extracting examples");
        let refs: Vec<_> = loaded.iter().collect();
        Ok(extract(&refs, &o.extract)?)
    })
}

/// The maps stage: examples into stimuli and validity maps (paper §4.2, §4.3).
pub fn maps_stage(
    examples: &Path,
    p: &MapParams,
    out: &Path,
    force: bool,
    obs: &dyn Observer,
) -> Result<Outcome> {
    let prov = provenance_of("maps", p)?.input("examples", stage::input_digest(examples)?);
    stage::run::<MapsBody>("maps", out, prov, force, obs, || {
        obs.message(&format!("reading {}", examples.display()));
        let ex: Artifact<ExamplesBody> = crowdfit_artifact::read(examples)?;
        obs.message("building stimuli and validity maps");
        Ok(MapsBody {
            maps: build_maps(&ex.body, p)?,
        })
    })
}

/// Checks that the artifact `made` was made from `input`: its provenance records input
/// `name` with `input`'s digest (mixing the stages of two runs is an error, not a graph).
fn check_made_from<T: crowdfit_artifact::Body>(
    made: &Path,
    name: &str,
    input: &Path,
) -> Result<()> {
    let (_, prov) = crowdfit_artifact::read_provenance::<T>(made)?;
    let want = stage::input_digest(input)?;
    match prov.inputs.iter().find(|(n, _)| n == name) {
        Some((_, d)) if *d != want => Err(Error::input(
            made,
            format!(
                "was made from another {name} than {}; remake it from that one (or give the {name} it was made from)",
                input.display()
            ),
        )),
        _ => Ok(()),
    }
}

/// The cluster stage: each edge's examples into weighted representatives with the fast
/// query's index (paper §6.2).
pub fn cluster_stage(
    examples: &Path,
    maps: &Path,
    o: &ClusterOptions,
    out: &Path,
    force: bool,
    obs: &dyn Observer,
) -> Result<Outcome> {
    check_made_from::<MapsBody>(maps, "examples", examples)?;
    // The sample count comes from the examples' parameters, which their digest pins.
    let ex: Artifact<ExamplesBody> = crowdfit_artifact::read(examples)?;
    let params = o.params(ex.body.params.samples())?;
    let prov = provenance_of("cluster", &params)?
        .input("examples", stage::input_digest(examples)?)
        .input("maps", stage::input_digest(maps)?);
    stage::run::<ClustersBody>("cluster", out, prov, force, obs, || {
        let m: Artifact<MapsBody> = crowdfit_artifact::read(maps)?;
        if m.body.maps.actions != ex.body.actions {
            return Err(Error::input(
                maps,
                format!(
                    "disagrees with {} on the action set; rebuild the maps from these examples",
                    examples.display()
                ),
            ));
        }
        obs.message(&format!("clustering {} examples", ex.body.examples.len()));
        Ok(cluster_examples(&ex.body, &m.body.maps, &params))
    })
}

/// The graph stage: examples, maps and clusters into the action graph (paper §4.4).
pub fn graph_stage(
    examples: &Path,
    maps: &Path,
    clusters: &Path,
    p: &GraphParams,
    out: &Path,
    force: bool,
    obs: &dyn Observer,
) -> Result<Outcome> {
    check_made_from::<MapsBody>(maps, "examples", examples)?;
    check_made_from::<ClustersBody>(clusters, "examples", examples)?;
    check_made_from::<ClustersBody>(clusters, "maps", maps)?;
    let prov = provenance_of("graph", p)?
        .input("examples", stage::input_digest(examples)?)
        .input("maps", stage::input_digest(maps)?)
        .input("clusters", stage::input_digest(clusters)?);
    stage::run::<GraphBody>("graph", out, prov, force, obs, || {
        obs.message("reading stage artifacts");
        let ex: Artifact<ExamplesBody> = crowdfit_artifact::read(examples)?;
        let m: Artifact<MapsBody> = crowdfit_artifact::read(maps)?;
        let c: Artifact<ClustersBody> = crowdfit_artifact::read(clusters)?;
        for w in graph_warnings(&m.body.maps) {
            obs.note(&format!("warning: {w}"));
        }
        obs.message("building the action graph");
        Ok(GraphBody {
            graph: build_graph(&ex.body, m.body.maps, c.body, p.clone())?,
        })
    })
}

/// What `preprocess` made.
#[derive(Debug, Clone)]
pub struct Preprocessed {
    /// The graph artifact.
    pub graph: PathBuf,
    /// True when some stage was recomputed.
    pub recomputed: bool,
}

/// Fewer examples than this behind a validity region make it a guess worth a warning.
pub const FEW_EXAMPLES: u64 = 10;

/// What about a graph a user should hear, from the maps it is built of: no actions at
/// all, validity regions from a handful of examples. The graph stage says them.
pub fn graph_warnings(m: &crowdfit_maps::Maps) -> Vec<String> {
    let mut out = Vec::new();
    if m.actions.len() <= 1 {
        out.push(
            "the inputs have no action tags, so the graph has only `none` and will tag \
             nothing; tag them first (`crowdfit annotate`)"
                .to_owned(),
        );
    }
    for (a, am) in m.per_action.iter().enumerate() {
        if m.constrained(a as u16) && am.examples < FEW_EXAMPLES {
            out.push(format!(
                "`{}` has a validity region from only {}; it is a guess (at least {FEW_EXAMPLES} make it a measurement)",
                m.actions.name(a as u16),
                crate::count(am.examples as usize, "example", "examples")
            ));
        }
    }
    out
}

/// The whole preprocessing pipeline into folder `dir`: each input (one video, its own
/// scene) imported, then extract, maps, cluster and graph, each skipped when up to date.
/// Scene artifacts of inputs no longer given are removed.
pub fn preprocess(
    inputs: &[PathBuf],
    o: &PreprocessOptions,
    dir: &Path,
    force: bool,
    obs: &dyn Observer,
) -> Result<Preprocessed> {
    preprocess_grouped(inputs, &[], o, dir, force, obs)
}

/// [`preprocess`] with group files: the i-th of `groups` holds the groups of the i-th
/// input (replacing a CSV's `group` column); inputs past the last have their own.
pub fn preprocess_grouped(
    inputs: &[PathBuf],
    groups: &[PathBuf],
    o: &PreprocessOptions,
    dir: &Path,
    force: bool,
    obs: &dyn Observer,
) -> Result<Preprocessed> {
    if groups.len() > inputs.len() {
        return Err(Error::param(
            "--groups",
            format!("at most one group file per input ({})", inputs.len()),
            format!("{} group files", groups.len()),
        ));
    }
    crate::create_dir(dir)?;
    let _lock = crate::lock::DirLock::acquire(dir)?;
    let mut scenes = Vec::new();
    let mut any = false;
    let read = ImportParams {
        fps: o.extract.csv_fps,
        pixels: o.pixels.clone(),
        ..ImportParams::default()
    };
    for (i, input) in inputs.iter().enumerate() {
        if Format::guess(input) == Some(Format::Scene) {
            scenes.push(input.clone());
            continue;
        }
        let stem = input
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default();
        let out = dir.join(format!("scene-{i:02}-{stem}.bin"));
        // The import's provenance needs the input's digest only.
        let format = resolve_format(input, &read)?;
        let digest = crate::inputs::source_digest(input, format)?;
        let group_file = groups.get(i).map(PathBuf::as_path);
        let prov = import_provenance(input, &read, format, digest, group_file)?;
        let done = stage::run::<SceneBody>("import", &out, prov, force, obs, || {
            obs.message(&format!("reading {}", input.display()));
            let loaded = load_scene(input, &read, group_file)?;
            for n in &loaded.notes {
                obs.note(&format!("{}: {n}", input.display()));
            }
            Ok(SceneBody {
                scene: loaded.scene,
                report: loaded.report,
            })
        })?;
        any |= !done.up_to_date;
        scenes.push(out);
    }
    // Scene artifacts of inputs no longer given (a shorter input list, another order)
    // would look current to nobody but mislead a reader of the folder: remove them.
    if let Ok(entries) = std::fs::read_dir(dir) {
        for e in entries.flatten() {
            let path = e.path();
            let name = e.file_name().to_string_lossy().into_owned();
            if name.starts_with("scene-") && name.ends_with(".bin") && !scenes.contains(&path) {
                std::fs::remove_file(&path).map_err(|e| Error::io("removing", &path, e))?;
                obs.note(&format!(
                    "import: removed {}, the scene of an input no longer given",
                    path.display()
                ));
            }
        }
    }
    let examples = dir.join("examples.bin");
    let maps = dir.join("maps.bin");
    let clusters = dir.join("clusters.bin");
    let graph = dir.join("graph.bin");
    any |= !extract_stage(&scenes, &o.extract, &examples, force, obs)?.up_to_date;
    any |= !maps_stage(&examples, &o.maps, &maps, force, obs)?.up_to_date;
    any |= !cluster_stage(&examples, &maps, &o.cluster, &clusters, force, obs)?.up_to_date;
    any |= !graph_stage(&examples, &maps, &clusters, &o.graph, &graph, force, obs)?.up_to_date;
    Ok(Preprocessed {
        graph,
        recomputed: any,
    })
}
