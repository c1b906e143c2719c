//! One agent's decision (SPEC §Run time) and the per-frame validity check.

use crowdfit_traj::NONE;
use rand_chacha::ChaCha8Rng;
use rand_core::RngCore;

use crate::Method;
use crate::fitter::{Scratch, Snapshot, TargetId};

/// Counters of what the fitter did.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct DecisionStats {
    /// Decisions taken (an action past its minimal length was open to change).
    pub decisions: u64,
    /// Decisions skipped because the action had not reached its minimal length.
    pub held_min_len: u64,
    /// Actions ended between decisions because their validity test failed.
    pub ended_invalid: u64,
    /// Continuations refused because no self-edge representative was similar.
    pub continuation_refused: u64,
    /// Representatives scored by the fast query.
    pub scored: u64,
}

impl DecisionStats {
    pub(crate) fn add(&mut self, o: &DecisionStats) {
        self.decisions += o.decisions;
        self.held_min_len += o.held_min_len;
        self.ended_invalid += o.ended_invalid;
        self.continuation_refused += o.continuation_refused;
        self.scored += o.scored;
    }
}

/// The result for one agent and frame.
#[derive(Debug)]
pub(crate) struct Outcome {
    pub action: u16,
    pub target: Option<TargetId>,
    /// The agent's generator after a draw (None: untouched).
    pub rng: Option<ChaCha8Rng>,
    pub stats: DecisionStats,
}

fn keep(snap: &Snapshot<'_>, i: usize) -> Outcome {
    let a = &snap.agents[i];
    Outcome {
        action: a.action,
        target: a.target,
        rng: None,
        stats: DecisionStats::default(),
    }
}

/// Between decisions: a constrained action continues only while its validity test passes
/// (its target is refreshed); otherwise it ends.
pub(crate) fn validate(snap: &Snapshot<'_>, i: usize, s: &mut Scratch) -> Outcome {
    let a = &snap.agents[i];
    let maps = &snap.graph.maps;
    if a.action == NONE || snap.params.method == Method::Random || !maps.constrained(a.action) {
        return keep(snap, i);
    }
    snap.configure(i, s);
    match maps.valid_target(a.action, &s.config) {
        Some(t) => Outcome {
            action: a.action,
            target: t.and_then(|st| snap.target_of(s, st)),
            rng: None,
            stats: DecisionStats::default(),
        },
        None => Outcome {
            action: NONE,
            target: None,
            rng: None,
            stats: DecisionStats {
                ended_invalid: 1,
                ..DecisionStats::default()
            },
        },
    }
}

fn weight(snap: &Snapshot<'_>, i: usize, action: u16) -> f64 {
    let a = &snap.agents[i];
    let g = snap.weights[action as usize];
    let own = a.weights.get(action as usize).copied().unwrap_or(1.0);
    let none = if action == NONE {
        snap.params.none_weight
    } else {
        1.0
    };
    g * own * none
}

/// A decision of agent `i`, deciding every `every` frames.
pub(crate) fn decide(snap: &Snapshot<'_>, i: usize, s: &mut Scratch, every: u32) -> Outcome {
    let a = &snap.agents[i];
    let g = snap.graph;
    let current = a.action;
    let elapsed = snap.frame - a.since;
    let min_len = g
        .nodes
        .get(current as usize)
        .map_or(0, |n| n.min_len_frames);
    snap.configure(i, s);
    let mut stats = DecisionStats::default();
    if current != NONE && elapsed < i64::from(min_len) {
        // Too young to end, unless it became invalid.
        let mut o = validate(snap, i, s);
        if o.action == current {
            o.stats.held_min_len = 1;
        }
        return o;
    }
    stats.decisions = 1;
    s.scores.clear();
    let maps = &g.maps;
    match snap.params.method {
        Method::Graph => {
            g.edge_scores(
                current,
                &s.config,
                snap.params.exhaustive,
                &mut s.edges,
                &mut s.raw,
            );
            stats.scored = std::mem::take(&mut s.edges.scored);
            for &(k, raw) in &s.raw {
                if k == current && k != NONE && raw <= 0.0 {
                    stats.continuation_refused += 1;
                    continue;
                }
                s.scores.push((k, raw * weight(snap, i, k)));
            }
        }
        Method::Random | Method::RandomValidity => {
            for (k, &f) in snap.frequencies.iter().enumerate() {
                let k = k as u16;
                if f <= 0.0 {
                    continue;
                }
                if snap.params.method == Method::RandomValidity
                    && k != NONE
                    && !maps.valid(k, &s.config)
                {
                    continue;
                }
                s.scores.push((k, f * weight(snap, i, k)));
            }
        }
    }
    // `none` is always possible and never scores zero unless the user zeroed its weight.
    if !s.scores.iter().any(|(k, _)| *k == NONE) {
        s.scores.push((NONE, 0.0));
    }
    let none_w = weight(snap, i, NONE);
    for (k, v) in s.scores.iter_mut() {
        if *k == NONE && *v <= 0.0 && none_w > 0.0 {
            *v = 1e-6 * none_w;
        }
    }
    let total: f64 = s.scores.iter().map(|(_, v)| v).sum();
    let mut rng = a.rng.clone();
    let u = (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
    let chosen = if total <= 0.0 {
        NONE
    } else {
        // Probabilities, with leaving scaled by every/Δ when the current action may stay.
        let factor = f64::from(every) / f64::from(g.extract.delta_frames.max(1));
        let stay = s.scores.iter().position(|(k, _)| *k == current);
        let probs = &mut s.scores;
        probs.iter_mut().for_each(|p| p.1 /= total);
        if let (Some(si), true) = (stay, (factor - 1.0).abs() > 1e-12) {
            let leave: f64 = probs
                .iter()
                .enumerate()
                .filter(|(j, _)| *j != si)
                .map(|(_, p)| p.1)
                .sum();
            let scaled = (leave * factor).min(1.0);
            let r = if leave > 0.0 { scaled / leave } else { 0.0 };
            for (j, p) in probs.iter_mut().enumerate() {
                if j != si {
                    p.1 *= r;
                }
            }
            probs[si].1 = 1.0 - scaled;
        }
        let mut acc = 0.0;
        let mut pick = probs.last().map_or(NONE, |p| p.0);
        for (k, p) in probs.iter() {
            acc += p;
            if u < acc {
                pick = *k;
                break;
            }
        }
        pick
    };
    let target = if chosen != NONE {
        maps.valid_target(chosen, &s.config)
            .flatten()
            .and_then(|st| snap.target_of(s, st))
    } else {
        None
    };
    Outcome {
        action: chosen,
        target,
        rng: Some(rng),
        stats,
    }
}
