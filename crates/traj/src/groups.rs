//! Group files: one group per line, member ids separated by white space.

use std::path::Path;

use crate::{Error, ImportReport, Scene};

/// Reads a group file.
pub fn read_groups(path: &Path) -> Result<Vec<Vec<String>>, Error> {
    let bytes = std::fs::read(path).map_err(|source| Error::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let text = crate::limits::utf8(path, bytes)?;
    Ok(text
        .lines()
        .map(|l| l.split_whitespace().map(str::to_owned).collect::<Vec<_>>())
        .filter(|g| !g.is_empty())
        .collect())
}

/// Attaches groups to a scene. An id names a track and the pieces it was split into
/// (`ID~2`, ...), and a number `N` also names the `pN` that numbered formats are read as;
/// ids that name no track are dropped and counted, and groups left with fewer than two
/// members are dropped.
pub fn attach_groups(scene: &mut Scene, groups: &[Vec<String>], report: &mut ImportReport) {
    let mut out = Vec::new();
    for g in groups {
        let mut members = Vec::new();
        for id in g {
            let mut found = tracks_named(scene, id);
            if found.is_empty() && id.bytes().all(|b| b.is_ascii_digit()) {
                found = tracks_named(scene, &format!("{}{id}", crate::scene::PERSON_PREFIX));
            }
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

/// Groups from each person's group name (`group_of`: person id → group name, as a
/// format stores it): by track id, a person's pieces (`ID~2`, ...) in its group, groups
/// of fewer than two dropped. The caller canonicalises the scene.
pub(crate) fn groups_from_names(
    scene: &Scene,
    group_of: &std::collections::HashMap<String, String>,
) -> Vec<Vec<String>> {
    let mut named: std::collections::BTreeMap<&str, Vec<String>> = Default::default();
    for t in &scene.people {
        let mut base = t.id.as_str();
        while !group_of.contains_key(base) {
            match base.rsplit_once('~') {
                Some((b, _)) => base = b,
                None => break,
            }
        }
        if let Some(g) = group_of.get(base).filter(|g| !g.is_empty()) {
            named.entry(g.as_str()).or_default().push(t.id.clone());
        }
    }
    named.into_values().filter(|m| m.len() >= 2).collect()
}

/// Each grouped track's group name, `g1`, `g2`, … in the scene's group order (what the
/// writers store).
pub(crate) fn group_names(scene: &Scene) -> std::collections::HashMap<&str, String> {
    let mut out = std::collections::HashMap::new();
    for (g, members) in scene.groups.iter().enumerate() {
        for m in members {
            out.insert(m.as_str(), format!("g{}", g + 1));
        }
    }
    out
}

/// The ids of the track `id` and of its pieces (`id~2`, ...).
fn tracks_named(scene: &Scene, id: &str) -> Vec<String> {
    let prefix = format!("{id}~");
    scene
        .people
        .iter()
        .filter(|t| t.id == id || t.id.starts_with(&prefix))
        .map(|t| t.id.clone())
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Track, Vec2};

    #[test]
    fn numbers_in_a_group_file_name_the_p_ids_too() {
        let mut s = Scene::new("t", 25.0);
        for id in ["p1", "p2", "p2~2", "p3", "7"] {
            s.people.push(Track {
                id: id.into(),
                start_frame: 0,
                positions: vec![Vec2::ZERO],
                tags: vec![0],
                gaze_deg: None,
            });
        }
        let groups = [
            vec!["1".to_owned(), "2".to_owned()],
            vec!["7".to_owned(), "p3".to_owned(), "9".to_owned()],
        ];
        let mut report = ImportReport::default();
        attach_groups(&mut s, &groups, &mut report);
        let names: Vec<Vec<&str>> = s
            .groups
            .iter()
            .map(|g| g.iter().map(String::as_str).collect())
            .collect();
        assert_eq!(names, [vec!["7", "p3"], vec!["p1", "p2", "p2~2"]]);
        assert_eq!(report.unknown_group_ids, 1, "9 names no one");
    }
}
