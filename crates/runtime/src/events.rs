//! The learned timing decided on events (`docs/method.md`, "Deciding on events"): an
//! agent evaluates its timing model only when something it depends on changes, and
//! otherwise waits for the change its last evaluation scheduled.
//!
//! - An action's length is drawn when it starts, from the learned durations with the
//!   hazard scaled by the evidence of leaving and the weights; its keeping test still ends
//!   it early.
//! - From `none`, the frames to the next start are drawn from the current per-frame
//!   hazard (the valid actions' start rates times their evidence ratios), so the starts
//!   per frame of `none` are the training's.
//! - Both are drawn again only when the coarse configuration, the valid actions or the
//!   weights change, and at least every `refresh` frames; the kernel evidence is computed
//!   at those evaluations only. An agent at `none` takes its stimuli in at its decision
//!   frames only (every Δ at its phase), where its starts are drawn. Proportional
//!   hazards make the redraw exact: the remaining length is drawn conditional on the age
//!   reached.

use crowdfit_maps::Validity;
use crowdfit_traj::{NONE, unit_from_bits};
use rand_chacha::ChaCha8Rng;
use rand_core::Rng;

use crate::Method;
use crate::agent::{Plan, Scratch, Snapshot};
use crate::decide::{DecisionStats, Outcome, checked_action};
use crate::explain::explain;
use crate::inputs::TargetId;
use crate::look::Sig;

/// An agent's generator, drawn from lazily: the outcome carries it back once used.
struct Draws<'a> {
    base: &'a ChaCha8Rng,
    rng: Option<ChaCha8Rng>,
}

impl Draws<'_> {
    /// A uniform draw in [0, 1).
    fn unit(&mut self) -> f64 {
        let base = self.base;
        let r = self.rng.get_or_insert_with(|| base.clone());
        unit_from_bits(r.next_u64())
    }
}

/// Evaluates agent `i`'s timing from `current` (which it has been in since `since`) at
/// the snapshot's frame, on `s.config` (built here) and `sig`: the schedule of its next
/// change. `fresh`: `current` began at this frame (a start from `none` or an end cannot
/// happen before the next). Leaves the candidates' per-frame chances in `s.chances` and
/// returns the plan and the uniform draw that scheduled it.
#[allow(clippy::too_many_arguments)]
fn evaluate(
    snap: &Snapshot<'_>,
    i: usize,
    s: &mut Scratch,
    current: u16,
    since: i64,
    fresh: bool,
    sig: Option<Sig>,
    draws: &mut Draws<'_>,
    stats: &mut DecisionStats,
) -> (Plan, f64) {
    let g = snap.graph;
    let policy = snap.policy;
    let p = &policy.params;
    let t = &g.timing;
    let rt = &policy.rates;
    let own = &snap.agents[i].weights;
    let frame = snap.frame;
    let phase = snap.agents[i].phase;
    stats.decisions += 1;
    // Blind (`sig` None, the agent off): no stimuli, no evidence, every action possible
    // at the training's rates over all frames.
    let blind = sig.is_none();
    let evidence = p.method == Method::Graph && !blind;
    let exact = p.kernel_query == Some(crate::KernelQuery::Exact) || p.exhaustive;
    if evidence {
        if exact || p.explain {
            snap.configure(i, s);
        } else {
            // The evidence table reads each trajectory's first and last samples only.
            snap.configure_ends(i, s);
        }
    }
    s.raw.clear();
    if evidence {
        if exact {
            g.edge_scores(
                current,
                &s.config,
                p.exhaustive,
                true,
                &mut s.edges,
                &mut s.raw,
            );
        } else {
            g.edge_scores_table(current, &s.config, &mut s.edges, &mut s.raw);
        }
        stats.scored += std::mem::take(&mut s.edges.scored);
        stats.table_hits += std::mem::take(&mut s.edges.hits);
        stats.table_misses += std::mem::take(&mut s.edges.misses);
    }
    let key = sig.filter(|_| evidence).map(|sig| usize::from(sig.coarse));
    let raw = &s.raw;
    let total: f64 = raw.iter().map(|r| r.1).sum();
    let score = |k: u16| raw.iter().find(|r| r.0 == k).map_or(0.0, |r| r.1);
    let ratio = |k: u16| {
        if evidence {
            t.evidence_ratio(score(k), total, rt.horizon_share(current, key, k))
        } else {
            1.0
        }
    };
    // The valid destinations and their per-frame rates, before the weights.
    let mut dest: Vec<(u16, f64)> = Vec::new();
    for k in 0..g.actions.len() as u16 {
        if k == current || !rt.can_switch(current, k) {
            continue;
        }
        if blind {
            dest.push((k, rt.blind_rate(current, k)));
            continue;
        }
        if k != NONE && !g.maps.valid(k, &s.light) {
            continue;
        }
        dest.push((k, rt.switch_rate(current, key, k) * ratio(k)));
    }
    let rates: f64 = dest.iter().map(|x| x.1).sum();
    s.chances.clone_from(&dest);
    let u = draws.unit();
    let v = 1.0 - u;
    // The weights tilt the chances over a horizon Δ, as they tilt a decision every Δ
    // frames on a clock (so they mean what they meant there); the schedule then spreads
    // that chance over the frames. With every weight 1 the schedule is the learned one.
    let delta = f64::from(g.extract.delta_frames.max(1));
    let due = if current == NONE {
        let start = (delta * rates).min(1.0);
        for c in s.chances.iter_mut() {
            c.1 = if rates > 0.0 {
                start * c.1 / rates
            } else {
                0.0
            };
        }
        s.chances.push((NONE, 1.0 - start));
        none_floor(&mut s.chances, policy.weight(own, NONE));
        let tilted = tilt(&s.chances, |k| policy.weight(own, k), NONE);
        // The start is drawn as a clock draws it: at the agent's decision frames (every
        // Δ, at its phase), each with that chance; the number of decisions until it is
        // geometric, so it is drawn at once. (Per frame at tilted/Δ the starts fell
        // short of the clock's by 6–10% and lost fidelity on 6 of the 8 matrix rows;
        // `docs/results.md`, "Deciding on events and levels of detail".)
        let d = delta as i64;
        let mut first = frame + i64::from(fresh);
        let r = (first + i64::from(phase)).rem_euclid(d);
        if r != 0 {
            first += d - r;
        }
        crate::timing::frames_until(tilted, v).map_or(i64::MAX, |k| {
            first.saturating_add((k as i64).saturating_mul(d))
        })
    } else {
        let base = 1.0 - rt.horizon_share(current, key, current);
        let leave = if evidence {
            t.evidence_ratio(total - score(current), total, base)
        } else {
            1.0
        };
        if rates <= 0.0 {
            dest = vec![(NONE, 1.0)];
        }
        // Without learned durations: the node's per-frame hazard.
        let fallback = 1.0 - (1.0 - base.clamp(0.0, 1.0)).powf(1.0 / delta);
        let age = (frame - since).max(0) as u64;
        let min_len = g
            .nodes
            .get(usize::from(current))
            .map_or(0, |n| u64::from(n.min_len_frames));
        // The chance of ending within Δ, learned (l1) and with the evidence (the hazard
        // times the evidence ratio of leaving).
        let l1 = t.window_leave(current, age, delta, fallback);
        let l = (l1 * leave).clamp(0.0, 1.0);
        s.chances.clear();
        s.chances.extend(
            dest.iter()
                .map(|&(k, r)| (k, l * r / rates.max(f64::MIN_POSITIVE))),
        );
        if rates <= 0.0 {
            s.chances = vec![(NONE, l)];
        }
        s.chances.push((current, 1.0 - l));
        none_floor(&mut s.chances, policy.weight(own, NONE));
        // Window by window, the learned chance of ending with the evidence, tilted by
        // the weights as the first window's is.
        let weighted_dest: f64 = dest.iter().map(|&(k, r)| r * policy.weight(own, k)).sum();
        let plain_dest: f64 = dest.iter().map(|&(_, r)| r).sum();
        let mean_w = if plain_dest > 0.0 {
            weighted_dest / plain_dest
        } else {
            0.0
        };
        let own_w = policy.weight(own, current);
        let tilted = |l1: f64| {
            let l = (l1 * leave).clamp(0.0, 1.0);
            let (a, b) = (l * mean_w, (1.0 - l) * own_w);
            if a + b > 0.0 { a / (a + b) } else { 0.0 }
        };
        t.draw_length(current, age, delta, tilted, fallback, v)
            .map_or(i64::MAX, |l| since.saturating_add(l.max(min_len) as i64))
    };
    let plan = Plan {
        due,
        refresh: frame.saturating_add(policy.refresh_frames),
        sig,
        generation: policy.generation,
        dest,
    };
    (plan, u)
}

/// `none` never has no chance unless its weight is zero: a decision's floor
/// (`docs/runtime.md`, "A decision", step 5).
fn none_floor(chances: &mut Vec<(u16, f64)>, none_w: f64) {
    if !chances.iter().any(|c| c.0 == NONE) {
        chances.push((NONE, 0.0));
    }
    for c in chances.iter_mut() {
        if c.0 == NONE && c.1 <= 0.0 && none_w > 0.0 {
            c.1 = 1e-6;
        }
    }
}

/// The chance of leaving `stay` once `chances` (the candidates' chances over Δ, `stay`'s
/// among them) are multiplied by their weights and normalised: a clock's decision.
fn tilt(chances: &[(u16, f64)], weight: impl Fn(u16) -> f64, stay: u16) -> f64 {
    let (mut leave, mut total) = (0.0, 0.0);
    for &(k, c) in chances {
        let w = c * weight(k);
        total += w;
        if k != stay {
            leave += w;
        }
    }
    if total > 0.0 { leave / total } else { 0.0 }
}

/// The action a change draws from `dest` (per-frame rates) weighted by the agent's
/// weights, by `u` in [0, 1); with the normalised shares in `s.scores`.
fn destination(snap: &Snapshot<'_>, i: usize, dest: &[(u16, f64)], u: f64, s: &mut Scratch) -> u16 {
    let own = &snap.agents[i].weights;
    s.scores.clear();
    s.scores.extend(
        dest.iter()
            .map(|&(k, l)| (k, l * snap.policy.weight(own, k))),
    );
    let total: f64 = s.scores.iter().map(|d| d.1).sum();
    if total <= 0.0 {
        s.scores.clear();
        return NONE;
    }
    s.scores.iter_mut().for_each(|x| x.1 /= total);
    crate::decide::draw(&s.scores, u)
}

/// An explanation being gathered (when the fitter records them).
struct Told<'a> {
    on: bool,
    out: Vec<crate::Explanation>,
    snap: &'a Snapshot<'a>,
    i: usize,
}

impl Told<'_> {
    /// An evaluation from `from`: its per-frame chances are in `s.chances`.
    fn evaluation(
        &mut self,
        s: &mut Scratch,
        from: u16,
        target: Option<TargetId>,
        draw: f64,
        due: i64,
    ) {
        if !self.on {
            return;
        }
        let own = &self.snap.agents[self.i].weights;
        let policy = self.snap.policy;
        s.scores.clear();
        s.scores.extend(
            s.chances
                .iter()
                .map(|&(k, c)| (k, c * policy.weight(own, k))),
        );
        let total: f64 = s.scores.iter().map(|x| x.1).sum();
        if total > 0.0 {
            s.scores.iter_mut().for_each(|x| x.1 /= total);
        }
        let mut e = explain(self.snap, self.i, s, from, from, target, draw);
        e.due = (due != i64::MAX).then_some(due);
        self.out.push(e);
    }

    /// A change from `from` to `to`: the shares of its draw are in `s.scores` and the
    /// rates in `dest`.
    fn change(
        &mut self,
        s: &mut Scratch,
        dest: &[(u16, f64)],
        from: u16,
        to: u16,
        target: Option<TargetId>,
        draw: f64,
    ) {
        if !self.on {
            return;
        }
        // (The explanation reads the agent's configuration, which this frame may not
        // have built yet.)
        self.snap.configure(self.i, s);
        s.chances.clear();
        s.chances.extend_from_slice(dest);
        let e = explain(self.snap, self.i, s, from, to, target, draw);
        self.out.push(e);
    }
}

/// Agent `i`'s frame under the learned timing on events: its keeping test, an
/// evaluation when its stimuli or weights changed (or its refresh is due), and the
/// change its plan scheduled for this frame.
pub(crate) fn step(snap: &Snapshot<'_>, i: usize, s: &mut Scratch, every: u32) -> Outcome {
    let a = &snap.agents[i];
    let g = snap.graph;
    let frame = snap.frame;
    let mut stats = DecisionStats::default();
    let warm = a.frames_present > u64::from(g.extract.history_frames);
    if !warm {
        // Without a history its stimuli cannot be looked at: an agent back from being
        // off goes on blind until it has one.
        return if a.evaluated && frame >= a.plan.due {
            step_blind(snap, i, s)
        } else {
            Outcome::of(a.action, a.target, stats)
        };
    }
    if !a.evaluated && (frame + i64::from(a.phase)).rem_euclid(i64::from(every.max(1))) != 0 {
        // Not evaluated yet (staggered as a clock's first decisions are).
        return Outcome::of(a.action, a.target, stats);
    }
    // From `none`, a changed stimulus is taken in at the agent's next decision frame
    // (every Δ at its phase), where a clock would take it in and where starts are drawn
    // anyway, and it looks only there. An action under way looks every frame (its
    // keeping test, and its length drawn again when its stimuli change). Reduced detail
    // looks less often still.
    let looks = if a.action == NONE {
        a.look_every.max(g.extract.delta_frames.max(1))
    } else {
        a.look_every.max(1)
    };
    if looks > 1
        && a.plan.sig.is_some()
        && frame < a.plan.due
        && (frame + i64::from(a.phase)).rem_euclid(i64::from(looks)) != 0
    {
        // Between looks only a change due happens.
        return Outcome::of(a.action, a.target, stats);
    }
    snap.configure_light(i, s);
    let sig = snap
        .policy
        .checker
        .signature(&s.light, snap.policy.params.method == Method::Graph);
    let mut draws = Draws {
        base: &a.rng,
        rng: None,
    };
    let mut told = Told {
        on: snap.policy.params.explain,
        out: Vec::new(),
        snap,
        i,
    };
    let mut action = a.action;
    let mut since = a.since;
    let mut target = a.target;
    let mut plan: Option<Plan> = None;
    // 1. The keeping test of an action under way.
    if checked_action(g, snap.policy, action) {
        match g.maps.keeping(action, &s.light) {
            Validity::Invalid => {
                stats.ended_invalid += 1;
                action = NONE;
                since = frame;
                target = None;
                let (p, u) = evaluate(
                    snap,
                    i,
                    s,
                    NONE,
                    frame,
                    true,
                    Some(sig),
                    &mut draws,
                    &mut stats,
                );
                told.evaluation(s, NONE, None, u, p.due);
                plan = Some(p);
            }
            v => target = v.target().and_then(|st| snap.target_of(s, st)),
        }
    }
    // 2. An evaluation when what the last one saw changed.
    if plan.is_none() {
        let p = &a.plan;
        if p.sig != Some(sig) || frame >= p.refresh || p.generation != snap.policy.generation {
            if p.sig.is_some() && p.sig != Some(sig) {
                stats.stimuli_changed += 1;
            } else if p.sig.is_some() {
                stats.refreshed += 1;
            }
            let (p, u) = evaluate(
                snap,
                i,
                s,
                action,
                since,
                false,
                Some(sig),
                &mut draws,
                &mut stats,
            );
            told.evaluation(s, action, target, u, p.due);
            plan = Some(p);
        }
    }
    // 3. The change due now.
    for _ in 0..2 {
        let current = plan.as_ref().unwrap_or(&a.plan);
        if frame < current.due {
            break;
        }
        let dest = current.dest.clone();
        let u = draws.unit();
        stats.decisions += 1;
        let next = destination(snap, i, &dest, u, s);
        if next != NONE && !g.maps.valid(next, &s.light) {
            // What it saw changed without the signature showing it: evaluate again.
            let (p, u) = evaluate(
                snap,
                i,
                s,
                action,
                since,
                false,
                Some(sig),
                &mut draws,
                &mut stats,
            );
            told.evaluation(s, action, target, u, p.due);
            plan = Some(p);
            continue;
        }
        let new_target = if next == NONE {
            None
        } else {
            g.maps
                .validity(next, &s.light)
                .target()
                .and_then(|st| snap.target_of(s, st))
        };
        if next == action {
            // Nothing to change to: schedule again.
            let (p, u) = evaluate(
                snap,
                i,
                s,
                action,
                since,
                false,
                Some(sig),
                &mut draws,
                &mut stats,
            );
            told.evaluation(s, action, target, u, p.due);
            plan = Some(p);
            break;
        }
        told.change(s, &dest, action, next, new_target, u);
        action = next;
        since = frame;
        target = new_target;
        let (p, u) = evaluate(
            snap,
            i,
            s,
            next,
            frame,
            true,
            Some(sig),
            &mut draws,
            &mut stats,
        );
        told.evaluation(s, next, target, u, p.due);
        plan = Some(p);
        break;
    }
    let _ = since;
    Outcome {
        action,
        target,
        rng: draws.rng.map(|r| r.get_word_pos()),
        stats: crate::decide::boxed(stats),
        explain: told.out,
        changed: false,
        plan: plan.map(Box::new),
        due: i64::MAX,
        evaluated: false,
    }
}

/// An agent's frame without its stimuli (its detail off, or back from off without a
/// history yet): only the change its plan has due, drawn blind, and a blind evaluation
/// of an agent never evaluated. Its action names no target.
pub(crate) fn step_blind(snap: &Snapshot<'_>, i: usize, s: &mut Scratch) -> Outcome {
    let a = &snap.agents[i];
    let frame = snap.frame;
    let mut stats = DecisionStats::default();
    let mut draws = Draws {
        base: &a.rng,
        rng: None,
    };
    let mut action = a.action;
    let mut plan = None;
    if !a.evaluated {
        let (p, _) = evaluate(
            snap, i, s, action, a.since, false, None, &mut draws, &mut stats,
        );
        plan = Some(p);
    }
    let current = plan.as_ref().unwrap_or(&a.plan);
    if frame >= current.due {
        let u = draws.unit();
        stats.decisions += 1;
        let next = destination(snap, i, &current.dest, u, s);
        let (from, fresh) = if next == action {
            (a.since, false)
        } else {
            (frame, true)
        };
        action = next;
        let (p, _) = evaluate(snap, i, s, next, from, fresh, None, &mut draws, &mut stats);
        plan = Some(p);
    }
    Outcome {
        action,
        target: None,
        rng: draws.rng.map(|r| r.get_word_pos()),
        stats: crate::decide::boxed(stats),
        explain: Vec::new(),
        changed: false,
        plan: plan.map(Box::new),
        due: i64::MAX,
        evaluated: false,
    }
}
