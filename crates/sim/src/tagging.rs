//! The frame loop both rule annotators share (the store-front behaviour model in
//! `annotate.rs` and the conventions in `conventions.rs`): every frame someone
//! is present, every person present, in track order, sees the others near them in their
//! own local frame, and the annotator's rule says what they do and at whom.

use crowdfit_traj::{Grid, LocalFrame, NONE, Scene, Vec2};

use crate::Rng;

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

/// What one person is doing under a rule annotator: the action under way (or [`NONE`]),
/// its frames left and target, and the cooldown after one ends. Both annotators run the
/// same skeleton on it each frame: [`Doing::keep_or_end`], then, when
/// [`Doing::may_start`], [`Doing::start`] among the actions whose stimulus is there.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Doing {
    pub action: u16,
    pub left: u32,
    pub target: Target,
    pub cooldown: u32,
}

impl Doing {
    /// Doing nothing, not cooling down.
    pub const IDLE: Doing = Doing {
        action: NONE,
        left: 0,
        target: Target::None,
        cooldown: 0,
    };

    /// The action under way continues while `still` (its stimulus is where it was) and
    /// it has frames left; otherwise it ends and `cooldown` frames pass before another.
    pub fn keep_or_end(&mut self, still: bool, cooldown: u32) {
        if self.action == NONE {
            return;
        }
        if still && self.left > 0 {
            self.left -= 1;
        } else {
            self.action = NONE;
            self.target = Target::None;
            self.cooldown = cooldown;
        }
    }

    /// Whether an action may start this frame: idle and cooled down. A frame of the
    /// cooldown passes when it is not.
    pub fn may_start(&mut self) -> bool {
        if self.action != NONE {
            return false;
        }
        if self.cooldown > 0 {
            self.cooldown -= 1;
            return false;
        }
        true
    }

    /// Competing hazards over one frame of `dt` seconds: `options` are (action, its rule,
    /// target), `rate` a rule's starts per second; at most one starts, with a length of
    /// `frames(rng, rule)` frames (at least 1). Returns the target of the one started.
    pub fn start<R: Copy>(
        &mut self,
        rng: &mut Rng,
        dt: f64,
        options: &[(u16, R, Target)],
        rate: impl Fn(&R) -> f64,
        frames: impl FnOnce(&mut Rng, &R) -> u32,
    ) -> Option<Target> {
        let total: f64 = options.iter().map(|o| rate(&o.1)).sum();
        if !(total > 0.0 && rng.chance(1.0 - (-total * dt).exp())) {
            return None;
        }
        let mut pick = rng.f64() * total;
        for &(a, r, target) in options {
            if pick < rate(&r) {
                self.action = a;
                self.target = target;
                self.left = frames(rng, &r).saturating_sub(1);
                return Some(target);
            }
            pick -= rate(&r);
        }
        None
    }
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
