//! Group files: one group per line, member ids separated by white space.

use std::path::Path;

use crate::{Error, ImportReport, Scene};

/// Reads a group file.
pub fn read_groups(path: &Path) -> Result<Vec<Vec<String>>, Error> {
    let bytes = std::fs::read(path).map_err(|source| Error::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let text = crate::csv_io::utf8(path, bytes)?;
    Ok(text
        .lines()
        .map(|l| l.split_whitespace().map(str::to_owned).collect::<Vec<_>>())
        .filter(|g| !g.is_empty())
        .collect())
}

/// Attaches groups to a scene. An id names a track and the pieces it was split into
/// (`ID~2`, ...); ids that name no track are dropped and counted, and groups left with
/// fewer than two members are dropped.
pub fn attach_groups(scene: &mut Scene, groups: &[Vec<String>], report: &mut ImportReport) {
    let mut out = Vec::new();
    for g in groups {
        let mut members = Vec::new();
        for id in g {
            let prefix = format!("{id}~");
            let found: Vec<String> = scene
                .people
                .iter()
                .filter(|t| t.id == *id || t.id.starts_with(&prefix))
                .map(|t| t.id.clone())
                .collect();
            if found.is_empty() {
                report.unknown_group_ids += 1;
            }
            members.extend(found);
        }
        members.sort();
        members.dedup();
        if members.len() >= 2 {
            out.push(members);
        }
    }
    scene.groups = out;
    scene.canonicalize();
}
