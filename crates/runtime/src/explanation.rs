//! A decision explained: its candidates, their verdicts and scores, and the training
//! examples behind a score (the data; `explain.rs` builds it).

use crate::ActionId;
use crate::inputs::TargetId;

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
    /// Under the learned timing on events (`docs/runtime.md`, "Deciding on events"), an
    /// evaluation schedules the agent's next change instead of drawing an action: `due`
    /// is the graph frame that change is due at (`i64::MAX`: none is scheduled),
    /// `chosen` is `from`, `draw` drew the schedule, and the candidates' chances and
    /// probabilities are per frame. `None` for a draw among the candidates: a decision on
    /// a clock, or the change an evaluation scheduled.
    pub due: Option<i64>,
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
