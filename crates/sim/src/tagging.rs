//! The frame loop both rule annotators share (the store-front behaviour model in
//! `annotate.rs` and the conventions in `conventions.rs`): every frame someone
//! is present, every person present, in track order, sees the others near them in their
//! own local frame, and the annotator's rule says what they do and at whom.

use crowdfit_traj::{Grid, LocalFrame, NONE, Scene, Vec2};

/// Whom or what a tag is directed at.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Target {
    None,
    /// A track, by index.
    Person(usize),
    /// A POI, by index.
    Poi(usize),
}

/// What one person sees at one frame.
pub(crate) struct View<'a> {
    /// The person's track index and the frame.
    pub i: usize,
    pub f: i64,
    /// The person's local frame (origin at them, +y their heading).
    pub frame: LocalFrame,
    /// Everyone else present in the grid cells within [`NEAR_M`] of them: (track index,
    /// position in the local frame), in the grid's order.
    pub others: &'a [(usize, Vec2)],
}

/// How far the grid is searched for the others, metres.
pub(crate) const NEAR_M: f64 = 3.5;

/// Runs `rule` for every person present at every frame someone is (frames in order,
/// people in track order), each seeing [`View`]; `headings[i][k]` is track `i`'s heading
/// at its frame `k`. Sets each track's tags to the rule's actions and returns every tag's
/// target as a track or POI id.
pub(crate) fn tag_frames(
    scene: &mut Scene,
    headings: &[Vec<Vec2>],
    mut rule: impl FnMut(&Scene, &View<'_>) -> (u16, Target),
) -> Vec<Vec<Option<String>>> {
    let s: &Scene = scene;
    let n = s.people.len();
    let mut tags: Vec<Vec<u16>> = s.people.iter().map(|t| vec![NONE; t.len()]).collect();
    let mut targets: Vec<Vec<Option<String>>> =
        s.people.iter().map(|t| vec![None; t.len()]).collect();
    let mut present: Vec<usize> = Vec::new();
    let mut near = Vec::new();
    let mut others: Vec<(usize, Vec2)> = Vec::new();
    let at = |i: usize, f: i64| -> Option<Vec2> {
        let t = &s.people[i];
        t.index_of(f).map(|k| t.positions[k])
    };
    // Only the frames someone is present (sparse frames cost nothing).
    for f in s.frames() {
        present.clear();
        present.extend((0..n).filter(|&i| s.people[i].index_of(f).is_some()));
        let grid = Grid::new(
            crowdfit_traj::NEIGHBOUR_CELL_M,
            present.iter().filter_map(|&i| at(i, f)),
        );
        for &i in &present {
            let t = &s.people[i];
            let k = (f - t.start_frame) as usize;
            let frame = LocalFrame::new(t.positions[k], headings[i][k]);
            grid.near(frame.origin, NEAR_M, &mut near);
            others.clear();
            others.extend(
                near.iter()
                    .map(|&g| present[g as usize])
                    .filter(|&j| j != i)
                    .filter_map(|j| at(j, f).map(|p| (j, frame.local_from_world(p)))),
            );
            let view = View {
                i,
                f,
                frame,
                others: &others,
            };
            let (action, target) = rule(s, &view);
            tags[i][k] = action;
            targets[i][k] = match target {
                Target::None => None,
                Target::Person(j) => Some(s.people[j].id.clone()),
                Target::Poi(pi) => Some(s.pois[pi].id.clone()),
            };
        }
    }
    for (t, g) in scene.people.iter_mut().zip(tags) {
        t.tags = g;
    }
    targets
}
