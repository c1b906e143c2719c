//! Why a decision went as it did: every candidate's score, weight, probability and
//! validity verdict, and the training examples behind its score.

use crowdfit_cluster::EdgeScore;
use crowdfit_maps::Validity;
use crowdfit_traj::NONE;

use crate::ActionId;
use crate::agent::{Scratch, Snapshot, TargetId};
use crate::params::Method;

/// How many representatives [`Candidate::evidence`] lists, at most.
pub const EVIDENCE: usize = 3;

/// One decision of one agent, explained ([`crate::Fitter::explain`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Explanation {
    /// The agent.
    pub agent: u64,
    /// The graph frame of the decision.
    pub frame: i64,
    /// The action the agent was doing.
    pub from: ActionId,
    /// The action drawn.
    pub chosen: ActionId,
    /// Whom or what the chosen action is directed at.
    pub target: Option<TargetId>,
    /// The uniform draw in [0, 1) that picked it from the probabilities.
    pub draw: f64,
    /// Every out-edge of `from` (and `none`), in edge order; under the timing model every
    /// candidate of the draw, in its order, then the invalid out-edges.
    pub candidates: Vec<Candidate>,
}

/// A candidate action of a decision.
#[derive(Debug, Clone, PartialEq)]
pub struct Candidate {
    /// The action.
    pub action: ActionId,
    /// Its validity verdict for the agent's configuration.
    pub validity: Verdict,
    /// The edge's raw score: the kernel sum over its representatives (or its constant;
    /// the training frequency under the random baselines). 0 for an invalid candidate.
    pub score: f64,
    /// What the score was multiplied by: global × agent × W_none (for `none`).
    pub weight: f64,
    /// Its probability in the draw (0 when invalid or refused).
    pub probability: f64,
    /// Under the timing model (`docs/method.md`, "When and for how long"; also the prior
    /// baseline): its chance before the weights, the learned start or end chance over
    /// the frames to the next decision times its evidence ratio; the probability is
    /// chance × weight over the sum of those. `None` under the paper's decision and the
    /// random baselines, whose probabilities follow `score` × `weight`.
    pub chance: Option<f64>,
    /// The action was the current one and may not continue: no representative of its
    /// self-edge was similar.
    pub continuation_refused: bool,
    /// The representatives that contributed most to the score, largest first.
    pub evidence: Vec<Evidence>,
}

/// A validity verdict.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Verdict {
    /// The action's validity test fails: it is not a candidate.
    Invalid,
    /// The action has no validity region.
    Unconstrained,
    /// The test passes, directed at this stimulus.
    Directed(Option<TargetId>),
}

/// A training example behind a score: a representative and where it came from.
#[derive(Debug, Clone, PartialEq)]
pub struct Evidence {
    /// The training video's name ([`crate::Graph::sources`]).
    pub source: String,
    /// The person's id in that video.
    pub person: String,
    /// The frame t of the example that founded the representative's cluster.
    pub frame: i64,
    /// How many examples the representative stands for.
    pub examples: f64,
    /// Its term of the kernel sum (weight × kernel of its similarity).
    pub contribution: f64,
}

/// Explains the decision agent `i` just made from `current`: `s` holds its configuration
/// and, in `s.scores`, the candidates' probabilities.
pub(crate) fn explain(
    snap: &Snapshot<'_>,
    i: usize,
    s: &Scratch,
    chosen: u16,
    target: Option<TargetId>,
    draw: f64,
) -> Explanation {
    let g = snap.graph;
    let a = &snap.agents[i];
    let current = a.action;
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
    }
}
