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
