//! The fitter: the per-frame API a game calls.

use std::collections::VecDeque;
use std::sync::Arc;

use crowdfit_extract::Config;
use crowdfit_traj::NONE;
use rand_chacha::ChaCha8Rng;
use rand_core::SeedableRng;

use crate::agent::{Agent, AgentInput, PoiInput, Scratch, Snapshot, Tag};
use crate::decide::{DecisionStats, Outcome, decide, validate};
use crate::params::Policy;
use crate::{ActionId, Error, FitterParams, Graph};

/// The fitter: tags every agent of a running crowd, frame by frame.
#[derive(Debug)]
pub struct Fitter {
    graph: Arc<Graph>,
    policy: Policy,
    agents: Vec<Agent>,
    pois: Vec<PoiInput>,
    tags: Vec<(u64, Tag)>,
    stats: DecisionStats,
    history_len: usize,
}

fn mix(seed: u64, id: u64) -> u64 {
    let mut z = seed ^ id.wrapping_mul(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

fn check_weight(what: &str, w: f64) -> Result<(), Error> {
    if w >= 0.0 && w.is_finite() {
        Ok(())
    } else {
        Err(Error::Params(format!(
            "{what} must be finite and >= 0, found {w}"
        )))
    }
}

impl Fitter {
    /// A fitter over `graph` (a [`Graph`] or an `Arc<Graph>` shared with other fitters).
    pub fn new(graph: impl Into<Arc<Graph>>, params: FitterParams) -> Result<Self, Error> {
        check_weight("none weight", params.none_weight)?;
        let graph = graph.into();
        let n = graph.actions.len();
        let history_len =
            (graph.extract.history_frames as usize).max(graph.extract.heading.window_frames) + 1;
        let frequencies = graph.target_frequencies();
        Ok(Self {
            policy: Policy {
                params,
                weights: vec![1.0; n],
                frequencies,
                graph_none_weight: graph.params.none_weight,
            },
            graph,
            agents: Vec::new(),
            pois: Vec::new(),
            tags: Vec::new(),
            stats: DecisionStats::default(),
            history_len,
        })
    }

    /// The graph this fitter runs over.
    pub fn graph(&self) -> &Graph {
        &self.graph
    }

    /// The graph, shared (clone it to start another fitter on the same graph).
    pub fn shared_graph(&self) -> &Arc<Graph> {
        &self.graph
    }

    /// Counters of the decisions made so far.
    pub fn stats(&self) -> &DecisionStats {
        &self.stats
    }

    /// The frames between decisions actually used.
    pub fn decide_every(&self) -> u32 {
        if self.policy.params.decide_every == 0 {
            self.graph.extract.delta_frames.max(1)
        } else {
            self.policy.params.decide_every
        }
    }

    /// Sets W_none (takes effect at the next decision).
    pub fn set_none_weight(&mut self, w: f64) -> Result<(), Error> {
        check_weight("none weight", w)?;
        self.policy.params.none_weight = w;
        Ok(())
    }

    fn action_id(&self, action: &str) -> Result<u16, Error> {
        self.graph.actions.id(action).ok_or_else(|| {
            Error::UnknownAction(action.to_owned(), self.graph.actions.names().join(", "))
        })
    }

    /// Scales the weight of `action` for every agent. Validity holds whatever the weights.
    pub fn set_action_weight(&mut self, action: &str, w: f64) -> Result<(), Error> {
        check_weight("weight", w)?;
        let a = self.action_id(action)?;
        self.policy.weights[a as usize] = w;
        Ok(())
    }

    /// Scales the weight of `action` for one agent (it must have joined).
    pub fn set_agent_weight(&mut self, agent: u64, action: &str, w: f64) -> Result<(), Error> {
        check_weight("weight", w)?;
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
                    action: ActionId(a.action),
                    target: a.target,
                },
            ));
        }
        &self.tags
    }

    fn fresh(&self, id: u64, decide_every: u32) -> Agent {
        let seed = mix(self.policy.params.seed, id);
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
                action: ActionId(self.agents[i].action),
                target: self.agents[i].target,
            })
    }

    /// What every decision of a frame reads.
    fn snapshot(&self, frame: i64) -> Snapshot<'_> {
        Snapshot::new(&self.graph, &self.policy, &self.agents, &self.pois, frame)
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
