//! Per-frame agent state: what a host hands in and gets back, each agent's recent history,
//! and the snapshot every decision of a frame reads.

use std::collections::VecDeque;

use crowdfit_extract::{Candidate, Config, Fixed, StimKind, Trajectory, build_config};
use crowdfit_traj::{Grid, LocalFrame, NEIGHBOUR_CELL_M, Vec2};
use rand_chacha::ChaCha8Rng;

use crate::explain::Explanation;
use crate::graph::EdgeScratch;
use crate::params::Policy;
use crate::{ActionId, Graph};

/// One agent's input for a frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AgentInput {
    /// The host's id of the agent (stable across frames).
    pub id: u64,
    /// Position in metres, world frame.
    pub pos: Vec2,
    /// Heading if the simulator knows it; derived from motion (and held while standing)
    /// when `None`.
    pub heading: Option<Vec2>,
}

/// A point of interest for a frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PoiInput {
    /// The host's id of the POI.
    pub id: u64,
    /// Position in metres, world frame.
    pub pos: Vec2,
}

/// What an action is directed at.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum TargetId {
    /// Another agent, by its id.
    Agent(u64),
    /// A POI, by its id.
    Poi(u64),
}

/// An agent's action tag for a frame.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Tag {
    /// The action ([`ActionId::NONE`] for no action); its name is
    /// [`Graph::action_name`].
    pub action: ActionId,
    /// For a directed action (talk, look at a window, ...), whom or what it is directed at.
    pub target: Option<TargetId>,
}

/// What happened to an agent's action at a graph frame.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum EventKind {
    /// The action began (or its target changed: the old one ends, the new one starts).
    Started,
    /// The action ended: a decision left it, its validity test failed, or the agent left.
    Ended,
}

/// An action starting or ending, so a host can trigger animations without diffing tags.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Event {
    /// The graph frame it happened at ([`crate::Fitter::frame`]).
    pub frame: i64,
    /// The agent.
    pub agent: u64,
    /// Started or ended.
    pub kind: EventKind,
    /// The action (never [`ActionId::NONE`]).
    pub action: ActionId,
    /// Whom or what the action is directed at.
    pub target: Option<TargetId>,
}

/// One agent as the fitter keeps it.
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
    /// The host's latest sample (position, heading) and the one before it, which the
    /// graph frames between the two calls interpolate.
    pub host: (Vec2, Option<Vec2>),
    pub host_prev: Option<(Vec2, Option<Vec2>)>,
    /// The last decision explained (when the fitter records explanations).
    pub last: Option<Box<Explanation>>,
}

impl Agent {
    /// The host's sample interpolated at `alpha` in [0, 1] between the previous call
    /// (0) and the latest (1): position linearly, heading by normalised linear blend.
    pub fn sample_at(&self, alpha: f64) -> (Vec2, Option<Vec2>) {
        let (p1, h1) = self.host;
        let Some((p0, h0)) = self.host_prev else {
            return self.host;
        };
        let heading = match (h0, h1) {
            (Some(a), Some(b)) => Some(a.lerp(b, alpha).try_normalize().unwrap_or(b)),
            (_, b) => b,
        };
        (p0.lerp(p1, alpha), heading)
    }
}

/// An agent's recent history as a trajectory.
pub(crate) struct History<'a>(pub &'a Agent);

impl Trajectory for History<'_> {
    fn at(&self, back: u32) -> (Vec2, u16) {
        let n = self.0.pos.len();
        let i = n.saturating_sub(1 + back as usize);
        (self.0.pos[i], self.0.tags[i])
    }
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
    /// The timing model's chances before the weights (empty for other decisions).
    pub chances: Vec<(u16, f64)>,
}

/// What a decision reads: the frame's snapshot.
pub(crate) struct Snapshot<'a> {
    pub graph: &'a Graph,
    pub policy: &'a Policy,
    pub agents: &'a [Box<Agent>],
    pub pois: &'a [PoiInput],
    pub grid: Grid,
    pub frame: i64,
}

impl<'a> Snapshot<'a> {
    /// The snapshot of `agents` at `frame` (their latest positions indexed in a grid).
    pub fn new(
        graph: &'a Graph,
        policy: &'a Policy,
        agents: &'a [Box<Agent>],
        pois: &'a [PoiInput],
        frame: i64,
    ) -> Self {
        let grid = Grid::new(
            NEIGHBOUR_CELL_M,
            agents.iter().map(|a| *a.pos.back().unwrap_or(&Vec2::ZERO)),
        );
        Self {
            graph,
            policy,
            agents,
            pois,
            grid,
            frame,
        }
    }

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
