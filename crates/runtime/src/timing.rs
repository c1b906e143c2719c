//! The timing model (`docs/method.md`, "When and for how long"): learned durations and
//! start rates that the kernel evidence modulates where it exists.
//!
//! - **Durations.** Per action, the survival function of its training lengths
//!   (Kaplan–Meier). An instance whose track ended first, or which ended as its validity
//!   test failed (its stimulus went), is censored: the fitter ends such an action by
//!   validity itself, so the model learns only the endings validity does not explain.
//!   At a decision the chance of ending is the survival's hazard over the frames until
//!   the next decision, rounded so that fitted lengths keep the training mean.
//! - **Start rates.** Per source node and action, the per-frame rate of switching to the
//!   action among the training frames where its validity test passes, by a coarse
//!   configuration (how many people and whether a POI are in the region of influence, and
//!   whether someone is where a companion would be), shrunk toward the node's rate.
//! - **Evidence.** The kernel score of each out-edge against the node's average share of
//!   that transition (both at the horizon Δ) gives how much likelier it is here than on
//!   average; it is shrunk toward 1 by `evidence_prior` training frames, so thin evidence
//!   leaves the rates as learned instead of forcing `none`.
//!
//! `TimingMode::Paper` keeps the paper's decision (kernel scores alone, continuation
//! only while a self-edge representative is similar).

use crowdfit_extract::{Config, ExamplesBody, StimKind};
use crowdfit_maps::Maps;
use crowdfit_traj::NONE;
use serde::{Deserialize, Serialize};

/// How a decision weighs when and for how long, and when an agent decides.
///
/// (The order is the encoding: graphs of schema 8 and before stored `Clocked` as their
/// learned timing, and keep fitting as they did.)
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum TimingMode {
    /// The paper's: the kernel scores of the out-edges alone, every Δ frames; an action
    /// continues only while a representative of its self-edge is similar.
    Paper,
    /// Learned durations and start rates, modulated by the kernel evidence, decided on a
    /// clock (every Δ frames, staggered): the learned timing of graph schemas 7 and 8.
    Clocked,
    /// Learned durations and start rates, modulated by the kernel evidence, decided on
    /// events (`docs/method.md`, "Deciding on events"): an action's length is drawn when
    /// it starts, the time to the next start from the current hazard, and both are
    /// drawn again only when what they depend on changes.
    Learned,
}

impl TimingMode {
    /// Every mode, the default first.
    pub const ALL: [TimingMode; 3] = [TimingMode::Learned, TimingMode::Clocked, TimingMode::Paper];

    /// What it is, in a line (`--timing`'s help).
    pub fn about(self) -> &'static str {
        match self {
            Self::Learned => {
                "learned durations and start rates, modulated by the kernel evidence, decided on \
                 events: an action's length drawn when it starts, the next start from the current \
                 hazard, both drawn again when the stimuli change"
            }
            Self::Clocked => {
                "the same timing model decided on a clock, every Δ frames (the learned timing of \
                 graph schema 8 and before)"
            }
            Self::Paper => {
                "the paper's: kernel scores alone, every Δ frames; an action continues only while \
                 a self-edge representative is similar"
            }
        }
    }

    /// The name `--timing` takes.
    pub fn name(self) -> &'static str {
        match self {
            Self::Paper => "paper",
            Self::Clocked => "clocked",
            Self::Learned => "learned",
        }
    }

    /// Whether decisions use the learned timing model (clocked or on events).
    pub fn learned(self) -> bool {
        self != Self::Paper
    }
}

/// The timing model's parameters (part of the graph's build parameters).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TimingParams {
    /// The paper's decision or the timing model.
    pub mode: TimingMode,
    /// How many training frames of kernel evidence weigh as much as the learned rates: the
    /// evidence ratio is (S + m·π) / ((n + m)·π) for an edge's score S, the decision's
    /// total n and the node's share π.
    pub evidence_prior: f64,
    /// How many training frames of a coarse configuration weigh as much as the node's
    /// rate when the two are blended.
    pub coarse_prior: f64,
}

impl Default for TimingParams {
    fn default() -> Self {
        Self {
            mode: TimingMode::Learned,
            evidence_prior: 50.0,
            coarse_prior: 250.0,
        }
    }
}

impl TimingParams {
    /// An error message when a strength is negative or not finite.
    pub fn check(&self) -> Result<(), String> {
        for (name, v) in [
            ("evidence prior", self.evidence_prior),
            ("coarse prior", self.coarse_prior),
        ] {
            if !(v >= 0.0 && v.is_finite()) {
                return Err(format!(
                    "the timing {name} must be finite and >= 0, found {v}"
                ));
            }
        }
        Ok(())
    }
}

/// Coarse configurations: people in the region (0, 1, 2 or more, companions or not) × a
/// POI there or not × a companion or not (a person inside the start region of an action
/// that needs one, as the validity maps learned it: someone to talk to; with groups, the
/// maps say whether that must be a member of one's group).
pub const COARSE: usize = 12;

/// The coarse configuration of `c`.
pub fn coarse_of(c: &Config, maps: &Maps) -> usize {
    let people = c.kinds.iter().filter(|k| k.is_person()).count();
    let poi = c.kinds.contains(&StimKind::Poi);
    let companion = people > 0
        && maps.per_action.iter().any(|am| {
            StimKind::ALL.iter().any(|&kind| {
                kind.is_person()
                    && am.validity[kind.index()].as_ref().is_some_and(|circles| {
                        (0..c.stimuli()).any(|i| {
                            c.kinds[i] == kind
                                && circles.iter().any(|cl| cl.contains(c.stim_at_t(i)))
                        })
                    })
            })
        });
    coarse_code(people, poi, companion)
}

/// The coarse configuration's index from its parts: people (0, 1, 2+), a POI, and a
/// companion (a person inside a start circle of some action).
pub(crate) fn coarse_code(people: usize, poi: bool, companion: bool) -> usize {
    (people.min(2) * 2 + usize::from(poi)) * 2 + usize::from(companion)
}

/// Frames exposed and events among them.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Count {
    pub exposed: f64,
    pub events: f64,
}

impl Count {
    /// Events per exposed frame, at most 1.
    fn rate(self) -> f64 {
        if self.exposed > 0.0 {
            (self.events / self.exposed).min(1.0)
        } else {
            0.0
        }
    }
}

/// What the timing model learned from the training examples.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Timing {
    pub params: TimingParams,
    /// Per action: P(length > ℓ) for ℓ = 0, 1, … frames (Kaplan–Meier; empty when no
    /// instance of it was seen whole), then the constant per-frame hazard of the tail.
    pub survival: Vec<(Vec<f64>, f64)>,
    /// Per (from, coarse configuration, to): frames in `from` with `to` valid, and how
    /// many switched to `to` the next frame (valid or not: see [`Timing::learn`]). Index
    /// (from · COARSE + key) · n + to.
    pub switches: Vec<Count>,
    /// Per (from, coarse configuration, to): examples from `from` with `to` valid, and
    /// how many were in `to` a horizon Δ later (the kernel scores' own scale). Indexed
    /// as `switches`.
    pub horizon: Vec<Count>,
}

impl Timing {
    /// Learns the timing of `ex`'s examples and instances, validity judged by `maps`.
    pub fn learn(ex: &ExamplesBody, maps: &Maps, params: TimingParams) -> Self {
        let n = ex.actions.len();
        let mut switches = vec![Count::default(); n * COARSE * n];
        let mut horizon = vec![Count::default(); n * COARSE * n];
        let mut valid = vec![false; n];
        for e in &ex.examples {
            let (j, key) = (usize::from(e.from), coarse_of(&e.config, maps));
            if j >= n {
                continue;
            }
            for (k, v) in valid.iter_mut().enumerate() {
                *v = k == usize::from(NONE) || k == j || maps.valid(k as u16, &e.config);
            }
            for k in 0..n {
                let i = (j * COARSE + key) * n + k;
                if valid[k] {
                    horizon[i].exposed += 1.0;
                    horizon[i].events += f64::from(u8::from(usize::from(e.to) == k));
                    if k != j {
                        switches[i].exposed += 1.0;
                    }
                }
                // Every switch counts, valid at t or not, over the frames it was valid:
                // the fitter can start an action only where it is valid, so it must start
                // there as often as the training started it anywhere.
                if k != j && usize::from(e.next) == k {
                    switches[i].events += 1.0;
                }
            }
        }
        let survival = (0..n as u16)
            .map(|a| {
                let lengths: Vec<(u32, bool)> = ex
                    .instances
                    .iter()
                    .filter(|i| i.action == a && !i.left_censored && i.len > 0)
                    .map(|i| {
                        // Censored where the stimulus went: the keeping test fails
                        // at the frame after, as it ends the action in the fitter.
                        let ended = i.after.as_ref().is_some_and(|(_, cfg)| {
                            maps.keeping(a, cfg) != crowdfit_maps::Validity::Invalid
                        });
                        (i.len, ended)
                    })
                    .collect();
                kaplan_meier(&lengths)
            })
            .collect();
        Self {
            params,
            survival,
            switches,
            horizon,
        }
    }

    fn n(&self) -> usize {
        self.survival.len()
    }

    /// Why the tables do not fit `n` actions or hold values no learning makes, if so.
    pub(crate) fn check(&self, n: usize) -> Result<(), String> {
        self.params.check()?;
        let cells = n * COARSE * n;
        if self.survival.len() != n || self.switches.len() != cells || self.horizon.len() != cells {
            return Err(format!("timing tables that do not fit {n} actions"));
        }
        let share = |v: f64| (0.0..=1.0).contains(&v);
        if self
            .survival
            .iter()
            .any(|(s, tail)| !share(*tail) || s.iter().any(|&v| !share(v)))
        {
            return Err("a duration survival outside [0, 1]".to_owned());
        }
        let count = |c: &Count| {
            c.exposed >= 0.0 && c.exposed.is_finite() && c.events >= 0.0 && c.events.is_finite()
        };
        if !self.switches.iter().all(count)
            || !self
                .horizon
                .iter()
                .all(|c| count(c) && c.events <= c.exposed)
        {
            return Err("timing counts that no training makes".to_owned());
        }
        Ok(())
    }

    /// P(length > `l` frames) of `action`, linear between whole frames; `None` when the
    /// action has no durations.
    pub fn survive(&self, action: u16, l: f64) -> Option<f64> {
        let (s, tail) = self.survival.get(usize::from(action))?;
        let last = s.len().checked_sub(1)?;
        if l <= 0.0 {
            return Some(1.0);
        }
        let at = |i: usize| -> f64 {
            if i <= last {
                s[i]
            } else {
                s[last] * (1.0 - tail).powf((i - last) as f64)
            }
        };
        let i = l.floor() as usize;
        let f = l - i as f64;
        Some(at(i) * (1.0 - f) + at(i + 1) * f)
    }

    /// The chance that `action`, `elapsed` frames old, ends before the next decision
    /// `every` frames on: lengths are rounded to the nearest decision, so an action ends
    /// now when it would have ended in (elapsed − every/2, elapsed + every/2]. `first`:
    /// no earlier decision could have ended it. `None` without durations.
    pub fn hazard(&self, action: u16, elapsed: f64, every: f64, first: bool) -> Option<f64> {
        let lo = if first { 0.0 } else { elapsed - every / 2.0 };
        let s_lo = self.survive(action, lo)?;
        let s_hi = self.survive(action, elapsed + every / 2.0)?;
        Some(if s_lo <= 0.0 {
            1.0
        } else {
            (1.0 - s_hi / s_lo).clamp(0.0, 1.0)
        })
    }

    /// The per-frame rate of switching from `from` to `to` (valid) in coarse
    /// configuration `key`, blended with the node's rate by `coarse_prior`; `key` `None`:
    /// the node's rate alone.
    pub fn switch_rate(&self, from: u16, key: Option<usize>, to: u16) -> f64 {
        self.blended(&self.switches, from, key, to)
    }

    /// The share of examples from `from` (where `to` was valid) that were in `to` a
    /// horizon later, in coarse configuration `key` blended as [`Timing::switch_rate`].
    pub fn horizon_share(&self, from: u16, key: Option<usize>, to: u16) -> f64 {
        self.blended(&self.horizon, from, key, to)
    }

    fn blended(&self, table: &[Count], from: u16, key: Option<usize>, to: u16) -> f64 {
        let n = self.n();
        let (j, k) = (usize::from(from), usize::from(to));
        if j >= n || k >= n {
            return 0.0;
        }
        let at = |c: usize| table[(j * COARSE + c) * n + k];
        let node = (0..COARSE).fold(Count::default(), |a, c| Count {
            exposed: a.exposed + at(c).exposed,
            events: a.events + at(c).events,
        });
        let r = node.rate();
        match key {
            None => r,
            Some(c) => {
                let m = self.params.coarse_prior;
                let x = at(c.min(COARSE - 1));
                if x.exposed + m > 0.0 {
                    ((x.events + m * r) / (x.exposed + m)).min(1.0)
                } else {
                    r
                }
            }
        }
    }

    /// The evidence ratio of a transition whose node share is `share`: how much likelier
    /// the kernel evidence makes it than on average, (S + m·π) / ((n + m)·π); 1 without
    /// evidence or share.
    pub fn evidence_ratio(&self, score: f64, total: f64, share: f64) -> f64 {
        let m = self.params.evidence_prior;
        if share <= 0.0 || total + m <= 0.0 {
            return 1.0;
        }
        (score + m * share) / ((total + m) * share)
    }

    /// Whether `from` has any learned switch to `to`.
    pub fn can_switch(&self, from: u16, to: u16) -> bool {
        self.switch_rate(from, None, to) > 0.0
    }

    /// The per-frame rate of switching from `from` to `to` over every frame in `from`,
    /// whether `to` was valid there or not: what an agent whose stimuli are not known
    /// (its detail off) starts at.
    pub fn blind_rate(&self, from: u16, to: u16) -> f64 {
        let n = self.n();
        let (j, k) = (usize::from(from), usize::from(to));
        if j >= n || k >= n || j == k {
            return 0.0;
        }
        let (mut frames, mut events) = (0.0, 0.0);
        for c in 0..COARSE {
            // Every frame in `from` counts where `from` itself is valid: all of them.
            frames += self.horizon[(j * COARSE + c) * n + j].exposed;
            events += self.switches[(j * COARSE + c) * n + k].events;
        }
        if frames > 0.0 {
            (events / frames).min(1.0)
        } else {
            0.0
        }
    }

    /// The length in frames of an instance of `action` that is `age` frames old, drawn
    /// by `v` in (0, 1] from its learned durations with the chance of ending tilted
    /// window by window: over each `window` frames, the learned chance of ending `l1`
    /// becomes `tilted(l1)` (the evidence and the weights, as a decision every `window`
    /// frames on a clock would weigh them), spread over the window's frames in
    /// proportion to the learned hazard. The smallest ℓ ≥ max(age, 1) whose chance of
    /// lasting longer, given `age` reached, is at most `v`. Without learned durations
    /// the per-frame hazard is `fallback`. `None` when it never ends by itself.
    pub fn draw_length(
        &self,
        action: u16,
        age: u64,
        window: f64,
        tilted: impl Fn(f64) -> f64,
        fallback: f64,
        v: f64,
    ) -> Option<u64> {
        let first = age.max(1);
        let window = window.max(1.0);
        // S at whole or fractional frames, and where its table ends (beyond: a constant
        // per-frame hazard).
        let table = self
            .survival
            .get(usize::from(action))
            .filter(|(s, _)| !s.is_empty());
        let (last, tail) = match table {
            Some((s, tail)) => ((s.len() - 1) as f64, *tail),
            None => (0.0, fallback.clamp(0.0, 1.0)),
        };
        let surv = |x: f64| -> f64 {
            match table {
                Some(_) => self.survive(action, x).unwrap_or(0.0),
                None => (1.0 - tail).powf(x.max(0.0)),
            }
        };
        // The multiplier of the hazard over a window whose learned chance is l1.
        let multiplier = |l1: f64| -> f64 {
            let tw = tilted(l1).clamp(0.0, 1.0);
            if tw >= 1.0 {
                f64::INFINITY
            } else if l1 > 0.0 && l1 < 1.0 {
                (1.0 - tw).ln() / (1.0 - l1).ln()
            } else if l1 <= 0.0 {
                // No learned chance in the window: the tilt's ratio at small chances.
                let e = 1e-9;
                tilted(e) / e
            } else {
                // Certain to end within the window: the tilt decides alone.
                if tw > 0.0 { f64::INFINITY } else { 0.0 }
            }
        };
        // Survival given `age` reached, from the frame before it.
        let mut lo = age as f64 - 1.0;
        let mut sw = 1.0;
        let s_lo0 = if age == 0 { 1.0 } else { surv(lo) };
        if s_lo0 <= 0.0 {
            return Some(first);
        }
        let mut s_lo = s_lo0;
        for _ in 0..(1 << 16) {
            if lo >= last {
                // A constant hazard from here: the same multiplier in every window.
                let l1 = 1.0 - (1.0 - tail).powf(window);
                let m = multiplier(l1);
                if m.is_infinite() {
                    return Some((lo.floor() as u64 + 1).max(first));
                }
                if m <= 0.0 || tail <= 0.0 {
                    return None;
                }
                if tail >= 1.0 {
                    return Some((lo.floor() as u64 + 1).max(first));
                }
                // sw · (1 − tail)^((ℓ − lo)·m) ≤ v.
                let steps = ((v / sw).ln() / (m * (1.0 - tail).ln())).ceil().max(1.0);
                let end = lo + steps;
                return (end.is_finite() && end < MAX_FRAMES as f64)
                    .then(|| (end.round() as u64).max(first));
            }
            let hi = (lo + window).min(last.max(lo + 1.0));
            let s_hi = surv(hi);
            let l1 = if s_lo > 0.0 { 1.0 - s_hi / s_lo } else { 1.0 };
            // The window's chance is defined over Δ frames; a shorter last window scales
            // its learned chance alike.
            let m = multiplier(1.0 - (1.0 - l1).powf(window / (hi - lo)));
            let at = |x: f64| -> f64 {
                if m.is_infinite() {
                    0.0
                } else if s_lo > 0.0 {
                    sw * (surv(x) / s_lo).clamp(0.0, 1.0).powf(m)
                } else {
                    0.0
                }
            };
            let end_sw = at(hi);
            if end_sw <= v {
                // In this window: the first whole frame whose survival is at most v.
                let mut l = (lo.floor() as u64 + 1).max(first);
                while (l as f64) < hi && at(l as f64) > v {
                    l += 1;
                }
                return Some(l);
            }
            sw = end_sw;
            lo = hi;
            s_lo = s_hi;
        }
        None
    }

    /// The chance that `action`, `age` frames old, ends within the next `window` frames
    /// by its learned durations (`fallback`: the per-frame hazard without them).
    pub fn window_leave(&self, action: u16, age: u64, window: f64, fallback: f64) -> f64 {
        let age = age as f64;
        match (
            self.survive(action, age),
            self.survive(action, age + window),
        ) {
            (Some(lo), Some(hi)) if lo > 0.0 => (1.0 - hi / lo).clamp(0.0, 1.0),
            (Some(_), Some(_)) => 1.0,
            _ => 1.0 - (1.0 - fallback.clamp(0.0, 1.0)).powf(window),
        }
    }
}

/// The timing model's rates, looked up once for every (from, coarse configuration or
/// none, to): what evaluations on events read many times a frame. The values are
/// [`Timing`]'s own, bit for bit.
#[derive(Debug, Clone, Default)]
pub(crate) struct Rates {
    n: usize,
    switch: Vec<f64>,
    horizon: Vec<f64>,
    blind: Vec<f64>,
    can: Vec<bool>,
}

impl Rates {
    pub fn of(t: &Timing) -> Self {
        let n = t.n();
        let keys = COARSE + 1;
        let key = |c: usize| (c < COARSE).then_some(c);
        let mut r = Self {
            n,
            switch: Vec::with_capacity(n * keys * n),
            horizon: Vec::with_capacity(n * keys * n),
            blind: Vec::with_capacity(n * n),
            can: Vec::with_capacity(n * n),
        };
        for j in 0..n as u16 {
            for c in 0..keys {
                for k in 0..n as u16 {
                    r.switch.push(t.switch_rate(j, key(c), k));
                    r.horizon.push(t.horizon_share(j, key(c), k));
                }
            }
            for k in 0..n as u16 {
                r.blind.push(t.blind_rate(j, k));
                r.can.push(t.can_switch(j, k));
            }
        }
        r
    }

    fn at(&self, from: u16, key: Option<usize>, to: u16) -> Option<usize> {
        let (j, k) = (usize::from(from), usize::from(to));
        (j < self.n && k < self.n)
            .then(|| (j * (COARSE + 1) + key.map_or(COARSE, |c| c.min(COARSE - 1))) * self.n + k)
    }

    /// [`Timing::switch_rate`].
    pub fn switch_rate(&self, from: u16, key: Option<usize>, to: u16) -> f64 {
        self.at(from, key, to).map_or(0.0, |i| self.switch[i])
    }

    /// [`Timing::horizon_share`].
    pub fn horizon_share(&self, from: u16, key: Option<usize>, to: u16) -> f64 {
        self.at(from, key, to).map_or(0.0, |i| self.horizon[i])
    }

    /// [`Timing::blind_rate`].
    pub fn blind_rate(&self, from: u16, to: u16) -> f64 {
        let (j, k) = (usize::from(from), usize::from(to));
        if j < self.n && k < self.n {
            self.blind[j * self.n + k]
        } else {
            0.0
        }
    }

    /// [`Timing::can_switch`].
    pub fn can_switch(&self, from: u16, to: u16) -> bool {
        let (j, k) = (usize::from(from), usize::from(to));
        j < self.n && k < self.n && self.can[j * self.n + k]
    }
}

/// Frames beyond which a drawn waiting time or length counts as never (2^40, over 1,300
/// years at 25 fps).
pub const MAX_FRAMES: u64 = 1 << 40;

/// Whole frames f ≥ 0 before an event that happens at each frame with chance `p`, drawn
/// by `v` in (0, 1]: P(f ≥ k) = (1 − p)^k. `None` when it never happens (p ≤ 0).
pub fn frames_until(p: f64, v: f64) -> Option<u64> {
    if p >= 1.0 {
        return Some(0);
    }
    if p.is_nan() || p <= 0.0 {
        return None;
    }
    let f = (v.ln() / (-p).ln_1p()).floor();
    (f.is_finite() && f < MAX_FRAMES as f64).then(|| f.max(0.0) as u64)
}

/// (survival per whole frame, tail hazard) of lengths with their event flags (false:
/// censored); empty survival without lengths.
fn kaplan_meier(lengths: &[(u32, bool)]) -> (Vec<f64>, f64) {
    let Some(max) = lengths.iter().map(|l| l.0).max() else {
        return (Vec::new(), 0.0);
    };
    let max = max as usize;
    let mut ends = vec![0u32; max + 1];
    let mut leave = vec![0u32; max + 1];
    for &(l, e) in lengths {
        leave[l as usize] += 1;
        if e {
            ends[l as usize] += 1;
        }
    }
    let mut at_risk = lengths.len() as f64;
    let mut s = vec![1.0; max + 1];
    for l in 1..=max {
        let d = f64::from(ends[l]);
        let surv = if at_risk > 0.0 {
            s[l - 1] * (1.0 - d / at_risk)
        } else {
            s[l - 1]
        };
        s[l] = surv;
        at_risk -= f64::from(leave[l]);
    }
    let events: f64 = ends.iter().map(|&e| f64::from(e)).sum();
    let exposure: f64 = lengths.iter().map(|l| f64::from(l.0)).sum();
    let tail = if events > 0.0 {
        (events / exposure).min(1.0)
    } else {
        1.0 / (exposure / lengths.len() as f64).max(1.0)
    };
    (s, tail)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn kaplan_meier_counts_censored_lengths_as_at_risk_only() {
        // Lengths 10 (ended), 20 (ended), 30 (censored), 40 (ended).
        let (s, _) = kaplan_meier(&[(10, true), (20, true), (30, false), (40, true)]);
        assert_eq!(s[9], 1.0);
        assert!((s[10] - 0.75).abs() < 1e-12);
        assert!((s[20] - 0.5).abs() < 1e-12);
        // The censored 30 leaves the risk set without an end: S stays 0.5 to 39.
        assert!((s[39] - 0.5).abs() < 1e-12);
        assert!(s[40].abs() < 1e-12);
        // Without censoring the 30 would have halved it.
        let (u, _) = kaplan_meier(&[(10, true), (20, true), (30, true), (40, true)]);
        assert!((u[30] - 0.25).abs() < 1e-12);
    }

    #[test]
    fn hazard_rounds_lengths_to_the_nearest_decision() {
        let t = Timing {
            params: TimingParams::default(),
            survival: vec![(Vec::new(), 0.0), kaplan_meier(&[(30, true), (60, true)])],
            switches: Vec::new(),
            horizon: Vec::new(),
        };
        // Deciding every 25 frames: the 30-frame instance ends at the first decision
        // (25, window [0, 37.5)), the 60 at the second (50, window [37.5, 62.5)).
        assert!((t.hazard(1, 25.0, 25.0, true).unwrap() - 0.5).abs() < 1e-12);
        assert!((t.hazard(1, 50.0, 25.0, false).unwrap() - 1.0).abs() < 1e-12);
        assert_eq!(t.hazard(0, 25.0, 25.0, true), None);
        // The evidence ratio: 1 without evidence, toward S/(n·π) as evidence grows.
        assert_eq!(t.evidence_ratio(0.0, 0.0, 0.2), 1.0);
        let r = t.evidence_ratio(1e6, 1e6, 0.2);
        assert!((r - 5.0).abs() < 1e-3);
    }
}
