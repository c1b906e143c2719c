//! Headings and the subject's local frame, shared by example extraction and the runtime.
//!
//! The heading at frame t is the direction of the displacement over the last
//! `window_frames` frames (a causal smoothed velocity). When that displacement is slower
//! than `min_speed_mps`, the person is standing and keeps the last heading it had. The
//! rule is causal so that a live agent (which has no future) gets exactly the heading a
//! recorded person would. A recorded track that starts standing takes the first heading it
//! later shows (there is nothing better to back-fill with); one that never moves faces +y.

use serde::{Deserialize, Serialize};

use crate::Vec2;

/// Parameters of the heading rule.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct HeadingParams {
    /// Frames of displacement the velocity is measured over.
    pub window_frames: usize,
    /// Below this speed a person counts as standing and keeps its heading.
    pub min_speed_mps: f64,
}

impl Default for HeadingParams {
    fn default() -> Self {
        Self {
            window_frames: 6,
            min_speed_mps: 0.2,
        }
    }
}

impl HeadingParams {
    /// The heading after `window` (positions oldest first, the last at t), given the
    /// heading held before. `None` when standing and nothing was held.
    pub fn step(&self, window: &[Vec2], fps: f64, prev: Option<Vec2>) -> Option<Vec2> {
        self.step_at(window.len(), |i| window[i], fps, prev)
    }

    /// [`HeadingParams::step`] over a window of `n` positions read by `at` (oldest first),
    /// for a history kept in a ring.
    pub fn step_at(
        &self,
        n: usize,
        at: impl Fn(usize) -> Vec2,
        fps: f64,
        prev: Option<Vec2>,
    ) -> Option<Vec2> {
        if n < 2 {
            return prev;
        }
        let span = (n - 1).min(self.window_frames.max(1));
        let disp = at(n - 1) - at(n - 1 - span);
        let min_disp = self.min_speed_mps * span as f64 / fps;
        if disp.length() >= min_disp && disp.length() > 0.0 {
            Some(disp.normalize())
        } else {
            prev
        }
    }

    /// Headings of a whole recorded track, one per position.
    pub fn track(&self, positions: &[Vec2], fps: f64) -> Vec<Vec2> {
        let w = self.window_frames.max(1);
        let mut out: Vec<Option<Vec2>> = Vec::with_capacity(positions.len());
        let mut prev = None;
        for t in 0..positions.len() {
            let lo = t.saturating_sub(w);
            prev = self.step(&positions[lo..=t], fps, prev);
            out.push(prev);
        }
        let first = out.iter().flatten().next().copied().unwrap_or(Vec2::Y);
        out.into_iter().map(|h| h.unwrap_or(first)).collect()
    }

    /// Centred headings of a whole recorded track: the direction of the displacement from
    /// `window_frames / 2` frames before to as many after (fewer at the ends), held while
    /// standing like [`HeadingParams::track`]. For judging a recorded path, whose future
    /// is known: it does not lag behind a turn as the causal rule does.
    pub fn centred_track(&self, positions: &[Vec2], fps: f64) -> Vec<Vec2> {
        let half = (self.window_frames / 2).max(1);
        let n = positions.len();
        let mut out: Vec<Option<Vec2>> = Vec::with_capacity(n);
        let mut prev = None;
        for t in 0..n {
            let lo = t.saturating_sub(half);
            let hi = (t + half).min(n.saturating_sub(1));
            let disp = positions[hi] - positions[lo];
            let span = (hi - lo) as f64;
            let min_disp = self.min_speed_mps * span / fps;
            if span > 0.0 && disp.length() >= min_disp && disp.length() > 0.0 {
                prev = Some(disp.normalize());
            }
            out.push(prev);
        }
        let first = out.iter().flatten().next().copied().unwrap_or(Vec2::Y);
        out.into_iter().map(|h| h.unwrap_or(first)).collect()
    }
}

/// The local frame of a subject at one frame: origin at its position, +y along its
/// heading, +x to its right.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LocalFrame {
    pub origin: Vec2,
    /// Unit heading (+y of the local frame).
    pub forward: Vec2,
}

impl LocalFrame {
    /// A frame at `origin` facing `heading` (normalised here; a zero heading faces +y).
    pub fn new(origin: Vec2, heading: Vec2) -> Self {
        let forward = heading.try_normalize().unwrap_or(Vec2::Y);
        Self { origin, forward }
    }

    /// The unit vector to the subject's right (+x of the local frame).
    pub fn right(&self) -> Vec2 {
        Vec2::new(self.forward.y, -self.forward.x)
    }

    /// World point to local coordinates.
    pub fn local_from_world(&self, p: Vec2) -> Vec2 {
        let d = p - self.origin;
        Vec2::new(d.dot(self.right()), d.dot(self.forward))
    }

    /// Local coordinates to a world point.
    pub fn world_from_local(&self, l: Vec2) -> Vec2 {
        self.origin + self.right() * l.x + self.forward * l.y
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn left_neighbour_has_negative_x() {
        // Walking east (+x world); someone north of us is on our left.
        let f = LocalFrame::new(Vec2::new(1.0, 1.0), Vec2::new(2.0, 0.0));
        let l = f.local_from_world(Vec2::new(1.0, 1.8));
        assert!((l.x + 0.8).abs() < 1e-12 && l.y.abs() < 1e-12, "{l}");
        let ahead = f.local_from_world(Vec2::new(3.0, 1.0));
        assert!((ahead.y - 2.0).abs() < 1e-12 && ahead.x.abs() < 1e-12);
        let back = f.world_from_local(l);
        assert!((back - Vec2::new(1.0, 1.8)).length() < 1e-12);
    }

    #[test]
    fn centred_heading_turns_with_the_path_not_after_it() {
        let p = HeadingParams::default();
        // East for 20 frames, then north for 20, at 1.25 m/s.
        let mut pos: Vec<Vec2> = (0..20).map(|i| Vec2::new(0.05 * i as f64, 0.0)).collect();
        let corner = pos[19];
        pos.extend((1..=20).map(|i| corner + Vec2::new(0.0, 0.05 * i as f64)));
        let causal = p.track(&pos, 25.0);
        let centred = p.centred_track(&pos, 25.0);
        // Four frames after the corner the causal heading still points mostly east; the
        // centred one points north.
        assert!(causal[23].x > 0.3, "{}", causal[23]);
        assert!((centred[23] - Vec2::Y).length() < 1e-9, "{}", centred[23]);
        assert!((centred[5] - Vec2::X).length() < 1e-9);
        assert!(
            (centred[39] - Vec2::Y).length() < 1e-9,
            "the end uses what is left"
        );
    }

    #[test]
    fn standing_keeps_last_heading_and_start_is_backfilled() {
        let p = HeadingParams::default();
        let mut pos = vec![Vec2::ZERO; 10]; // standing at start
        for i in 0..20 {
            pos.push(Vec2::new(0.05 * i as f64, 0.0)); // walking +x at 1.25 m/s
        }
        let last = *pos.last().unwrap();
        pos.extend(std::iter::repeat_n(last, 20)); // standing again
        let h = p.track(&pos, 25.0);
        assert!((h[0] - Vec2::X).length() < 1e-9, "back-filled: {}", h[0]);
        assert!((h[25] - Vec2::X).length() < 1e-9);
        assert!((h[45] - Vec2::X).length() < 1e-9, "held while standing");
    }

    #[test]
    fn never_moving_faces_plus_y() {
        let h = HeadingParams::default().track(&[Vec2::ONE; 5], 25.0);
        assert!(h.iter().all(|v| *v == Vec2::Y));
    }
}
