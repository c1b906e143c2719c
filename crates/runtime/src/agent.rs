//! Per-frame agent state: what a host hands in and gets back, each agent's recent history,
//! and the snapshot every decision of a frame reads.

use std::collections::VecDeque;

use crowdfit_extract::{Candidate, Config, Fixed, StimKind, Trajectory, build_config};
use crowdfit_traj::{Grid, LocalFrame, NEIGHBOUR_CELL_M, Vec2};
use rand_chacha::ChaCha8Rng;

use crate::Graph;
use crate::explanation::Explanation;
use crate::graph::EdgeScratch;
use crate::inputs::{PoiInput, TargetId};
use crate::params::Policy;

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
    /// The snapshot at `frame` of `agents` whose latest positions are `latest` (in the
    /// same order), indexed in a grid.
    pub fn at(
        graph: &'a Graph,
        policy: &'a Policy,
        agents: &'a [Box<Agent>],
        pois: &'a [PoiInput],
        frame: i64,
        latest: &[Vec2],
    ) -> Self {
        debug_assert_eq!(agents.len(), latest.len());
        let grid = Grid::new(NEIGHBOUR_CELL_M, latest.iter().copied());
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
