//! One agent's decision (`docs/runtime.md`) in three steps — the candidates' scores, their
//! probabilities and the draw — and the validity check between decisions.

use crowdfit_extract::Config;
use crowdfit_maps::Validity;
use crowdfit_traj::{NONE, unit_from_bits};
use rand_core::Rng;

use crate::agent::{Plan, Scratch, Snapshot};
use crate::explain::explain;
use crate::explanation::Explanation;
use crate::inputs::TargetId;
use crate::params::Policy;
use crate::timing::coarse_of;
use crate::{Graph, Method};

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
    /// Evaluations on events because the agent's coarse configuration or the actions its
    /// stimuli allow changed.
    pub stimuli_changed: u64,
    /// Evaluations on events because the last was [`crate::FitterParams::refresh_s`] old
    /// (or the weights changed).
    pub refreshed: u64,
    /// Evaluations whose evidence the graph's evidence table held.
    pub table_hits: u64,
    /// Evaluations whose evidence the table computed (its exact query ran).
    pub table_misses: u64,
}

impl DecisionStats {
    pub(crate) fn add(&mut self, o: &DecisionStats) {
        self.decisions += o.decisions;
        self.held_min_len += o.held_min_len;
        self.ended_invalid += o.ended_invalid;
        self.continuation_refused += o.continuation_refused;
        self.scored += o.scored;
        self.stimuli_changed += o.stimuli_changed;
        self.refreshed += o.refreshed;
        self.table_hits += o.table_hits;
        self.table_misses += o.table_misses;
    }
}

/// The result for one agent and frame.
#[derive(Debug)]
pub(crate) struct Outcome {
    pub action: u16,
    pub target: Option<TargetId>,
    /// The agent's generator's word position after a draw (None: untouched): a generator
    /// is 300 bytes, and every agent has an outcome every frame but few draw.
    pub rng: Option<u128>,
    /// What the outcome counted (boxed: most frames of most agents count nothing, and a
    /// frame writes an outcome per agent).
    pub stats: Option<Box<DecisionStats>>,
    /// The decisions explained, when the fitter records explanations.
    pub explain: Vec<Explanation>,
    /// Set by the fitter once the agent took the outcome: whether its action or target
    /// changed (`action` and `target` then hold the ones it had).
    pub changed: bool,
    /// The agent's new plan, when an evaluation on events made one.
    pub plan: Option<Box<Plan>>,
    /// Set by the fitter once the agent took the outcome: its plan's next change, and
    /// whether it has been evaluated.
    pub due: i64,
    pub evaluated: bool,
}

/// `s` boxed, unless it counts nothing.
pub(crate) fn boxed(s: DecisionStats) -> Option<Box<DecisionStats>> {
    (s != DecisionStats::default()).then(|| Box::new(s))
}

impl Outcome {
    pub(crate) fn of(action: u16, target: Option<TargetId>, stats: DecisionStats) -> Self {
        Self {
            action,
            target,
            rng: None,
            stats: boxed(stats),
            explain: Vec::new(),
            changed: false,
            plan: None,
            due: i64::MAX,
            evaluated: false,
        }
    }
}

/// True when agent `a`'s action is checked between decisions: a constrained action,
/// except under the plain random baseline.
fn checked(snap: &Snapshot<'_>, action: u16) -> bool {
    checked_action(snap.graph, snap.policy, action)
}

pub(crate) fn checked_action(graph: &Graph, policy: &Policy, action: u16) -> bool {
    action != NONE && policy.params.method != Method::Random && graph.maps.constrained(action)
}

/// The validity test an action under way must pass to continue: the grown (keeping)
/// circles under the timing model, the start circles under the paper's decision and the
/// random baselines.
fn keep_test(graph: &Graph, policy: &Policy, action: u16, cfg: &Config) -> Validity {
    if timed(graph, policy) {
        graph.maps.keeping(action, cfg)
    } else {
        graph.maps.validity(action, cfg)
    }
}

/// Between decisions: a constrained action continues only while its validity test passes
/// (its target is refreshed); otherwise it ends.
pub(crate) fn validate(snap: &Snapshot<'_>, i: usize, s: &mut Scratch) -> Outcome {
    let a = &snap.agents[i];
    if !checked(snap, a.action) {
        return Outcome::of(a.action, a.target, DecisionStats::default());
    }
    snap.configure(i, s);
    validate_configured(snap, i, s)
}

/// [`validate`] once `s.config` holds agent `i`'s configuration.
fn validate_configured(snap: &Snapshot<'_>, i: usize, s: &Scratch) -> Outcome {
    let a = &snap.agents[i];
    if !checked(snap, a.action) {
        return Outcome::of(a.action, a.target, DecisionStats::default());
    }
    match keep_test(snap.graph, snap.policy, a.action, &s.config) {
        Validity::Invalid => Outcome::of(
            NONE,
            None,
            DecisionStats {
                ended_invalid: 1,
                ..DecisionStats::default()
            },
        ),
        v => Outcome::of(
            a.action,
            v.target().and_then(|st| snap.target_of(s, st)),
            DecisionStats::default(),
        ),
    }
}

/// Steps 2 to 4 of a decision from `current` (`age` old, deciding every `every` frames)
/// on the configuration in `s.config`, into `s.scores`: [`timed_scores`] or the paper's
/// kernel scores. Returns the decision's counters and the factor its probability of
/// leaving is scaled by ([`probabilities`]).
pub(crate) fn candidate_scores(
    graph: &Graph,
    policy: &Policy,
    own: &[f64],
    current: u16,
    age: Option<Age>,
    every: u32,
    s: &mut Scratch,
) -> (DecisionStats, f64) {
    let out = if timed(graph, policy) {
        let st = timed_scores(graph, policy, own, current, age, every, s);
        (st, 1.0)
    } else {
        let st = kernel_scores(graph, policy, own, current, s);
        let delta = f64::from(graph.extract.delta_frames.max(1));
        (st, f64::from(every) / delta)
    };
    // `none` is always possible and never scores zero unless the user zeroed its weight.
    if !s.scores.iter().any(|(k, _)| *k == NONE) {
        s.scores.push((NONE, 0.0));
    }
    let none_w = policy.weight(own, NONE);
    for (k, v) in s.scores.iter_mut() {
        if *k == NONE && *v <= 0.0 && none_w > 0.0 {
            *v = 1e-6 * none_w;
        }
    }
    out
}

/// The paper's steps 2 to 4 (and the random baselines'): the
/// weighted score of every candidate action, into `s.scores`. Candidates failing their
/// validity test are left out; the current action's continuation is refused when no
/// representative of its self-edge is similar; `none` is always a candidate and scores
/// above zero unless its weight is zero. `own` are the agent's own weights (empty: 1).
fn kernel_scores(
    graph: &Graph,
    policy: &Policy,
    own: &[f64],
    current: u16,
    s: &mut Scratch,
) -> DecisionStats {
    let mut stats = DecisionStats {
        decisions: 1,
        ..DecisionStats::default()
    };
    s.scores.clear();
    s.chances.clear();
    let p = &policy.params;
    match p.method {
        Method::Graph => {
            graph.edge_scores(
                current,
                &s.config,
                p.exhaustive,
                false,
                &mut s.edges,
                &mut s.raw,
            );
            stats.scored = std::mem::take(&mut s.edges.scored);
            for &(k, raw) in &s.raw {
                if k == current && k != NONE && raw <= 0.0 {
                    stats.continuation_refused += 1;
                    continue;
                }
                s.scores.push((k, raw * policy.weight(own, k)));
            }
        }
        // (The prior baseline is timed: `candidate_scores` never sends it here.)
        Method::Random | Method::RandomValidity | Method::Prior => {
            for (k, &f) in policy.frequencies.iter().enumerate() {
                let k = k as u16;
                if f <= 0.0 {
                    continue;
                }
                if p.method == Method::RandomValidity
                    && k != NONE
                    && !graph.maps.valid(k, &s.config)
                {
                    continue;
                }
                s.scores.push((k, f * policy.weight(own, k)));
            }
        }
    }
    stats
}

/// Whether a decision of `policy` uses the timing model (`docs/method.md`, "When and for
/// how long"): the graph in learned timing, and the prior baseline.
fn timed(graph: &Graph, policy: &Policy) -> bool {
    match policy.params.method {
        Method::Prior => true,
        Method::Graph => graph.timing.params.mode.learned(),
        Method::Random | Method::RandomValidity => false,
    }
}

/// How old the current action is at a decision: frames since it began, and whether no
/// earlier decision could have ended it (the first past its minimal length).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Age {
    pub elapsed: f64,
    pub first: bool,
}

/// Steps 2 to 4 of a decision in the timing model, into `s.scores` (weighted, to be
/// normalised): from `none`, the valid actions' learned start rates over the `every`
/// frames to the next decision, each times its evidence ratio (the graph) or 1 (the
/// prior); from an action, its learned chance of ending now (`age`; without it the
/// node's average), times the evidence ratio of leaving, shared among the valid
/// destinations by their rates. An action whose validity fails ends.
fn timed_scores(
    graph: &Graph,
    policy: &Policy,
    own: &[f64],
    current: u16,
    age: Option<Age>,
    every: u32,
    s: &mut Scratch,
) -> DecisionStats {
    let mut stats = DecisionStats {
        decisions: 1,
        ..DecisionStats::default()
    };
    let p = &policy.params;
    let t = &graph.timing;
    let evidence = p.method == Method::Graph;
    s.raw.clear();
    if evidence {
        graph.edge_scores(
            current,
            &s.config,
            p.exhaustive,
            true,
            &mut s.edges,
            &mut s.raw,
        );
        stats.scored = std::mem::take(&mut s.edges.scored);
    }
    let key = evidence.then(|| coarse_of(&s.config, &graph.maps));
    let raw = &s.raw;
    let total: f64 = raw.iter().map(|r| r.1).sum();
    let score = |k: u16| raw.iter().find(|r| r.0 == k).map_or(0.0, |r| r.1);
    let ratio = |k: u16| {
        if evidence {
            t.evidence_ratio(score(k), total, t.horizon_share(current, key, k))
        } else {
            1.0
        }
    };
    // The valid destinations and their per-frame rates.
    s.scores.clear();
    for k in 0..graph.actions.len() as u16 {
        if k == current || !t.can_switch(current, k) {
            continue;
        }
        if k != NONE && !graph.maps.valid(k, &s.config) {
            continue;
        }
        s.scores
            .push((k, t.switch_rate(current, key, k) * ratio(k)));
    }
    let rates: f64 = s.scores.iter().map(|x| x.1).sum();
    let d = f64::from(every.max(1));
    if current == NONE {
        // Rates per frame of `none`: a start with chance rate × d at a decision d frames
        // from the next keeps the starts per frame of `none` (a start that does not
        // happen waits d frames).
        let start = (rates * d).min(1.0);
        for x in s.scores.iter_mut() {
            x.1 = if rates > 0.0 {
                start * x.1 / rates
            } else {
                0.0
            };
        }
        s.scores.push((NONE, 1.0 - start));
    } else {
        let leave = if checked_action(graph, policy, current)
            && graph.maps.keeping(current, &s.config) == Validity::Invalid
        {
            1.0
        } else {
            let delta = f64::from(graph.extract.delta_frames.max(1));
            let base = 1.0 - t.horizon_share(current, key, current);
            let hazard = age
                .and_then(|a| t.hazard(current, a.elapsed, d, a.first))
                .unwrap_or_else(|| 1.0 - (1.0 - base).powf(d / delta));
            let r = if evidence {
                t.evidence_ratio(total - score(current), total, base)
            } else {
                1.0
            };
            (hazard * r).clamp(0.0, 1.0)
        };
        if rates > 0.0 {
            for x in s.scores.iter_mut() {
                x.1 = leave * x.1 / rates;
            }
        } else {
            s.scores.clear();
            s.scores.push((NONE, leave));
        }
        if leave < 1.0 {
            s.scores.push((current, 1.0 - leave));
        }
    }
    s.chances.clone_from(&s.scores);
    for (k, v) in s.scores.iter_mut() {
        *v *= policy.weight(own, *k);
    }
    stats
}

/// Step 5, first half: scores into probabilities, in place. With `leave_factor` ≠ 1 (a
/// decision every d ≠ Δ frames: d/Δ) the probability of leaving `current`, when it may
/// stay, is scaled by it. False (and `scores` untouched) when every score is zero.
pub(crate) fn probabilities(scores: &mut [(u16, f64)], current: u16, leave_factor: f64) -> bool {
    let total: f64 = scores.iter().map(|(_, v)| v).sum();
    if total <= 0.0 {
        return false;
    }
    let stay = scores.iter().position(|(k, _)| *k == current);
    scores.iter_mut().for_each(|p| p.1 /= total);
    if let (Some(si), true) = (stay, (leave_factor - 1.0).abs() > 1e-12) {
        let leave: f64 = scores
            .iter()
            .enumerate()
            .filter(|(j, _)| *j != si)
            .map(|(_, p)| p.1)
            .sum();
        let scaled = (leave * leave_factor).min(1.0);
        let r = if leave > 0.0 { scaled / leave } else { 0.0 };
        for (j, p) in scores.iter_mut().enumerate() {
            if j != si {
                p.1 *= r;
            }
        }
        scores[si].1 = 1.0 - scaled;
    }
    true
}

/// Step 5, second half: the action whose share of [0, 1) holds `u`.
pub(crate) fn draw(probs: &[(u16, f64)], u: f64) -> u16 {
    let mut acc = 0.0;
    for &(k, p) in probs {
        acc += p;
        if u < acc {
            return k;
        }
    }
    probs.last().map_or(NONE, |p| p.0)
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
    if current != NONE && elapsed < i64::from(min_len) {
        // Too young to end, unless it became invalid.
        let mut o = validate_configured(snap, i, s);
        if o.action == current {
            o.stats.get_or_insert_default().held_min_len = 1;
        }
        return o;
    }
    let age = Age {
        elapsed: elapsed as f64,
        first: elapsed - i64::from(every) < i64::from(min_len),
    };
    let (stats, factor) =
        candidate_scores(g, snap.policy, &a.weights, current, Some(age), every, s);
    let mut rng = a.rng.clone();
    let u = unit_from_bits(rng.next_u64());
    let chosen = if probabilities(&mut s.scores, current, factor) {
        draw(&s.scores, u)
    } else {
        NONE
    };
    let target = if chosen == NONE {
        None
    } else if chosen == current {
        keep_test(g, snap.policy, chosen, &s.config)
            .target()
            .and_then(|st| snap.target_of(s, st))
    } else {
        g.maps
            .validity(chosen, &s.config)
            .target()
            .and_then(|st| snap.target_of(s, st))
    };
    let explain = if snap.policy.params.explain {
        vec![explain(snap, i, s, current, chosen, target, u)]
    } else {
        Vec::new()
    };
    Outcome {
        action: chosen,
        target,
        rng: Some(rng.get_word_pos()),
        stats: boxed(stats),
        explain,
        changed: false,
        plan: None,
        due: i64::MAX,
        evaluated: false,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn probabilities_scale_leaving_and_draw_follows_them() {
        let mut p = vec![(0u16, 1.0), (3, 3.0)];
        assert!(probabilities(&mut p, 3, 1.0));
        assert_eq!(p, vec![(0, 0.25), (3, 0.75)]);
        // Deciding twice as often halves the chance of leaving action 3.
        let mut p = vec![(0u16, 1.0), (3, 3.0)];
        assert!(probabilities(&mut p, 3, 0.5));
        assert!((p[0].1 - 0.125).abs() < 1e-15 && (p[1].1 - 0.875).abs() < 1e-15);
        assert_eq!(draw(&p, 0.1), 0);
        assert_eq!(draw(&p, 0.2), 3);
        assert_eq!(draw(&p, 0.999_999), 3);
        let mut zero = vec![(0u16, 0.0), (1, 0.0)];
        assert!(!probabilities(&mut zero, 0, 1.0));
    }
}
