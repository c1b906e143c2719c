//! Why a decision went as it did: every candidate's score, weight, probability and
//! validity verdict, and the training examples behind its score.

use crowdfit_cluster::EdgeScore;
use crowdfit_maps::Validity;
use crowdfit_traj::NONE;

use crate::ActionId;
use crate::agent::{Scratch, Snapshot};
use crate::explanation::{Candidate, EVIDENCE, Evidence, Explanation, Verdict};
use crate::inputs::TargetId;
use crate::params::Method;

/// Explains the decision agent `i` just made from `current`: `s` holds its configuration
/// and, in `s.scores`, the candidates' probabilities.
pub(crate) fn explain(
    snap: &Snapshot<'_>,
    i: usize,
    s: &Scratch,
    current: u16,
    chosen: u16,
    target: Option<TargetId>,
    draw: f64,
) -> Explanation {
    let g = snap.graph;
    let a = &snap.agents[i];
    let p = &snap.policy.params;
    let probability = |k: u16| {
        s.scores
            .iter()
            .find(|(c, _)| *c == k)
            .map_or(0.0, |(_, v)| *v)
    };
    let timed = !s.chances.is_empty();
    let chance = |k: u16| timed.then(|| s.chances.iter().find(|c| c.0 == k).map_or(0.0, |c| c.1));
    let verdict = |k: u16| -> Verdict {
        if k == NONE {
            return Verdict::Unconstrained;
        }
        // An action under way is judged by its keeping test in the timing model.
        let v = if timed && k == current {
            g.maps.keeping(k, &s.config)
        } else {
            g.maps.validity(k, &s.config)
        };
        match v {
            Validity::Invalid => Verdict::Invalid,
            Validity::Undirected => Verdict::Unconstrained,
            Validity::Directed(st) => Verdict::Directed(snap.target_of(s, st)),
        }
    };
    let mut candidates = Vec::new();
    match p.method {
        Method::Graph => {
            let node = g.nodes.get(current as usize).or_else(|| g.nodes.first());
            let sc = g.cluster.scoring(&g.topology);
            let mut prepared = crowdfit_cluster::Prepared::default();
            let mut w = Vec::new();
            let mut terms = Vec::new();
            for &ei in node.map(|n| n.out_edges.as_slice()).unwrap_or(&[]) {
                let e = &g.edges[ei as usize];
                let k = e.to;
                let validity = verdict(k);
                let mut evidence = Vec::new();
                let score = match (&e.score, validity) {
                    (_, Verdict::Invalid) => 0.0,
                    (EdgeScore::Constant(c), _) => *c,
                    (EdgeScore::Clustered(c), _) => {
                        g.cluster.weights(&g.maps, k, &s.config, &mut w);
                        prepared.reset(&g.cluster.sim, &s.config, &w);
                        let q = crowdfit_cluster::Query::new(&s.config, &prepared);
                        c.contributions(&sc, q, &mut terms);
                        let total = terms.iter().map(|t| t.1).sum();
                        terms.sort_by(|x, y| y.1.total_cmp(&x.1).then(x.0.cmp(&y.0)));
                        for &(r, v) in terms.iter().take(EVIDENCE) {
                            if v <= 0.0 {
                                break;
                            }
                            let o = c.origins.get(r as usize).copied().unwrap_or_default();
                            let src = g.sources.get(usize::from(o.scene));
                            evidence.push(Evidence {
                                source: src.map(|s| s.name.clone()).unwrap_or_default(),
                                person: src
                                    .and_then(|s| s.people.get(o.track as usize))
                                    .cloned()
                                    .unwrap_or_default(),
                                frame: o.frame,
                                examples: c.weights.get(r as usize).copied().unwrap_or(0.0),
                                contribution: v,
                            });
                        }
                        total
                    }
                };
                candidates.push(Candidate {
                    action: ActionId(k),
                    validity,
                    score,
                    weight: snap.policy.weight(&a.weights, k),
                    probability: probability(k),
                    chance: chance(k),
                    continuation_refused: k == current
                        && k != NONE
                        && g.timing.params.mode == crate::TimingMode::Paper
                        && validity != Verdict::Invalid
                        && score <= 0.0,
                    evidence,
                });
            }
        }
        Method::Prior => {}
        Method::Random | Method::RandomValidity => {
            for (k, &f) in snap.policy.frequencies.iter().enumerate() {
                let k = k as u16;
                if f <= 0.0 {
                    continue;
                }
                candidates.push(Candidate {
                    action: ActionId(k),
                    validity: verdict(k),
                    score: f,
                    weight: snap.policy.weight(&a.weights, k),
                    probability: probability(k),
                    chance: None,
                    continuation_refused: false,
                    evidence: Vec::new(),
                });
            }
        }
    }
    // The timing model's candidates that are no out-edge (a learned switch the horizon
    // never saw), and `none`.
    let extra: Vec<u16> = s
        .chances
        .iter()
        .map(|c| c.0)
        .chain(std::iter::once(NONE))
        .collect();
    for k in extra {
        if candidates.iter().any(|c| c.action.0 == k) {
            continue;
        }
        candidates.push(Candidate {
            action: ActionId(k),
            validity: verdict(k),
            score: 0.0,
            weight: snap.policy.weight(&a.weights, k),
            probability: probability(k),
            chance: chance(k),
            continuation_refused: false,
            evidence: Vec::new(),
        });
    }
    if timed {
        // In the order of the draw; the candidates it left out (invalid) after.
        candidates.sort_by_key(|c| {
            s.scores
                .iter()
                .position(|x| x.0 == c.action.0)
                .unwrap_or(usize::MAX)
        });
    }
    Explanation {
        agent: a.id,
        frame: snap.frame,
        from: ActionId(current),
        chosen: ActionId(chosen),
        target,
        draw,
        candidates,
        due: None,
    }
}
