//! The scene model: tracks, POIs, groups, the action set, and per-action statistics.

use std::collections::BTreeMap;

use crowdfit_artifact::{ArtifactKind, Body};
use serde::{Deserialize, Serialize};

use crate::{ActionSet, NONE, Vec2};

/// One person's track: a position and an action tag for every frame from `start_frame`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Track {
    pub id: String,
    pub start_frame: i64,
    pub positions: Vec<Vec2>,
    pub tags: Vec<u16>,
    /// Optional per-frame gaze in degrees counter-clockwise from +y, wrapped to
    /// (-180, 180]. Kept from UCY files; it is not an annotation.
    pub gaze_deg: Option<Vec<f32>>,
}

impl Track {
    /// Number of frames.
    pub fn len(&self) -> usize {
        self.positions.len()
    }

    /// True for a track of no frames.
    pub fn is_empty(&self) -> bool {
        self.positions.is_empty()
    }

    /// One past the last frame.
    pub fn end_frame(&self) -> i64 {
        self.start_frame + self.positions.len() as i64
    }

    /// Index of `frame` in this track, if present.
    pub fn index_of(&self, frame: i64) -> Option<usize> {
        (frame >= self.start_frame && frame < self.end_frame())
            .then(|| (frame - self.start_frame) as usize)
    }

    /// True when the track covers every frame of `[from, to]`.
    pub fn covers(&self, from: i64, to: i64) -> bool {
        from >= self.start_frame && to < self.end_frame()
    }
}

/// A static point of influence (POI).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Poi {
    pub id: String,
    pub pos: Vec2,
}

/// The letter put before a numbered person's id (`12` becomes `p12`).
pub const PERSON_PREFIX: char = 'p';

/// What was seen or simulated.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Scene {
    /// A short name (usually the input file's stem).
    pub name: String,
    /// Frames per second.
    pub fps: f64,
    pub actions: ActionSet,
    pub people: Vec<Track>,
    pub pois: Vec<Poi>,
    /// Groups of people walking together, by track id.
    pub groups: Vec<Vec<String>>,
}

impl Scene {
    /// Every frame-to-frame speed in m/s, track by track.
    pub fn frame_speeds(&self) -> impl Iterator<Item = f64> + '_ {
        self.people.iter().flat_map(move |t| {
            t.positions
                .windows(2)
                .map(move |w| (w[1] - w[0]).length() * self.fps)
        })
    }

    /// Gives every person whose id is a number (as the formats that number people write
    /// them: vsp, obsmat, TrajNet++, JuPedSim, Vadere) the id `p<N>`, pieces `N~k` becoming
    /// `p<N>~k`, in the groups too, so that a table reader that guesses types reads ids as
    /// text (a `target` column with gaps is otherwise read as floats, `3.0`, and no longer
    /// matches `id`). The scene is left in canonical order.
    pub fn name_numbered_people(&mut self) {
        let rename = |id: &mut String| {
            let head = id.split('~').next().unwrap_or("");
            let digits = head.strip_prefix('-').unwrap_or(head);
            if !digits.is_empty() && digits.bytes().all(|b| b.is_ascii_digit()) {
                id.insert(0, PERSON_PREFIX);
            }
        };
        for t in &mut self.people {
            rename(&mut t.id);
        }
        for g in &mut self.groups {
            for id in g {
                rename(id);
            }
        }
        self.canonicalize();
    }

    /// An empty scene.
    pub fn new(name: &str, fps: f64) -> Self {
        Self {
            name: name.to_owned(),
            fps,
            actions: ActionSet::new(),
            people: Vec::new(),
            pois: Vec::new(),
            groups: Vec::new(),
        }
    }

    /// First frame and one past the last frame of any track (`(0, 0)` when empty).
    pub fn frame_range(&self) -> (i64, i64) {
        let lo = self.people.iter().map(|t| t.start_frame).min();
        let hi = self.people.iter().map(Track::end_frame).max();
        (lo.unwrap_or(0), hi.unwrap_or(0))
    }

    /// Every frame at which some track is present, ascending: as long as the union of the
    /// tracks, not the span between the first and last frame (so sparse frames cost
    /// nothing). Within a track, its frames are consecutive entries.
    pub fn frames(&self) -> Vec<i64> {
        let mut spans: Vec<(i64, i64)> = self
            .people
            .iter()
            .filter(|t| !t.is_empty())
            .map(|t| (t.start_frame, t.start_frame + t.len() as i64))
            .collect();
        spans.sort_unstable();
        let mut out = Vec::new();
        let mut upto = i64::MIN;
        for (a, b) in spans {
            out.extend(a.max(upto)..b);
            upto = upto.max(b);
        }
        out
    }

    /// Puts the scene in canonical order: tracks by (start frame, id), POIs and groups by
    /// id, and the action set reduced to the used names in sorted order after `none`
    /// (tags renumbered). Readers return canonical scenes, so equal content compares equal.
    pub fn canonicalize(&mut self) {
        let mut used: Vec<bool> = vec![false; self.actions.len()];
        for t in &self.people {
            for &g in &t.tags {
                if let Some(u) = used.get_mut(g as usize) {
                    *u = true;
                }
            }
        }
        let mut names: Vec<&str> = (1..self.actions.len())
            .filter(|&i| used[i])
            .map(|i| self.actions.name(i as u16))
            .collect();
        names.sort_unstable();
        let new_set = ActionSet::from_names(&names);
        let remap: Vec<u16> = (0..self.actions.len())
            .map(|i| new_set.id(self.actions.name(i as u16)).unwrap_or(NONE))
            .collect();
        for t in &mut self.people {
            for g in &mut t.tags {
                *g = remap.get(*g as usize).copied().unwrap_or(NONE);
            }
        }
        self.actions = new_set;
        self.people
            .sort_by(|a, b| (a.start_frame, &a.id).cmp(&(b.start_frame, &b.id)));
        self.pois.sort_by(|a, b| a.id.cmp(&b.id));
        for g in &mut self.groups {
            g.sort();
        }
        self.groups.sort();
    }

    /// Group index of every grouped track id.
    pub fn group_index(&self) -> BTreeMap<&str, usize> {
        let mut m = BTreeMap::new();
        for (gi, g) in self.groups.iter().enumerate() {
            for id in g {
                m.insert(id.as_str(), gi);
            }
        }
        m
    }

    /// Per-action instance counts and lengths (runs of one tag within a track).
    pub fn action_stats(&self) -> ActionStats {
        ActionStats::of_tracks(
            self.actions.clone(),
            self.people.iter().map(|t| &t.tags[..]),
        )
    }
}

/// Instances (maximal runs of one tag in one track) and their lengths, per action.
#[derive(Debug, Clone, PartialEq)]
pub struct ActionStats {
    pub actions: ActionSet,
    /// Per action id: number of instances.
    pub instances: Vec<u64>,
    /// Per action id: total frames.
    pub frames: Vec<u64>,
}

impl ActionStats {
    /// Stats of tag sequences (one per track).
    pub fn of_tracks<'a>(actions: ActionSet, tracks: impl Iterator<Item = &'a [u16]>) -> Self {
        let n = actions.len();
        let mut instances = vec![0u64; n];
        let mut frames = vec![0u64; n];
        for tags in tracks {
            let mut prev: Option<u16> = None;
            for &g in tags {
                let gi = (g as usize).min(n.saturating_sub(1));
                frames[gi] += 1;
                if prev != Some(g) {
                    instances[gi] += 1;
                }
                prev = Some(g);
            }
        }
        Self {
            actions,
            instances,
            frames,
        }
    }

    /// Mean instance length in frames (0 when there is none).
    pub fn mean_len(&self, id: u16) -> f64 {
        let i = id as usize;
        if self.instances[i] == 0 {
            0.0
        } else {
            self.frames[i] as f64 / self.instances[i] as f64
        }
    }

    /// Instances of all actions but `none`.
    pub fn total_action_instances(&self) -> u64 {
        self.instances.iter().skip(1).sum()
    }

    /// Share (0..1) of all non-`none` instances that are of action `id`.
    pub fn share(&self, id: u16) -> f64 {
        let total = self.total_action_instances();
        if total == 0 || id == NONE {
            0.0
        } else {
            self.instances[id as usize] as f64 / total as f64
        }
    }
}

/// What an import did to its input, for the user to read.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct ImportReport {
    /// Data rows or control points read.
    pub rows: u64,
    /// Gaps inside a track filled by interpolation, and the frames they added.
    pub gaps_interpolated: u64,
    pub frames_interpolated: u64,
    /// Gaps longer than the limit, at which a track was split in two.
    pub tracks_split: u64,
    /// Group members that name no track, dropped.
    pub unknown_group_ids: u64,
    /// Lines of sections that were skipped (e.g. the obstacles of `students003.vsp`).
    pub lines_skipped: u64,
}

impl std::fmt::Display for ImportReport {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{} rows; {} gaps interpolated ({} frames); {} tracks split at long gaps; {} unknown group ids dropped; {} lines skipped",
            self.rows,
            self.gaps_interpolated,
            self.frames_interpolated,
            self.tracks_split,
            self.unknown_group_ids,
            self.lines_skipped
        )
    }
}

/// The `scene` artifact: an imported scene with its import report.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SceneBody {
    pub scene: Scene,
    pub report: ImportReport,
}

impl Body for SceneBody {
    const KIND: ArtifactKind = ArtifactKind {
        magic: *b"CFSC",
        name: "scene",
        // 2: people numbered by their source are named `p<N>`.
        schema_version: 2,
        remake: "crowdfit import --format FORMAT INPUT --out scene.bin",
    };
}

#[cfg(test)]
mod tests {
    use super::*;

    fn track(id: &str, start: i64, tags: &[u16]) -> Track {
        Track {
            id: id.into(),
            start_frame: start,
            positions: vec![Vec2::ZERO; tags.len()],
            tags: tags.to_vec(),
            gaze_deg: None,
        }
    }

    #[test]
    fn numbered_people_get_names() {
        let mut s = Scene::new("t", 25.0);
        for id in ["10", "10~2", "9", "-3", "ann", "p7", "3b"] {
            s.people.push(track(id, 0, &[0]));
        }
        s.groups = vec![
            vec!["10".into(), "ann".into()],
            vec!["9".into(), "10~2".into()],
        ];
        s.canonicalize();
        s.name_numbered_people();
        let mut ids: Vec<&str> = s.people.iter().map(|t| t.id.as_str()).collect();
        let canonical = ids.clone();
        ids.sort_unstable();
        assert_eq!(ids, ["3b", "ann", "p-3", "p10", "p10~2", "p7", "p9"]);
        assert_eq!(canonical, ids, "left in canonical order");
        let groups: Vec<Vec<&str>> = s
            .groups
            .iter()
            .map(|g| g.iter().map(String::as_str).collect())
            .collect();
        assert_eq!(groups, [vec!["ann", "p10"], vec!["p10~2", "p9"]]);
    }

    #[test]
    fn stats_count_runs() {
        let mut s = Scene::new("t", 25.0);
        s.actions = ActionSet::from_names(&["phone", "talk_left"]);
        s.people.push(track("a", 0, &[0, 1, 1, 1, 0, 2, 2, 1]));
        s.people.push(track("b", 0, &[1, 1]));
        let st = s.action_stats();
        assert_eq!(st.instances, vec![2, 3, 1]);
        assert_eq!(st.frames, vec![2, 6, 2]);
        assert!((st.mean_len(1) - 2.0).abs() < 1e-12);
        assert!((st.share(2) - 0.25).abs() < 1e-12);
    }

    #[test]
    fn canonicalize_sorts_and_renumbers() {
        let mut s = Scene::new("t", 25.0);
        s.actions = ActionSet::from_names(&["zz", "unused", "aa"]);
        s.people.push(track("b", 5, &[1, 3]));
        s.people.push(track("a", 5, &[0]));
        s.canonicalize();
        assert_eq!(s.actions.names(), &["none", "aa", "zz"]);
        assert_eq!(s.people[0].id, "a");
        assert_eq!(s.people[1].tags, vec![2, 1]);
    }
}
