//! Inferring companions from motion, for hosts that have no groups: two people are
//! companions once they have walked together — close, at a similar velocity — for a while
//! (`docs/method.md`, "Companions"). The fitter runs it online ([`PairClock`] per pair,
//! updated every [`DetectorParams::every_frames`]); [`infer_pairs`] runs the same rule
//! over a recorded scene, to measure it against human groups.

use std::collections::{BTreeMap, BTreeSet};

use crate::{Grid, Scene, Vec2};

/// The detector's parameters.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct DetectorParams {
    /// Together means at most this far apart, metres.
    pub near_m: f64,
    /// and velocities at most this far apart, m/s (each over the last
    /// [`DetectorParams::velocity_s`]).
    pub speed_diff_mps: f64,
    /// Companions after this long together, seconds.
    pub together_s: f64,
    /// The window velocities are measured over, seconds.
    pub velocity_s: f64,
    /// Below this speed, m/s, a person stands: a pair with someone standing keeps its
    /// clock (strangers waiting side by side are not walking together; companions who stop
    /// stay companions).
    pub moving_mps: f64,
    /// Seconds between two looks at the pairs.
    pub every_s: f64,
}

impl Default for DetectorParams {
    fn default() -> Self {
        // Chosen for the worst of the five ETH/UCY videos with human groups
        // (`docs/results.md`, "Whom").
        Self {
            near_m: 1.2,
            speed_diff_mps: 0.4,
            together_s: 2.0,
            velocity_s: 1.0,
            moving_mps: 0.3,
            every_s: 0.2,
        }
    }
}

impl DetectorParams {
    /// Frames between two looks at `fps` (at least 1).
    pub fn every_frames(&self, fps: f64) -> u32 {
        ((self.every_s * fps).round() as u32).max(1)
    }

    /// Frames together that make companions, at `fps`.
    pub fn need_frames(&self, fps: f64) -> u32 {
        ((self.together_s * fps).round() as u32).max(1)
    }

    /// Frames of the velocity window at `fps` (at least 1).
    pub fn velocity_frames(&self, fps: f64) -> usize {
        ((self.velocity_s * fps).round() as usize).max(1)
    }

    /// Whether two people at `pa`, `pb` moving at `va`, `vb` are together now
    /// (`Some(true)`), apart (`Some(false)`), or one of them stands close by (`None`:
    /// the clock holds).
    pub fn together(&self, pa: Vec2, va: Vec2, pb: Vec2, vb: Vec2) -> Option<bool> {
        if (pa - pb).length() > self.near_m {
            return Some(false);
        }
        if va.length() < self.moving_mps || vb.length() < self.moving_mps {
            return None;
        }
        Some((va - vb).length() <= self.speed_diff_mps)
    }

    /// Checks the parameters are usable.
    pub fn validate(&self) -> Result<(), String> {
        for (name, v) in [
            ("near_m", self.near_m),
            ("speed_diff_mps", self.speed_diff_mps),
            ("together_s", self.together_s),
            ("velocity_s", self.velocity_s),
            ("moving_mps", self.moving_mps),
            ("every_s", self.every_s),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(format!(
                    "the companion detector's {name} must be positive, found {v}"
                ));
            }
        }
        Ok(())
    }
}

/// One pair's time together, in frames: it grows by the frames between two looks while
/// the two are together and falls twice as fast while they are not; the two are
/// companions while it is at least the frames needed.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct PairClock(pub u32);

impl PairClock {
    /// The clock after a look `step` frames after the last one: together
    /// ([`DetectorParams::together`]), apart, or held (`None`).
    pub fn update(self, together: Option<bool>, step: u32, need: u32) -> Self {
        match together {
            // Capped a little over the need, so a long walk is not remembered for ever.
            Some(true) => Self((self.0 + step).min(need + need / 2)),
            Some(false) => Self(self.0.saturating_sub(2 * step)),
            None => self,
        }
    }

    pub fn companions(self, need: u32) -> bool {
        self.0 >= need
    }
}

/// A track's velocity at its index `k`, causal: over the last `w` frames (fewer at its
/// start; zero at its first frame).
pub fn velocity_at(positions: &[Vec2], k: usize, w: usize, fps: f64) -> Vec2 {
    let back = w.min(k);
    if back == 0 {
        return Vec2::ZERO;
    }
    (positions[k] - positions[k - back]) * (fps / back as f64)
}

/// The pairs of tracks (indices, the smaller first) that the detector makes companions
/// at some frame of `s`, looking every [`DetectorParams::every_frames`] frames.
pub fn infer_pairs(s: &Scene, p: &DetectorParams) -> BTreeSet<(usize, usize)> {
    let every = p.every_frames(s.fps);
    let need = p.need_frames(s.fps);
    let w = p.velocity_frames(s.fps);
    let mut clocks: BTreeMap<(usize, usize), PairClock> = BTreeMap::new();
    let mut out = BTreeSet::new();
    let frames = s.frames();
    let Some(&first) = frames.first() else {
        return out;
    };
    let mut near = Vec::new();
    for &f in &frames {
        if (f - first).rem_euclid(i64::from(every)) != 0 {
            continue;
        }
        let present: Vec<(usize, Vec2, Vec2)> = s
            .people
            .iter()
            .enumerate()
            .filter_map(|(i, t)| {
                let k = t.index_of(f)?;
                Some((i, t.positions[k], velocity_at(&t.positions, k, w, s.fps)))
            })
            .collect();
        let grid = Grid::new(crate::NEIGHBOUR_CELL_M, present.iter().map(|x| x.1));
        let mut seen = BTreeSet::new();
        for &(i, pi, vi) in &present {
            grid.near(pi, p.near_m, &mut near);
            for &g in &near {
                let (j, pj, vj) = present[g as usize];
                if j <= i {
                    continue;
                }
                let key = (i, j);
                let c = clocks.entry(key).or_default();
                *c = c.update(p.together(pi, vi, pj, vj), every, need);
                seen.insert(key);
                if c.companions(need) {
                    out.insert(key);
                }
            }
        }
        // Pairs not near each other this look are apart.
        clocks.retain(|k, c| {
            if !seen.contains(k) {
                *c = c.update(Some(false), every, need);
            }
            c.0 > 0
        });
    }
    out
}

/// Precision, recall and F1 of inferred pairs against the scene's groups: a true pair is
/// two members of one group present at some frame together.
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize)]
pub struct PairScore {
    pub true_pairs: usize,
    pub inferred: usize,
    pub correct: usize,
}

impl PairScore {
    pub fn precision(&self) -> f64 {
        if self.inferred == 0 {
            0.0
        } else {
            self.correct as f64 / self.inferred as f64
        }
    }

    pub fn recall(&self) -> f64 {
        if self.true_pairs == 0 {
            0.0
        } else {
            self.correct as f64 / self.true_pairs as f64
        }
    }

    pub fn f1(&self) -> f64 {
        let (p, r) = (self.precision(), self.recall());
        if p + r == 0.0 {
            0.0
        } else {
            2.0 * p * r / (p + r)
        }
    }
}

/// The pairs of members of one of `s`'s groups that are present together at some frame.
pub fn true_pairs(s: &Scene) -> BTreeSet<(usize, usize)> {
    let index: BTreeMap<&str, usize> = s
        .people
        .iter()
        .enumerate()
        .map(|(i, t)| (t.id.as_str(), i))
        .collect();
    let mut out = BTreeSet::new();
    for g in &s.groups {
        let members: Vec<usize> = g
            .iter()
            .filter_map(|id| index.get(id.as_str()).copied())
            .collect();
        for (x, &a) in members.iter().enumerate() {
            for &b in &members[x + 1..] {
                let (ta, tb) = (&s.people[a], &s.people[b]);
                let overlap = ta.start_frame.max(tb.start_frame)
                    < (ta.start_frame + ta.len() as i64).min(tb.start_frame + tb.len() as i64);
                if overlap && a != b {
                    out.insert((a.min(b), a.max(b)));
                }
            }
        }
    }
    out
}

/// [`infer_pairs`] scored against [`true_pairs`].
pub fn score_pairs(s: &Scene, p: &DetectorParams) -> PairScore {
    let truth = true_pairs(s);
    let found = infer_pairs(s, p);
    PairScore {
        true_pairs: truth.len(),
        inferred: found.len(),
        correct: found.intersection(&truth).count(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Track;

    fn walker(id: &str, y: f64, vx: f64, frames: usize) -> Track {
        Track {
            id: id.into(),
            start_frame: 0,
            positions: (0..frames)
                .map(|i| Vec2::new(vx * i as f64 / 25.0, y))
                .collect(),
            tags: vec![0; frames],
            gaze_deg: None,
        }
    }

    #[test]
    fn walking_together_for_a_while_makes_companions_and_passing_does_not() {
        let mut s = Scene::new("t", 25.0);
        // a and b walk side by side; c walks as close but the other way; d walks with a
        // for one second only, then stops.
        s.people.push(walker("a", 0.0, 1.2, 200));
        s.people.push(walker("b", 0.7, 1.2, 200));
        s.people.push(walker("c", -0.7, -1.2, 200));
        s.people.push(walker("d", 1.0, 1.2, 25));
        // e and f stand side by side for the whole time, strangers.
        s.people.push(walker("e", 5.0, 0.0, 200));
        s.people.push(walker("f", 5.6, 0.0, 200));
        s.groups = vec![vec!["a".into(), "b".into()], vec!["c".into(), "d".into()]];
        let p = DetectorParams::default();
        let pairs = infer_pairs(&s, &p);
        assert_eq!(pairs, BTreeSet::from([(0, 1)]));
        let sc = score_pairs(&s, &p);
        // c and d are a group (and present together), never together: a miss.
        assert_eq!((sc.true_pairs, sc.inferred, sc.correct), (2, 1, 1));
        assert_eq!(sc.precision(), 1.0);
        assert_eq!(sc.recall(), 0.5);
    }

    #[test]
    fn a_pair_clock_needs_the_time_and_forgets_twice_as_fast() {
        let need = 50;
        let mut c = PairClock::default();
        for _ in 0..9 {
            c = c.update(Some(true), 5, need);
        }
        assert!(!c.companions(need));
        c = c.update(None, 5, need);
        assert!(!c.companions(need));
        c = c.update(Some(true), 5, need);
        assert!(c.companions(need));
        c = c.update(Some(false), 5, need);
        assert!(!c.companions(need));
        assert_eq!(c.0, 40);
    }
}
