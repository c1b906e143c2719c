//! One text summary per artifact kind, and `inspect`: header, provenance and summary of
//! any artifact or annotated CSV.

use std::fmt::Write as _;
use std::path::Path;

use crowdfit_artifact::{Artifact, Header, Provenance};
use crowdfit_cluster::{ClusteredEdge, ClustersBody, EdgeScore};
use crowdfit_extract::{ExamplesBody, StimKind};
use crowdfit_maps::Maps;
use crowdfit_runtime::Graph;
use crowdfit_runtime::build::GraphBody;
use crowdfit_traj::{Scene, SceneBody};

use crate::inputs::{Format, load_scene};
use crate::params::ImportParams;
use crate::{Error, Result};
use crowdfit_runtime::build::GraphParts;

/// Examples per transition, as a table.
pub fn examples(b: &ExamplesBody) -> String {
    let mut s = String::new();
    let counts = b.transition_counts();
    let _ = writeln!(
        s,
        "{} examples from {} scene(s), {} transitions ({} samples per trajectory)",
        b.examples.len(),
        b.scenes.len(),
        counts.len(),
        b.params.samples()
    );
    let _ = writeln!(s, "{:<16} {:<16} {:>9}", "from", "to", "examples");
    for ((f, t), n) in &counts {
        let _ = writeln!(
            s,
            "{:<16} {:<16} {:>9}",
            b.actions.name(*f),
            b.actions.name(*t),
            n
        );
    }
    s
}
/// Per action: examples, share with a person / POI, and the validity regions.
pub fn maps(m: &Maps) -> String {
    let mut s = String::new();
    let with = m
        .per_action
        .iter()
        .filter(|a| a.validity.iter().any(Option::is_some))
        .count();
    let _ = writeln!(
        s,
        "{} actions, {with} with a validity region",
        m.actions.len()
    );
    let _ = writeln!(
        s,
        "{:<16} {:>9} {:>8} {:>8}  validity regions",
        "action", "examples", "person%", "poi%"
    );
    for (id, am) in m.per_action.iter().enumerate() {
        let mut regions = Vec::new();
        for k in StimKind::ALL {
            if let Some(c) = &am.validity[k.index()] {
                let (mx, my) = c
                    .iter()
                    .fold((0.0, 0.0), |(x, y), c| (x + c.centre[0], y + c.centre[1]));
                let n = c.len() as f64;
                let side = if mx / n < -0.2 {
                    "left"
                } else if mx / n > 0.2 {
                    "right"
                } else if my / n < 0.0 {
                    "behind"
                } else {
                    "ahead"
                };
                regions.push(format!(
                    "{} {side} ({} circles, r {:.2} m, centre ({:.2}, {:.2}))",
                    k.name(),
                    c.len(),
                    c.first().map_or(0.0, |c| c.radius_m),
                    mx / n,
                    my / n
                ));
            }
        }
        let _ = writeln!(
            s,
            "{:<16} {:>9} {:>8.1} {:>8.1}  {}",
            m.actions.name(id as u16),
            am.examples,
            100.0 * am.share_with_kind[0],
            100.0 * am.share_with_kind[1],
            if regions.is_empty() {
                "-".to_owned()
            } else {
                regions.join("; ")
            }
        );
    }
    s
}
/// Per action, what it does to walking in the training frames (`docs/runtime.md`,
/// "Feedback to locomotion").
pub fn locomotion(m: &Maps) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "feedback to locomotion (training frames doing each action; ratio: mean speed over idling's; standing under {} m/s; facing: mean cosine to the target):",
        crowdfit_maps::STANDING_MPS
    );
    let _ = writeln!(
        s,
        "{:<16} {:>8} {:>10} {:>7} {:>9} {:>7} {:>10}",
        "action", "frames", "speed m/s", "ratio", "standing", "facing", "by chance"
    );
    let opt = |v: Option<f64>| v.map_or_else(|| "".to_owned(), |v| format!("{v:.2}"));
    for (id, l) in m.locomotion.iter().enumerate() {
        let _ = writeln!(
            s,
            "{:<16} {:>8} {:>10.2} {:>7.2} {:>8.1}% {:>7} {:>10}",
            m.actions.name(id as u16),
            l.frames,
            l.mean_speed_mps,
            l.speed_factor,
            100.0 * l.stop_share,
            opt(l.facing),
            opt(l.facing_by_chance)
        );
    }
    s
}

/// Examples and clusters per edge.
pub fn clusters(c: &ClustersBody) -> String {
    let mut s = String::new();
    let examples: u64 = c.edges.iter().map(|e| e.examples).sum();
    let not_none: u64 = c
        .edges
        .iter()
        .filter(|e| e.to != 0)
        .map(|e| e.examples)
        .sum();
    let reps_not_none: usize = c
        .edges
        .iter()
        .filter(|e| e.to != 0)
        .map(ClusteredEdge::reps_len)
        .sum();
    let _ = writeln!(
        s,
        "{} edges, {examples} examples → {} representatives ({not_none} examples not leading to none → {reps_not_none})",
        c.edges.len(),
        c.total_reps()
    );
    let _ = writeln!(
        s,
        "{:<16} {:<16} {:>9} {:>9}",
        "from", "to", "examples", "clusters"
    );
    for e in &c.edges {
        let clusters = match &e.score {
            EdgeScore::Constant(w) => format!("const {w}"),
            EdgeScore::Clustered(c) => c.reps.len().to_string(),
        };
        let _ = writeln!(
            s,
            "{:<16} {:<16} {:>9} {:>9}",
            c.actions.name(e.from),
            c.actions.name(e.to),
            e.examples,
            clusters
        );
    }
    s
}
/// Nodes, edges and validity regions of a graph.
pub fn graph(g: &Graph) -> String {
    let mut s = String::new();
    let reps: usize = g.edges().iter().map(ClusteredEdge::reps_len).sum();
    let constrained = (0..g.actions().len() as u16)
        .filter(|&a| g.maps().constrained(a))
        .count();
    let _ = writeln!(
        s,
        "action graph: {} nodes, {} edges (self-edges included), {reps} representatives, {constrained} actions with a validity region",
        g.nodes().iter().filter(|n| !n.out_edges.is_empty()).count(),
        g.edge_count()
    );
    s
}

/// The text `inspect` prints.
pub fn inspect(path: &Path, paper: bool) -> Result<String> {
    let mut out = String::new();
    // Trajectory files (annotated CSV, UCY .vsp, ETH obsmat) are read as scenes.
    let format = crate::inputs::Format::guess(path);
    if let Some(f) = format.filter(|f| *f != Format::Scene) {
        let loaded = load_scene(path, &ImportParams::default(), None)?;
        let _ = writeln!(out, "{}: {}", path.display(), f.description());
        let _ = writeln!(out, "import report: {}", loaded.report);
        let _ = scene_summary(&mut out, &loaded.scene, paper);
        return Ok(out);
    }
    let header = crowdfit_artifact::read_header(path)?;
    let Some(kind) = header.kind_name() else {
        return Err(Error::input(
            path,
            format!(
                "not a crowdfit artifact (magic {:?}); expected one of scene, examples, maps, clusters, graph",
                String::from_utf8_lossy(&header.magic)
            ),
        ));
    };
    let _ = header_summary(&mut out, path, kind, &header);
    match kind {
        "scene" => {
            let a: Artifact<SceneBody> = crowdfit_artifact::read(path)?;
            let _ = provenance_summary(&mut out, &a.provenance);
            let _ = writeln!(out, "import report: {}", a.body.report);
            let _ = scene_summary(&mut out, &a.body.scene, paper);
        }
        "examples" => {
            let a: Artifact<crowdfit_extract::ExamplesBody> = crowdfit_artifact::read(path)?;
            let _ = provenance_summary(&mut out, &a.provenance);
            out.push_str(&examples(&a.body));
        }
        "maps" => {
            let a: Artifact<crowdfit_maps::MapsBody> = crowdfit_artifact::read(path)?;
            let _ = provenance_summary(&mut out, &a.provenance);
            out.push_str(&maps(&a.body.maps));
            out.push_str(&locomotion(&a.body.maps));
        }
        "clusters" => {
            let a: Artifact<crowdfit_cluster::ClustersBody> = crowdfit_artifact::read(path)?;
            let _ = provenance_summary(&mut out, &a.provenance);
            out.push_str(&clusters(&a.body));
        }
        "graph" => {
            // Older schemas the runtime reads are summarised migrated, as they load.
            let (a, version) = crowdfit_runtime::build::load_artifact(path)?;
            let now = <GraphBody as crowdfit_artifact::Body>::KIND.schema_version;
            if version != now {
                let _ = writeln!(
                    out,
                    "schema {version}: migrated to {now} on load (as fit and the runtime \
                     read it); `crowdfit upgrade {} --out NEW.bin` rewrites it in schema {now}",
                    path.display()
                );
            }
            let _ = provenance_summary(&mut out, &a.provenance);
            out.push_str(&graph(&a.body.graph));
            out.push_str(&locomotion(a.body.graph.maps()));
        }
        other => {
            return Err(Error::input(
                path,
                format!("no summary for {other} artifacts yet"),
            ));
        }
    }
    Ok(out)
}

fn header_summary(out: &mut String, path: &Path, kind: &str, h: &Header) -> std::fmt::Result {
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

fn provenance_summary(out: &mut String, p: &Provenance) -> std::fmt::Result {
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
pub fn scene_summary(out: &mut String, s: &Scene, paper: bool) -> std::fmt::Result {
    let (f0, f1) = s.frame_range();
    writeln!(
        out,
        "scene `{}`: {} people, {} POIs, {} groups, frames {f0}..{f1} ({:.1} s at {} fps)",
        s.name,
        s.people.len(),
        s.pois.len(),
        s.groups.len(),
        f1.saturating_sub(f0) as f64 / s.fps,
        s.fps
    )?;
    // Over the frames someone is present (sparse frames cost nothing).
    let frames = s.frames();
    let mut present = vec![0usize; frames.len()];
    for t in &s.people {
        let i0 = frames.partition_point(|&f| f < t.start_frame);
        for c in &mut present[i0..i0 + t.len()] {
            *c += 1;
        }
    }
    if !present.is_empty() {
        writeln!(
            out,
            "people at once: mean {:.1}, most {} (over the {} frames anyone is present)",
            present.iter().sum::<usize>() as f64 / present.len() as f64,
            present.iter().max().unwrap_or(&0),
            frames.len()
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
        "action instances (not none): {} ({:.2} per agent-minute)",
        st.total_action_instances(),
        crate::eval::per_agent_minute(s)
    )?;
    Ok(())
}
