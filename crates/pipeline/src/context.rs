//! *When*, measured: the share of person-frames in each action (`none` included) within
//! stimulus contexts computed from positions alone, and the distance between the truth's
//! and a fit's shares per context (`docs/results.md`, "Learning when").
//!
//! A fit can match the overall action mix and still act at the wrong moments; split by
//! context it cannot. The contexts, judged in the subject's local frame with the centred
//! heading of the recorded path (as the thin-air test), in this order of precedence:
//! - **beside someone**: another person 0.25–1.6 m to the side and within 1 m along the
//!   heading;
//! - **POI ahead**: a point of interest inside the region of influence;
//! - **alone**: nobody within 2.5 m;
//! - **other**: the rest (people near, none beside).

use crowdfit_traj::{Grid, HeadingParams, LocalFrame, NEIGHBOUR_CELL_M, Scene, Vec2};

/// The contexts, in order of precedence.
pub const CONTEXTS: [&str; 4] = ["beside someone", "POI ahead", "alone", "other"];

/// A short name of each context (CSV columns, plots).
pub const CONTEXT_KEYS: [&str; 4] = ["beside", "poi", "alone", "other"];

/// Beside: this far to the side, metres.
const BESIDE_SIDE_M: (f64, f64) = (0.25, 1.6);
/// Beside: at most this far ahead or behind, metres.
const BESIDE_ALONG_M: f64 = 1.0;
/// Alone: nobody nearer, metres.
const ALONE_M: f64 = 2.5;
/// The region of influence's semi-axes (across, along), metres.
const REGION_M: (f64, f64) = (1.75, 3.5);

/// Person-frames per context and action.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ContextFrames {
    /// Per action name (`none` first), frames in each context.
    pub by_action: Vec<(String, [u64; 4])>,
}

impl ContextFrames {
    /// Counts `s`'s person-frames.
    pub fn of(s: &Scene) -> Self {
        let ctx = classify(s);
        let mut by_action: Vec<(String, [u64; 4])> = s
            .actions
            .names()
            .iter()
            .map(|n| (n.clone(), [0; 4]))
            .collect();
        for (t, cs) in s.people.iter().zip(&ctx) {
            for (&tag, &c) in t.tags.iter().zip(cs) {
                if let Some(row) = by_action.get_mut(tag as usize) {
                    row.1[c as usize] += 1;
                }
            }
        }
        Self { by_action }
    }

    /// Several files' counts together (actions matched by name).
    pub fn pooled<'a>(parts: impl IntoIterator<Item = &'a ContextFrames>) -> Self {
        let mut out = Self::default();
        for p in parts {
            for (n, f) in &p.by_action {
                match out.by_action.iter_mut().find(|(m, _)| m == n) {
                    Some((_, g)) => g.iter_mut().zip(f).for_each(|(a, b)| *a += b),
                    None => out.by_action.push((n.clone(), *f)),
                }
            }
        }
        out
    }

    /// Frames in context `c`.
    pub fn frames(&self, c: usize) -> u64 {
        self.by_action.iter().map(|(_, f)| f[c]).sum()
    }

    /// Share of context `c`'s frames in `action` (0 when the context is empty).
    pub fn share(&self, action: &str, c: usize) -> f64 {
        let total = self.frames(c);
        if total == 0 {
            return 0.0;
        }
        self.by_action
            .iter()
            .find(|(n, _)| n == action)
            .map_or(0.0, |(_, f)| f[c] as f64 / total as f64)
    }
}

/// One context's figures for a fit against the truth.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ContextRow {
    /// The truth's person-frames in the context.
    pub frames: u64,
    /// TV distance between the truth's and the fit's per-frame action shares there.
    pub tv: f64,
    /// Share of the context's frames in `none`: the truth's and the fit's.
    pub none_truth: f64,
    pub none_fitted: f64,
}

/// A fit's context figures against the truth.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ContextSummary {
    /// Σ over contexts of (the context's share of the truth's frames) × its TV.
    pub tv: f64,
    /// Per context of [`CONTEXTS`].
    pub rows: Vec<ContextRow>,
}

impl ContextSummary {
    /// The largest |none share of the fit − the truth's| over the contexts that hold
    /// frames, in share (0..1).
    pub fn worst_none_gap(&self) -> f64 {
        self.rows
            .iter()
            .filter(|r| r.frames > 0)
            .map(|r| (r.none_fitted - r.none_truth).abs())
            .fold(0.0, f64::max)
    }
}

/// The context figures of `fitted` against `truth`.
pub fn context_summary(truth: &ContextFrames, fitted: &ContextFrames) -> ContextSummary {
    let mut names: Vec<&str> = truth.by_action.iter().map(|(n, _)| n.as_str()).collect();
    for (n, _) in &fitted.by_action {
        if !names.contains(&n.as_str()) {
            names.push(n);
        }
    }
    let total: u64 = (0..CONTEXTS.len()).map(|c| truth.frames(c)).sum();
    let none = crowdfit_traj::ActionSet::new()
        .name(crowdfit_traj::NONE)
        .to_owned();
    let rows: Vec<ContextRow> = (0..CONTEXTS.len())
        .map(|c| ContextRow {
            frames: truth.frames(c),
            tv: 0.5
                * names
                    .iter()
                    .map(|n| (truth.share(n, c) - fitted.share(n, c)).abs())
                    .sum::<f64>(),
            none_truth: truth.share(&none, c),
            none_fitted: fitted.share(&none, c),
        })
        .collect();
    let tv = if total == 0 {
        0.0
    } else {
        rows.iter()
            .map(|r| r.frames as f64 / total as f64 * r.tv)
            .sum()
    };
    ContextSummary { tv, rows }
}

/// Per track and frame, the index in [`CONTEXTS`] of the person's context.
pub fn classify(s: &Scene) -> Vec<Vec<u8>> {
    let hp = HeadingParams::default();
    let heads: Vec<Vec<Vec2>> = s
        .people
        .iter()
        .map(|t| hp.centred_track(&t.positions, s.fps))
        .collect();
    let mut out: Vec<Vec<u8>> = s.people.iter().map(|t| vec![3; t.len()]).collect();
    // Who is present at each frame, as (track, index), frames in order (a track's frames
    // are consecutive entries of `frames`).
    let frames = s.frames();
    let mut present: Vec<Vec<(u32, u32)>> = vec![Vec::new(); frames.len()];
    for (ti, t) in s.people.iter().enumerate() {
        let first = frames.partition_point(|&f| f < t.start_frame);
        for k in 0..t.len() {
            present[first + k].push((ti as u32, k as u32));
        }
    }
    let mut near = Vec::new();
    let reach = BESIDE_SIDE_M.1.hypot(BESIDE_ALONG_M).max(ALONE_M);
    for here in &present {
        let pos = |&(t, k): &(u32, u32)| s.people[t as usize].positions[k as usize];
        let grid = Grid::new(NEIGHBOUR_CELL_M, here.iter().map(pos));
        for (i, me) in here.iter().enumerate() {
            let p = pos(me);
            let frame = LocalFrame::new(p, heads[me.0 as usize][me.1 as usize]);
            grid.near(p, reach, &mut near);
            let (mut beside, mut close) = (false, false);
            for &j in &near {
                if j as usize == i {
                    continue;
                }
                let l = frame.local_from_world(pos(&here[j as usize]));
                let side = l.x.abs();
                beside |= (BESIDE_SIDE_M.0..=BESIDE_SIDE_M.1).contains(&side)
                    && l.y.abs() <= BESIDE_ALONG_M;
                close |= l.length() < ALONE_M;
            }
            let poi = s.pois.iter().any(|q| {
                let l = frame.local_from_world(q.pos);
                (l.x / REGION_M.0).powi(2) + (l.y / REGION_M.1).powi(2) <= 1.0
            });
            out[me.0 as usize][me.1 as usize] = if beside {
                0
            } else if poi {
                1
            } else if !close {
                2
            } else {
                3
            };
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crowdfit_traj::{ActionSet, Poi, Track};

    fn walk(id: &str, x0: f64, y: f64, tag: u16) -> Track {
        Track {
            id: id.into(),
            start_frame: 0,
            positions: (0..10)
                .map(|i| Vec2::new(x0 + 0.05 * i as f64, y))
                .collect(),
            tags: vec![tag; 10],
            gaze_deg: None,
        }
    }

    #[test]
    fn contexts_follow_positions_and_the_tv_weights_them_by_frames() {
        let mut s = Scene::new("t", 25.0);
        s.actions = ActionSet::from_names(&["talk_left", "phone"]);
        // a and b walk side by side (0.8 m apart), c far away, d 2 m behind a.
        s.people.push(walk("a", 0.0, 0.0, 1));
        s.people.push(walk("b", 0.0, 0.8, 0));
        s.people.push(walk("c", 50.0, 0.0, 2));
        s.people.push(walk("d", -2.0, 0.0, 0));
        s.people.push(walk("e", 100.0, 0.0, 2));
        s.pois.push(Poi {
            id: "w".into(),
            pos: Vec2::new(52.0, 0.5),
        });
        let c = classify(&s);
        assert_eq!(c[0], vec![0; 10]); // beside b
        assert_eq!(c[1], vec![0; 10]); // beside a
        assert_eq!(c[2], vec![1; 10]); // the window ahead
        assert_eq!(c[3], vec![3; 10]); // a is 2 m ahead: not alone, not beside
        assert_eq!(c[4], vec![2; 10]); // nobody near
        let truth = ContextFrames::of(&s);
        assert_eq!(truth.frames(0), 20);
        assert!((truth.share("talk_left", 0) - 0.5).abs() < 1e-12);
        // A fit that talks in c's frames instead of a's: TV 0.5 beside and 1 at the POI.
        let mut fit = s.clone();
        fit.people[0].tags = vec![0; 10];
        fit.people[2].tags = vec![1; 10];
        let f = ContextFrames::of(&fit);
        let x = context_summary(&truth, &f);
        assert!((x.rows[0].tv - 0.5).abs() < 1e-12);
        assert!((x.rows[1].tv - 1.0).abs() < 1e-12);
        assert_eq!((x.rows[2].frames, x.rows[2].tv), (10, 0.0));
        assert!((x.tv - (20.0 * 0.5 + 10.0 * 1.0) / 50.0).abs() < 1e-12);
        assert!((x.rows[0].none_truth - 0.5).abs() < 1e-12 && x.rows[0].none_fitted == 1.0);
        assert!((x.worst_none_gap() - 0.5).abs() < 1e-12);
        // Against itself: zero everywhere.
        assert_eq!(context_summary(&truth, &truth).tv, 0.0);
    }
}
