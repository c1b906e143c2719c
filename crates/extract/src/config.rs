//! Stimulus types, the region of influence, the extraction parameters and the stimuli
//! configuration, with `build_config`, the one function that makes a configuration for a
//! training example and for a live query alike.

use crowdfit_traj::{HeadingParams, LocalFrame, Vec2};
use serde::{Deserialize, Serialize};

/// Stimulus types. People are never matched to POIs, and companions (people in the
/// subject's own group) never to strangers: a companion is a stimulus type of its own, so
/// the maps, the similarity and the timing model learn from the data how the two differ.
/// A scene without groups has no companions: all its people are `Person`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub enum StimKind {
    /// A person not in the subject's group (or any person, where groups are unknown).
    Person = 0,
    Poi = 1,
    /// A person in the subject's own group.
    Companion = 2,
}

impl StimKind {
    /// Every type, in index order.
    pub const ALL: [StimKind; 3] = [StimKind::Person, StimKind::Poi, StimKind::Companion];
    /// Number of types: the length of per-type arrays.
    pub const COUNT: usize = 3;

    pub fn index(self) -> usize {
        self as usize
    }

    pub fn name(self) -> &'static str {
        match self {
            StimKind::Person => "person",
            StimKind::Poi => "poi",
            StimKind::Companion => "companion",
        }
    }

    /// True for people, companions or not.
    pub fn is_person(self) -> bool {
        self != StimKind::Poi
    }

    /// The type for a graph that learned no companions: a companion is a person.
    pub fn folded(self, companions: bool) -> StimKind {
        if !companions && self == StimKind::Companion {
            StimKind::Person
        } else {
            self
        }
    }
}

/// The region of influence: an ellipse centred on the subject with these semi-axes, x
/// across and y along the heading (`docs/method.md`: inscribed in 3.5 m × 7 m).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Region {
    pub half_x_m: f64,
    pub half_y_m: f64,
}

impl Default for Region {
    fn default() -> Self {
        Self {
            half_x_m: 1.75,
            half_y_m: 3.5,
        }
    }
}

impl Region {
    /// True when local point `l` is inside (or on) the ellipse.
    pub fn contains(&self, l: Vec2) -> bool {
        let u = l.x / self.half_x_m;
        let v = l.y / self.half_y_m;
        u * u + v * v <= 1.0
    }

    /// Radius of a disc that holds the whole region.
    pub fn bound_m(&self) -> f64 {
        self.half_x_m.max(self.half_y_m)
    }
}

/// Parameters of examples and queries (defaults of `docs/method.md`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ExtractParams {
    /// Horizon Δ: the transition is (tag at t, tag at t + Δ).
    pub delta_frames: u32,
    /// History δ: trajectories cover [t − δ, t].
    pub history_frames: u32,
    /// Samples are taken every `stride_frames`, ending at t.
    pub stride_frames: u32,
    pub region: Region,
    pub heading: HeadingParams,
}

impl Default for ExtractParams {
    fn default() -> Self {
        Self {
            delta_frames: 25,
            history_frames: 12,
            stride_frames: 3,
            region: Region::default(),
            heading: HeadingParams::default(),
        }
    }
}

impl ExtractParams {
    /// Samples per trajectory: t − (n−1)·stride, …, t − stride, t.
    pub fn samples(&self) -> usize {
        (self.history_frames / self.stride_frames.max(1)) as usize + 1
    }

    /// Frames before t of sample `k` (0 = oldest).
    pub fn back_of_sample(&self, k: usize) -> u32 {
        (self.samples() - 1 - k) as u32 * self.stride_frames.max(1)
    }

    /// Checks the parameters make sense.
    pub fn validate(&self) -> Result<(), crate::Error> {
        let bad = |m: &str| Err(crate::Error::Params(m.to_owned()));
        if self.delta_frames == 0 {
            return bad("delta_frames must be at least 1");
        }
        if self.stride_frames == 0 {
            return bad("stride_frames must be at least 1");
        }
        if self.samples() > 64 {
            return bad("at most 64 samples per trajectory");
        }
        if !(self.region.half_x_m > 0.0 && self.region.half_y_m > 0.0) {
            return bad("the region's half axes must be positive");
        }
        Ok(())
    }
}

/// A stimuli configuration in the subject's local frame. Trajectory 0 is the subject;
/// trajectory i ≥ 1 is external stimulus i − 1. Each trajectory has `n` samples, oldest
/// first, the last at t.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Config {
    pub n: u8,
    /// Kind of each external stimulus.
    pub kinds: Vec<StimKind>,
    /// Positions, `(1 + kinds.len()) * n` of them.
    pub pos: Vec<[f64; 2]>,
    /// Tags, laid out like `pos`.
    pub tags: Vec<u16>,
}

impl Config {
    /// Number of external stimuli.
    pub fn stimuli(&self) -> usize {
        self.kinds.len()
    }

    /// Positions of trajectory `i` (0 = subject).
    pub fn traj_pos(&self, i: usize) -> &[[f64; 2]] {
        let n = self.n as usize;
        &self.pos[i * n..(i + 1) * n]
    }

    /// Tags of trajectory `i` (0 = subject).
    pub fn traj_tags(&self, i: usize) -> &[u16] {
        let n = self.n as usize;
        &self.tags[i * n..(i + 1) * n]
    }

    /// Position at t of external stimulus `s` (0-based).
    pub fn stim_at_t(&self, s: usize) -> Vec2 {
        let n = self.n as usize;
        let p = self.pos[(s + 2) * n - 1];
        Vec2::new(p[0], p[1])
    }

    fn clear(&mut self, n: usize) {
        self.n = n as u8;
        self.kinds.clear();
        self.pos.clear();
        self.tags.clear();
    }
}

/// A trajectory a configuration can sample: world position and tag `back` frames before
/// t. Implementations hold their first known sample for times before it.
pub trait Trajectory {
    fn at(&self, back: u32) -> (Vec2, u16);
}

/// A static point of influence: the same position at every time, tagged `none`.
#[derive(Debug, Clone, Copy)]
pub struct Fixed(pub Vec2);

impl Trajectory for Fixed {
    fn at(&self, _back: u32) -> (Vec2, u16) {
        (self.0, crowdfit_traj::NONE)
    }
}

/// A candidate external stimulus for [`build_config`]: a person whose history is `P`, or
/// a POI.
#[derive(Debug, Clone)]
pub enum Candidate<P> {
    Person(P),
    Poi(Fixed),
}

impl<P: Trajectory> Trajectory for Candidate<P> {
    fn at(&self, back: u32) -> (Vec2, u16) {
        match self {
            Candidate::Person(p) => p.at(back),
            Candidate::Poi(f) => f.at(back),
        }
    }
}

/// Builds the configuration of a subject at t into `out`, and returns in `included` the
/// indices (in the order given) of the candidates that fell inside the region.
///
/// `frame` is the subject's local frame at t, `subject` its trajectory, `candidates`
/// every possible external stimulus with its kind (order defines stimulus order, so give
/// it in a fixed order). A candidate is included when its position at t is inside the
/// region of influence.
pub fn build_config<S, T>(
    p: &ExtractParams,
    frame: &LocalFrame,
    subject: &S,
    candidates: impl IntoIterator<Item = (StimKind, T)>,
    out: &mut Config,
    included: &mut Vec<usize>,
) where
    S: Trajectory + ?Sized,
    T: Trajectory,
{
    let n = p.samples();
    out.clear(n);
    included.clear();
    push_traj(p, frame, subject, out);
    for (idx, (kind, c)) in candidates.into_iter().enumerate() {
        let (at_t, _) = c.at(0);
        if !p.region.contains(frame.local_from_world(at_t)) {
            continue;
        }
        out.kinds.push(kind);
        push_traj(p, frame, &c, out);
        included.push(idx);
    }
}

fn push_traj<T: Trajectory + ?Sized>(
    p: &ExtractParams,
    frame: &LocalFrame,
    t: &T,
    out: &mut Config,
) {
    for k in 0..p.samples() {
        let (w, tag) = t.at(p.back_of_sample(k));
        let l = frame.local_from_world(w);
        out.pos.push([l.x, l.y]);
        out.tags.push(tag);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    struct Line {
        start: Vec2,
        step: Vec2,
        tag: u16,
    }

    impl Trajectory for Line {
        fn at(&self, back: u32) -> (Vec2, u16) {
            (self.start - self.step * back as f64, self.tag)
        }
    }

    #[test]
    fn samples_and_region() {
        let p = ExtractParams::default();
        assert_eq!(p.samples(), 5);
        assert_eq!(p.back_of_sample(0), 12);
        assert_eq!(p.back_of_sample(4), 0);
        let subject = Line {
            start: Vec2::ZERO,
            step: Vec2::new(0.05, 0.0),
            tag: 3,
        };
        let frame = LocalFrame::new(Vec2::ZERO, Vec2::X);
        let near_left = Line {
            start: Vec2::new(0.0, 0.8),
            step: Vec2::new(0.05, 0.0),
            tag: 1,
        };
        let far = Line {
            start: Vec2::new(0.0, 2.0),
            step: Vec2::ZERO,
            tag: 0,
        };
        let mut cfg = Config::default();
        let mut inc = Vec::new();
        build_config(
            &p,
            &frame,
            &subject,
            [(StimKind::Person, far), (StimKind::Person, near_left)],
            &mut cfg,
            &mut inc,
        );
        assert_eq!(inc, vec![1]);
        assert_eq!(cfg.stimuli(), 1);
        let s = cfg.stim_at_t(0);
        assert!(
            (s.x + 0.8).abs() < 1e-12 && s.y.abs() < 1e-12,
            "left neighbour at {s}"
        );
        // Subject's oldest sample is 12 frames behind: 0.6 m back along -y.
        assert!((cfg.traj_pos(0)[0][1] + 0.6).abs() < 1e-12);
        assert_eq!(cfg.traj_tags(0), &[3; 5]);
        assert_eq!(cfg.traj_tags(1), &[1; 5]);
    }
}
