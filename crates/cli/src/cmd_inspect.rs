//! `crowdfit inspect`: header, provenance and a summary of any artifact (or CSV scene).

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use anyhow::{Result, bail};
use crowdfit_artifact::{Artifact, Header, Provenance};
use crowdfit_traj::{Scene, SceneBody};

use crate::inputs::{ReadOptions, load_scene};

/// Print an artifact's header, provenance and a summary of its content.
///
/// Also accepts an annotated CSV, which is read as a scene and summarised.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// An artifact (.bin) or annotated CSV.
    pub file: PathBuf,
    /// Add the paper's Table 1 real-data columns beside the action table.
    #[arg(long)]
    pub paper: bool,
}

pub fn run(a: Args) -> Result<()> {
    let text = inspect(&a.file, a.paper)?;
    print!("{text}");
    Ok(())
}

/// The text `inspect` prints.
pub fn inspect(path: &Path, paper: bool) -> Result<String> {
    let mut out = String::new();
    if path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("csv"))
    {
        let loaded = load_scene(path, &ReadOptions::default())?;
        writeln!(out, "{}: annotated CSV", path.display())?;
        writeln!(out, "import report: {}", loaded.report)?;
        scene_summary(&mut out, &loaded.scene, paper)?;
        return Ok(out);
    }
    let header = crowdfit_artifact::read_header(path)?;
    let Some(kind) = header.kind_name() else {
        bail!(
            "{}: not a crowdfit artifact (magic {:?}); expected one of scene, examples, maps, clusters, graph",
            path.display(),
            String::from_utf8_lossy(&header.magic)
        );
    };
    header_summary(&mut out, path, kind, &header)?;
    match kind {
        "scene" => {
            let a: Artifact<SceneBody> = crowdfit_artifact::read(path)?;
            provenance_summary(&mut out, &a.provenance)?;
            writeln!(out, "import report: {}", a.body.report)?;
            scene_summary(&mut out, &a.body.scene, paper)?;
        }
        "examples" => {
            let a: Artifact<crowdfit_extract::ExamplesBody> = crowdfit_artifact::read(path)?;
            provenance_summary(&mut out, &a.provenance)?;
            out.push_str(&crate::cmd_extract::summary(&a.body));
        }
        "maps" => {
            let a: Artifact<crowdfit_maps::MapsBody> = crowdfit_artifact::read(path)?;
            provenance_summary(&mut out, &a.provenance)?;
            out.push_str(&crate::cmd_maps::summary(&a.body.maps));
        }
        "clusters" => {
            let a: Artifact<crowdfit_cluster::ClustersBody> = crowdfit_artifact::read(path)?;
            provenance_summary(&mut out, &a.provenance)?;
            out.push_str(&crate::cmd_cluster::summary(&a.body));
        }
        "graph" => {
            let a: Artifact<crowdfit_runtime::GraphBody> = crowdfit_artifact::read(path)?;
            provenance_summary(&mut out, &a.provenance)?;
            out.push_str(&crate::cmd_preprocess::graph_summary(&a.body));
        }
        other => bail!("{}: no summary for {other} artifacts yet", path.display()),
    }
    Ok(out)
}

fn header_summary(out: &mut String, path: &Path, kind: &str, h: &Header) -> Result<()> {
    writeln!(out, "{}: crowdfit {kind} artifact", path.display())?;
    writeln!(
        out,
        "header: magic {:?}, layout v{}, codec {}, schema v{}, payload {} bytes, checksum {:016x}",
        String::from_utf8_lossy(&h.magic),
        h.header_version,
        h.codec_id,
        h.schema_version,
        h.payload_len,
        h.checksum
    )?;
    Ok(())
}

fn provenance_summary(out: &mut String, p: &Provenance) -> Result<()> {
    writeln!(
        out,
        "provenance: stage `{}` of crowdfit {}",
        p.stage, p.crowdfit_version
    )?;
    for (k, v) in &p.params {
        writeln!(out, "  param {k} = {v}")?;
    }
    for (k, d) in &p.inputs {
        writeln!(out, "  input {k} digest {d:016x}")?;
    }
    Ok(())
}

/// People, frames, POIs and per-action instance counts and mean lengths.
pub fn scene_summary(out: &mut String, s: &Scene, paper: bool) -> Result<()> {
    let (f0, f1) = s.frame_range();
    writeln!(
        out,
        "scene `{}`: {} people, {} POIs, {} groups, frames {f0}..{f1} ({:.1} s at {} fps)",
        s.name,
        s.people.len(),
        s.pois.len(),
        s.groups.len(),
        (f1 - f0) as f64 / s.fps,
        s.fps
    )?;
    let mut present = vec![0usize; (f1 - f0).max(0) as usize];
    for t in &s.people {
        for k in 0..t.len() {
            present[(t.start_frame + k as i64 - f0) as usize] += 1;
        }
    }
    if !present.is_empty() {
        writeln!(
            out,
            "people at once: mean {:.1}, most {}",
            present.iter().sum::<usize>() as f64 / present.len() as f64,
            present.iter().max().unwrap_or(&0)
        )?;
    }
    let st = s.action_stats();
    write!(
        out,
        "{:<16} {:>9} {:>8} {:>12}",
        "action", "instances", "share%", "mean frames"
    )?;
    if paper {
        write!(out, " {:>9} {:>11}", "paper %", "paper len")?;
    }
    writeln!(out)?;
    for id in 0..s.actions.len() as u16 {
        let name = s.actions.name(id);
        write!(
            out,
            "{:<16} {:>9} {:>8.1} {:>12.1}",
            name,
            st.instances[id as usize],
            100.0 * st.share(id),
            st.mean_len(id)
        )?;
        if paper {
            match crate::paper::real(name) {
                Some((share, len)) => write!(out, " {share:>9.1} {len:>11.0}")?,
                None => write!(out, " {:>9} {:>11}", "-", "-")?,
            }
        }
        writeln!(out)?;
    }
    writeln!(
        out,
        "action instances (not none): {}",
        st.total_action_instances()
    )?;
    Ok(())
}
