use std::collections::VecDeque;

use crowdfit_extract::{Candidate, Config, Fixed, StimKind, Trajectory, build_config};
use crowdfit_traj::{Grid, LocalFrame, NONE, Vec2};
use rand_chacha::ChaCha8Rng;
use rand_core::SeedableRng;

use crate::decide::{DecisionStats, Outcome, decide, validate};
use crate::graph::EdgeScratch;
use crate::{Error, Graph};

/// How actions are chosen.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Method {
    /// The action graph (the method).
    Graph,
    /// Baseline: at each decision, an action drawn with the training data's frequencies.
    Random,
    /// Baseline: like `Random`, but only among actions that pass their validity test.
    RandomValidity,
}

/// Parameters of a fitter.
#[derive(Debug, Clone, PartialEq)]
pub struct FitterParams {
    pub seed: u64,
    /// Decide every this many frames (0 = the graph's Δ). Between decisions an action only
    /// ends when its validity test fails. Deciding every d ≠ Δ frames scales the
    /// probability of leaving the current action by d/Δ, so lengths follow the data.
    pub decide_every: u32,
    /// W_none: multiplies the score of `none` (0 = act whenever anything is possible).
    pub none_weight: f64,
    pub method: Method,
    /// Score with the exhaustive reference instead of the fast query (same results,
    /// slower; for benchmarks).
    pub exhaustive: bool,
}

impl Default for FitterParams {
    fn default() -> Self {
        Self {
            seed: 1,
            decide_every: 0,
            none_weight: 1.0,
            method: Method::Graph,
            exhaustive: false,
        }
    }
}

/// One agent's input for a frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AgentInput {
    pub id: u64,
    pub pos: Vec2,
    /// Heading if the simulator knows it; derived from motion (and held while standing)
    /// when `None`.
    pub heading: Option<Vec2>,
}

/// A point of interest for a frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PoiInput {
    pub id: u64,
    pub pos: Vec2,
}

/// What an action is directed at.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum TargetId {
    Agent(u64),
    Poi(u64),
}

/// An agent's action tag for a frame.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Tag {
    pub action: u16,
    pub target: Option<TargetId>,
}

#[derive(Debug, Clone)]
pub(crate) struct Agent {
    pub id: u64,
    pub pos: VecDeque<Vec2>,
    pub tags: VecDeque<u16>,
    pub heading: Option<Vec2>,
    pub action: u16,
    pub since: i64,
    pub target: Option<TargetId>,
    pub rng: ChaCha8Rng,
    /// Per-agent action weights (empty: all 1).
    pub weights: Vec<f64>,
    pub frames_present: u64,
    pub phase: u32,
}

/// An agent's recent history as a trajectory.
pub(crate) struct History<'a>(&'a Agent);

impl Trajectory for History<'_> {
    fn at(&self, back: u32) -> (Vec2, u16) {
        let n = self.0.pos.len();
        let i = n.saturating_sub(1 + back as usize);
        (self.0.pos[i], self.0.tags[i])
    }
}

/// The fitter: tags every agent of a running crowd, frame by frame.
#[derive(Debug)]
pub struct Fitter {
    graph: Graph,
    params: FitterParams,
    weights: Vec<f64>,
    agents: Vec<Agent>,
    pois: Vec<PoiInput>,
    tags: Vec<(u64, Tag)>,
    frequencies: Vec<f64>,
    stats: DecisionStats,
    history_len: usize,
}

/// Per-thread buffers of a decision.
#[derive(Debug, Default)]
pub(crate) struct Scratch {
    pub config: Config,
    pub included: Vec<usize>,
    /// The other agents near the subject (its candidate stimuli), by index.
    pub near: Vec<u32>,
    pub edges: EdgeScratch,
    pub raw: Vec<(u16, f64)>,
    pub scores: Vec<(u16, f64)>,
}

/// What a decision reads: the frame's snapshot.
pub(crate) struct Snapshot<'a> {
    pub graph: &'a Graph,
    pub params: &'a FitterParams,
    pub weights: &'a [f64],
    pub frequencies: &'a [f64],
    pub agents: &'a [Agent],
    pub pois: &'a [PoiInput],
    pub grid: Grid,
    pub frame: i64,
}

impl Snapshot<'_> {
    /// Builds agent `i`'s configuration into `s.config`; `s.included` maps stimuli to
    /// candidate indices (agents first, then POIs).
    pub fn configure(&self, i: usize, s: &mut Scratch) {
        let a = &self.agents[i];
        let p = &self.graph.extract;
        let pos = *a.pos.back().unwrap_or(&Vec2::ZERO);
        let frame = LocalFrame::new(pos, a.heading.unwrap_or(Vec2::Y));
        self.grid.near(pos, p.region.bound_m(), &mut s.near);
        s.near.retain(|&j| j as usize != i);
        let agents = s.near.iter().map(|&j| {
            (
                StimKind::Person,
                Candidate::Person(History(&self.agents[j as usize])),
            )
        });
        let pois = self
            .pois
            .iter()
            .map(|q| (StimKind::Poi, Candidate::Poi(Fixed(q.pos))));
        build_config(
            p,
            &frame,
            &History(a),
            agents.chain(pois),
            &mut s.config,
            &mut s.included,
        );
    }

    /// The target id of stimulus `stim` of the last configuration.
    pub fn target_of(&self, s: &Scratch, stim: usize) -> Option<TargetId> {
        let c = *s.included.get(stim)?;
        match s.near.get(c) {
            Some(&j) => Some(TargetId::Agent(self.agents[j as usize].id)),
            None => self.pois.get(c - s.near.len()).map(|p| TargetId::Poi(p.id)),
        }
    }
}

fn mix(seed: u64, id: u64) -> u64 {
    let mut z = seed ^ id.wrapping_mul(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

impl Fitter {
    /// A fitter over `graph`.
    pub fn new(graph: Graph, params: FitterParams) -> Result<Self, Error> {
        if !(params.none_weight >= 0.0 && params.none_weight.is_finite()) {
            return Err(Error::Params(format!(
                "none weight must be finite and >= 0, found {}",
                params.none_weight
            )));
        }
        let n = graph.actions.len();
        let history_len =
            (graph.extract.history_frames as usize).max(graph.extract.heading.window_frames) + 1;
        let frequencies = graph.target_frequencies();
        Ok(Self {
            weights: vec![1.0; n],
            graph,
            params,
            agents: Vec::new(),
            pois: Vec::new(),
            tags: Vec::new(),
            frequencies,
            stats: DecisionStats::default(),
            history_len,
        })
    }

    pub fn graph(&self) -> &Graph {
        &self.graph
    }

    /// Counters of the decisions made so far.
    pub fn stats(&self) -> &DecisionStats {
        &self.stats
    }

    /// The frames between decisions actually used.
    pub fn decide_every(&self) -> u32 {
        if self.params.decide_every == 0 {
            self.graph.extract.delta_frames.max(1)
        } else {
            self.params.decide_every
        }
    }

    /// Sets W_none (takes effect at the next decision).
    pub fn set_none_weight(&mut self, w: f64) -> Result<(), Error> {
        if !(w >= 0.0 && w.is_finite()) {
            return Err(Error::Params(format!(
                "none weight must be finite and >= 0, found {w}"
            )));
        }
        self.params.none_weight = w;
        Ok(())
    }

    fn action_id(&self, action: &str) -> Result<u16, Error> {
        self.graph.actions.id(action).ok_or_else(|| {
            Error::UnknownAction(action.to_owned(), self.graph.actions.names().join(", "))
        })
    }

    /// Scales the weight of `action` for every agent. Validity holds whatever the weights.
    pub fn set_action_weight(&mut self, action: &str, w: f64) -> Result<(), Error> {
        if !(w >= 0.0 && w.is_finite()) {
            return Err(Error::Params(format!(
                "weight must be finite and >= 0, found {w}"
            )));
        }
        let a = self.action_id(action)?;
        self.weights[a as usize] = w;
        Ok(())
    }

    /// Scales the weight of `action` for one agent (it must have joined).
    pub fn set_agent_weight(&mut self, agent: u64, action: &str, w: f64) -> Result<(), Error> {
        if !(w >= 0.0 && w.is_finite()) {
            return Err(Error::Params(format!(
                "weight must be finite and >= 0, found {w}"
            )));
        }
        let a = self.action_id(action)? as usize;
        let n = self.graph.actions.len();
        if let Ok(i) = self.agents.binary_search_by_key(&agent, |x| x.id) {
            let ag = &mut self.agents[i];
            if ag.weights.is_empty() {
                ag.weights = vec![1.0; n];
            }
            ag.weights[a] = w;
            Ok(())
        } else {
            Err(Error::Params(format!("no agent with id {agent}")))
        }
    }

    /// Advances one frame. `agents` are the agents present (in any order; ids unique:
    /// a repeated id keeps its first entry); an agent missing from the list has left.
    /// Returns every present agent's tag, sorted by id.
    pub fn step(&mut self, frame: i64, agents: &[AgentInput], pois: &[PoiInput]) -> &[(u64, Tag)] {
        let mut input: Vec<AgentInput> = agents
            .iter()
            .filter(|a| a.pos.is_finite())
            .copied()
            .collect();
        input.sort_by_key(|a| a.id);
        input.dedup_by_key(|a| a.id);
        let mut pois: Vec<PoiInput> = pois.iter().filter(|p| p.pos.is_finite()).copied().collect();
        pois.sort_by_key(|p| p.id);
        pois.dedup_by_key(|p| p.id);
        self.pois = pois;
        // Join, leave, record.
        let old = std::mem::take(&mut self.agents);
        let mut old = old.into_iter().peekable();
        let de = self.decide_every();
        for inp in &input {
            while old.peek().is_some_and(|a| a.id < inp.id) {
                old.next();
            }
            let mut a = match old.peek() {
                Some(a) if a.id == inp.id => old.next().unwrap_or_else(|| self.fresh(inp.id, de)),
                _ => self.fresh(inp.id, de),
            };
            a.pos.push_back(inp.pos);
            a.tags.push_back(a.action);
            if a.pos.len() > self.history_len {
                a.pos.pop_front();
                a.tags.pop_front();
            }
            a.frames_present += 1;
            a.heading = match inp.heading.and_then(|h| h.try_normalize()) {
                Some(h) => Some(h),
                None => self.graph.extract.heading.step(
                    a.pos.make_contiguous(),
                    self.graph.fps,
                    a.heading,
                ),
            };
            self.agents.push(a);
        }
        let outcomes = {
            let snap = self.snapshot(frame);
            let one = |i: usize, s: &mut Scratch| -> Outcome {
                let a = &snap.agents[i];
                let warm = a.frames_present > u64::from(snap.graph.extract.history_frames);
                let due = warm && (frame + i64::from(a.phase)).rem_euclid(i64::from(de)) == 0;
                if due {
                    decide(&snap, i, s, de)
                } else {
                    validate(&snap, i, s)
                }
            };
            run_all(self.agents.len(), one)
        };
        self.tags.clear();
        for (a, o) in self.agents.iter_mut().zip(outcomes) {
            self.stats.add(&o.stats);
            if let Some(rng) = o.rng {
                a.rng = rng;
            }
            if o.action != a.action {
                a.since = frame;
            }
            a.action = o.action;
            a.target = o.target;
            if let Some(t) = a.tags.back_mut() {
                *t = a.action;
            }
            self.tags.push((
                a.id,
                Tag {
                    action: a.action,
                    target: a.target,
                },
            ));
        }
        &self.tags
    }

    fn fresh(&self, id: u64, decide_every: u32) -> Agent {
        let seed = mix(self.params.seed, id);
        Agent {
            id,
            pos: VecDeque::with_capacity(self.history_len + 1),
            tags: VecDeque::with_capacity(self.history_len + 1),
            heading: None,
            action: NONE,
            since: i64::MIN / 2,
            target: None,
            rng: ChaCha8Rng::seed_from_u64(seed),
            weights: Vec::new(),
            frames_present: 0,
            phase: (mix(seed, 7) % u64::from(decide_every.max(1))) as u32,
        }
    }

    /// The current tag of an agent.
    pub fn tag(&self, id: u64) -> Option<Tag> {
        self.agents
            .binary_search_by_key(&id, |a| a.id)
            .ok()
            .map(|i| Tag {
                action: self.agents[i].action,
                target: self.agents[i].target,
            })
    }

    /// What every decision of a frame reads.
    fn snapshot(&self, frame: i64) -> Snapshot<'_> {
        Snapshot {
            graph: &self.graph,
            params: &self.params,
            weights: &self.weights,
            frequencies: &self.frequencies,
            agents: &self.agents,
            pois: &self.pois,
            grid: Grid::new(
                2.0,
                self.agents
                    .iter()
                    .map(|a| *a.pos.back().unwrap_or(&Vec2::ZERO)),
            ),
            frame,
        }
    }

    /// The stimuli configuration agent `id` sees now (as its next query would be built).
    pub fn config_of(&self, id: u64) -> Option<Config> {
        let i = self.agents.binary_search_by_key(&id, |a| a.id).ok()?;
        let snap = self.snapshot(0);
        let mut s = Scratch::default();
        snap.configure(i, &mut s);
        Some(s.config)
    }

    /// Number of agents present.
    pub fn agents(&self) -> usize {
        self.agents.len()
    }
}

#[cfg(feature = "parallel")]
fn run_all(n: usize, one: impl Fn(usize, &mut Scratch) -> Outcome + Sync) -> Vec<Outcome> {
    use rayon::prelude::*;
    (0..n)
        .into_par_iter()
        .map_init(Scratch::default, |s, i| one(i, s))
        .collect()
}

#[cfg(not(feature = "parallel"))]
fn run_all(n: usize, one: impl Fn(usize, &mut Scratch) -> Outcome) -> Vec<Outcome> {
    let mut s = Scratch::default();
    (0..n).map(|i| one(i, &mut s)).collect()
}
