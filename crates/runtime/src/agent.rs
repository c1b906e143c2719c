//! Per-frame agent state: what a host hands in and gets back, each agent's recent history,
//! and the snapshot every decision of a frame reads.

use std::collections::VecDeque;

use crowdfit_extract::{Candidate, Config, Fixed, StimKind, Trajectory, build_config};
use crowdfit_traj::{Grid, LocalFrame, NEIGHBOUR_CELL_M, Vec2};
use rand_chacha::ChaCha8Rng;

use crate::Graph;
use crate::explanation::Explanation;
use crate::graph::EdgeScratch;
use crate::inputs::{Detail, PoiInput, TargetId};
use crate::look::Sig;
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
    /// The last decision explained (when the fitter records explanations).
    pub last: Option<Box<Explanation>>,
    /// What the last evaluation scheduled (the learned timing on events).
    pub plan: Plan,
    /// The host's level of detail for the agent, and for [`Detail::Reduced`] the graph
    /// frames between two looks at its stimuli.
    pub detail: Detail,
    pub look_every: u32,
    /// Whether the agent has been evaluated on events since it joined (its first
    /// evaluation is staggered; later ones are not).
    pub evaluated: bool,
    /// The host's group of the agent ([`crate::Fitter::set_group`]).
    pub group: Option<u64>,
    /// Its companion detector's clocks, by the other agent's id (sorted).
    pub pairs: Vec<(u64, crowdfit_traj::PairClock)>,
}

/// A host sample: position, and heading if the host gives one.
pub(crate) type Sample = (Vec2, Option<Vec2>);

/// The host's sample interpolated at `alpha` in [0, 1] between the previous call's
/// (`prev`, 0) and the latest (`latest`, 1): position linearly, heading by normalised
/// linear blend.
pub(crate) fn sample_at(latest: Sample, prev: Option<Sample>, alpha: f64) -> Sample {
    let (p1, h1) = latest;
    let Some((p0, h0)) = prev else {
        return latest;
    };
    let heading = match (h0, h1) {
        (Some(a), Some(b)) => Some(a.lerp(b, alpha).try_normalize().unwrap_or(b)),
        (_, b) => b,
    };
    (p0.lerp(p1, alpha), heading)
}

/// What an evaluation of the learned timing on events leaves an agent with
/// (`docs/method.md`, "Deciding on events"): when its next change is due, and what it
/// saw, so that it evaluates again only when that changes.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Plan {
    /// The graph frame of the next scheduled change: the end of the current action, or
    /// the start of one from `none` (`i64::MAX`: none).
    pub due: i64,
    /// The graph frame by which the evidence is computed again at the latest.
    pub refresh: i64,
    /// The stimuli as the evaluation saw them (`None`: never evaluated).
    pub sig: Option<Sig>,
    /// The fitter's weights as the evaluation saw them ([`crate::params::Policy::generation`]).
    pub generation: u64,
    /// The weighted per-frame rates of the actions the change at `due` draws among.
    pub dest: Vec<(u16, f64)>,
}

impl Plan {
    /// The plan of an agent that has not been evaluated.
    pub fn new() -> Self {
        Self {
            due: i64::MAX,
            refresh: i64::MIN,
            sig: None,
            generation: 0,
            dest: Vec::new(),
        }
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
    /// The configuration at t alone (one sample a trajectory): what validity, the keeping
    /// test and the coarse configuration read (its stimuli's tags are not filled in).
    pub light: Config,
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
    /// The agents others can see (those that recorded this frame), by index in `agents`,
    /// ascending: the grid's items.
    pub members: &'a [u32],
    pub pois: &'a [PoiInput],
    pub grid: Grid,
    /// The members' positions at the frame, by grid item.
    pub latest: &'a [Vec2],
    pub frame: i64,
}

impl<'a> Snapshot<'a> {
    /// The stimulus type agent `j` is to agent `i`: a companion when both are in one
    /// group and the graph learned companions, else a person.
    /// An agent in a host's group has its group's members as companions; one in none,
    /// those the detector found (when it runs).
    fn kind_of(&self, i: usize, j: usize) -> StimKind {
        if !self.graph.companions {
            return StimKind::Person;
        }
        let (a, b) = (&self.agents[i], &self.agents[j]);
        let companion = match (a.group, &self.policy.detector) {
            (Some(g), _) => b.group == Some(g),
            (None, Some(d)) => a
                .pairs
                .binary_search_by_key(&b.id, |p| p.0)
                .is_ok_and(|x| a.pairs[x].1.companions(d.need)),
            (None, None) => false,
        };
        if companion {
            StimKind::Companion
        } else {
            StimKind::Person
        }
    }

    /// The snapshot at `frame` of `agents`, of which `members` (ascending indices) are
    /// seen by others, their latest positions being `latest` (in the same order),
    /// indexed in a grid.
    pub fn at(
        graph: &'a Graph,
        policy: &'a Policy,
        agents: &'a [Box<Agent>],
        members: &'a [u32],
        pois: &'a [PoiInput],
        frame: i64,
        latest: &'a [Vec2],
    ) -> Self {
        let grid = Grid::new(NEIGHBOUR_CELL_M, latest.iter().copied());
        Self::with_grid(graph, policy, agents, members, pois, frame, latest, grid)
    }

    /// [`Snapshot::at`] over `grid`, the grid of `latest` already built.
    #[allow(clippy::too_many_arguments)]
    pub fn with_grid(
        graph: &'a Graph,
        policy: &'a Policy,
        agents: &'a [Box<Agent>],
        members: &'a [u32],
        pois: &'a [PoiInput],
        frame: i64,
        latest: &'a [Vec2],
        grid: Grid,
    ) -> Self {
        debug_assert_eq!(members.len(), latest.len());
        Self {
            graph,
            policy,
            agents,
            members,
            pois,
            grid,
            latest,
            frame,
        }
    }

    /// Builds agent `i`'s configuration into `s.config`; `s.included` maps stimuli to
    /// candidate indices (agents first, then POIs).
    pub fn configure(&self, i: usize, s: &mut Scratch) {
        let mut out = std::mem::take(&mut s.config);
        self.configure_with(i, &self.graph.extract, s, &mut out);
        s.config = out;
    }

    /// Builds agent `i`'s configuration with the first and the last sample of each
    /// trajectory only into `s.config` (what the evidence table's key reads), or the
    /// whole configuration when there is one sample.
    pub fn configure_ends(&self, i: usize, s: &mut Scratch) {
        let p = &self.graph.extract;
        let span = (p.samples() as u32).saturating_sub(1) * p.stride_frames.max(1);
        if span == 0 {
            return self.configure(i, s);
        }
        let ends = crowdfit_extract::ExtractParams {
            history_frames: span,
            stride_frames: span,
            ..*p
        };
        let mut out = std::mem::take(&mut s.config);
        self.configure_with(i, &ends, s, &mut out);
        s.config = out;
    }

    /// Builds agent `i`'s configuration at t alone (one sample) into `s.light`: the same
    /// stimuli, in the same order, as [`Snapshot::configure`].
    pub fn configure_light(&self, i: usize, s: &mut Scratch) {
        // The same stimuli as `configure_with` finds, from the frame's latest positions
        // (side by side) rather than through every neighbour's history.
        let a = &self.agents[i];
        let p = &self.graph.extract;
        let pos = *a.pos.back().unwrap_or(&Vec2::ZERO);
        let frame = LocalFrame::new(pos, a.heading.unwrap_or(Vec2::Y));
        self.grid.near(pos, p.region.bound_m(), &mut s.near);
        let out = &mut s.light;
        out.n = 1;
        out.kinds.clear();
        out.pos.clear();
        out.tags.clear();
        out.pos.push([0.0, 0.0]);
        out.tags.push(a.action);
        s.included.clear();
        let mut k = 0;
        s.near.retain(|&item| {
            let j = self.members[item as usize];
            if j as usize == i {
                return false;
            }
            let l = frame.local_from_world(self.latest[item as usize]);
            if p.region.contains(l) {
                out.kinds.push(self.kind_of(i, j as usize));
                out.pos.push([l.x, l.y]);
                // (No test reads a stimulus' tag: looking it up would touch every
                // neighbour's state.)
                out.tags.push(crowdfit_traj::NONE);
                s.included.push(k);
            }
            k += 1;
            true
        });
        for j in s.near.iter_mut() {
            *j = self.members[*j as usize];
        }
        for (q, poi) in self.pois.iter().enumerate() {
            let l = frame.local_from_world(poi.pos);
            if p.region.contains(l) {
                out.kinds.push(StimKind::Poi);
                out.pos.push([l.x, l.y]);
                out.tags.push(crowdfit_traj::NONE);
                s.included.push(s.near.len() + q);
            }
        }
    }

    fn configure_with(
        &self,
        i: usize,
        p: &crowdfit_extract::ExtractParams,
        s: &mut Scratch,
        out: &mut Config,
    ) {
        let a = &self.agents[i];
        let pos = *a.pos.back().unwrap_or(&Vec2::ZERO);
        let frame = LocalFrame::new(pos, a.heading.unwrap_or(Vec2::Y));
        self.grid.near(pos, p.region.bound_m(), &mut s.near);
        for j in s.near.iter_mut() {
            *j = self.members[*j as usize];
        }
        s.near.retain(|&j| j as usize != i);
        let agents = s.near.iter().map(|&j| {
            (
                self.kind_of(i, j as usize),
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
            out,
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
