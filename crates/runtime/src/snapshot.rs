//! A running fitter's state as a versioned artifact ([`crate::Fitter::snapshot`],
//! [`crate::Fitter::restore`]): every agent's action, age, history, generator position
//! and weights, the clock, the global and pending weights. Explanations are not kept.

use rand_chacha::ChaCha8Rng;
use rand_core::SeedableRng;
use serde::{Deserialize, Serialize};

use crowdfit_artifact::{ArtifactKind, Body, Digest};

use crate::agent::Agent;
use crate::inputs::TargetId;
use crate::{Method, Vec2};

/// The snapshot artifact's body.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SnapshotBody {
    /// Digest of the graph the fitter ran over: a snapshot restores only onto it.
    pub(crate) graph: Digest,
    pub(crate) params: ParamsState,
    /// Per action id, the global weight.
    pub(crate) weights: Vec<f64>,
    pub(crate) agents: Vec<AgentState>,
    pub(crate) ready: Vec<AgentState>,
    pub(crate) joining: Vec<AgentState>,
    pub(crate) pois: Vec<(u64, Vec2)>,
    pub(crate) tags: Vec<(u64, u16, Option<TargetState>)>,
    /// decisions, held_min_len, ended_invalid, continuation_refused, scored.
    pub(crate) stats: [u64; 5],
    pub(crate) pending: Vec<(u64, Vec<f64>)>,
    pub(crate) tick: Option<i64>,
    pub(crate) time: Option<f64>,
}

impl Body for SnapshotBody {
    const KIND: ArtifactKind = ArtifactKind {
        magic: *b"CFFS",
        name: "fitter snapshot",
        schema_version: 1,
        remake: "Fitter::snapshot() of the running fitter",
    };
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(crate) struct ParamsState {
    pub seed: u64,
    pub decide_every: u32,
    pub none_weight: f64,
    /// 0 graph, 1 random, 2 random-vm, 3 prior.
    pub method: u8,
    pub explain: bool,
    pub exhaustive: bool,
    pub max_catch_up_s: f64,
}

impl ParamsState {
    pub fn method_of(m: Method) -> u8 {
        match m {
            Method::Graph => 0,
            Method::Random => 1,
            Method::RandomValidity => 2,
            Method::Prior => 3,
        }
    }

    pub fn method(&self) -> Option<Method> {
        Some(match self.method {
            0 => Method::Graph,
            1 => Method::Random,
            2 => Method::RandomValidity,
            3 => Method::Prior,
            _ => return None,
        })
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub(crate) enum TargetState {
    Agent(u64),
    Poi(u64),
}

impl TargetState {
    pub fn of(t: TargetId) -> Self {
        match t {
            TargetId::Agent(a) => Self::Agent(a),
            TargetId::Poi(p) => Self::Poi(p),
        }
    }

    pub fn id(self) -> TargetId {
        match self {
            Self::Agent(a) => TargetId::Agent(a),
            Self::Poi(p) => TargetId::Poi(p),
        }
    }
}

/// A ChaCha8 generator's position: its seed, stream and word position.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(crate) struct RngState {
    seed: [u8; 32],
    stream: u64,
    word_pos: u128,
}

impl RngState {
    fn of(r: &ChaCha8Rng) -> Self {
        Self {
            seed: r.get_seed(),
            stream: r.get_stream(),
            word_pos: r.get_word_pos(),
        }
    }

    fn rng(&self) -> ChaCha8Rng {
        let mut r = ChaCha8Rng::from_seed(self.seed);
        r.set_stream(self.stream);
        r.set_word_pos(self.word_pos);
        r
    }
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(crate) struct AgentState {
    id: u64,
    pos: Vec<Vec2>,
    tags: Vec<u16>,
    heading: Option<Vec2>,
    action: u16,
    since: i64,
    target: Option<TargetState>,
    rng: RngState,
    weights: Vec<f64>,
    frames_present: u64,
    phase: u32,
    host: (Vec2, Option<Vec2>),
    host_prev: Option<(Vec2, Option<Vec2>)>,
}

impl AgentState {
    pub fn of(a: &Agent) -> Self {
        Self {
            id: a.id,
            pos: a.pos.iter().copied().collect(),
            tags: a.tags.iter().copied().collect(),
            heading: a.heading,
            action: a.action,
            since: a.since,
            target: a.target.map(TargetState::of),
            rng: RngState::of(&a.rng),
            weights: a.weights.clone(),
            frames_present: a.frames_present,
            phase: a.phase,
            host: a.host,
            host_prev: a.host_prev,
        }
    }

    /// The agent, if the state is one a fitter over `actions` actions, keeping
    /// `history` samples and deciding every `every` frames, could have made; else what is
    /// wrong.
    pub fn agent(&self, actions: usize, history: usize, every: u32) -> Result<Agent, String> {
        let id = self.id;
        if self.pos.len() != self.tags.len() || self.pos.len() > history + 1 {
            return Err(format!(
                "agent {id}: a history of {} samples",
                self.pos.len()
            ));
        }
        let action_ok = |a: u16| usize::from(a) < actions;
        if !action_ok(self.action) || !self.tags.iter().all(|&t| action_ok(t)) {
            return Err(format!("agent {id}: an action the graph does not have"));
        }
        if !(self.weights.is_empty() || self.weights.len() == actions)
            || !self.weights.iter().all(|w| w.is_finite() && *w >= 0.0)
        {
            return Err(format!("agent {id}: bad weights"));
        }
        if self.phase >= every.max(1) {
            return Err(format!("agent {id}: phase {} of {every}", self.phase));
        }
        let finite = |v: &Vec2| v.is_finite();
        let host_ok = |(p, h): &(Vec2, Option<Vec2>)| finite(p) && h.as_ref().is_none_or(finite);
        if !self.pos.iter().all(finite)
            || !self.heading.as_ref().is_none_or(finite)
            || !host_ok(&self.host)
            || !self.host_prev.as_ref().is_none_or(host_ok)
        {
            return Err(format!("agent {id}: a position that is not finite"));
        }
        Ok(Agent {
            id,
            pos: self.pos.iter().copied().collect(),
            tags: self.tags.iter().copied().collect(),
            heading: self.heading,
            action: self.action,
            since: self.since,
            target: self.target.map(TargetState::id),
            rng: self.rng.rng(),
            weights: self.weights.clone(),
            frames_present: self.frames_present,
            phase: self.phase,
            host: self.host,
            host_prev: self.host_prev,
            last: None,
        })
    }
}
