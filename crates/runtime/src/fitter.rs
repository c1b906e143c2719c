//! The fitter: the per-frame API a game calls. (The frame's machinery is `frame.rs`,
//! saving and restoring `snapshot.rs`.)

use std::collections::BTreeMap;
use std::sync::Arc;

use crowdfit_extract::Config;
use crowdfit_traj::Vec2;

use crate::agent::{Agent, Sample, Scratch, Snapshot};
use crate::decide::{DecisionStats, Outcome};
use crate::explanation::Explanation;
use crate::inputs::{AgentInput, Detail, Event, PoiInput, Tag};
use crate::params::{Method, Policy};
use crate::{ActionId, Error, FitterParams, Graph, InputError};

/// The fitter: tags every agent of a running crowd, frame by frame.
#[derive(Debug)]
#[expect(
    clippy::vec_box,
    reason = "boxed agents: see `agents` (measured: a third of the fitter's time outside \
              the query at 10,000 agents)"
)]
pub struct Fitter {
    pub(crate) graph: Arc<Graph>,
    pub(crate) policy: Policy,
    /// Every present agent, sorted by id. Boxed: the list is rebuilt whenever someone
    /// joins or leaves, which then moves a pointer per agent rather than the whole agent.
    pub(crate) agents: Vec<Box<Agent>>,
    /// What every frame reads or writes of each agent, side by side in `agents`' order,
    /// so that a frame touches an agent's box only when it records or decides for it.
    pub(crate) hot: Vec<Hot>,
    /// The host's samples of each agent, in `agents`' order.
    pub(crate) hosts: Vec<Host>,
    /// Every present agent's tag, in `agents`' order (what [`Step::tags`] returns).
    pub(crate) tags: Vec<(u64, Tag)>,
    /// Agents that have not taken part in a graph frame yet.
    pub(crate) waiting: usize,
    pub(crate) pois: Vec<PoiInput>,
    pub(crate) events: Vec<Event>,
    /// The decisions of the last call, explained (when explanations are on).
    pub(crate) explained: Vec<Explanation>,
    pub(crate) stats: DecisionStats,
    pub(crate) history_len: usize,
    /// Weights and levels of detail set for agents not seen yet, applied at their first
    /// step.
    pub(crate) pending: BTreeMap<u64, Pending>,
    /// The host's groups, by agent id ([`Fitter::set_group`]).
    pub(crate) groups: BTreeMap<u64, u64>,
    pub(crate) clock: Clock,
    /// The last call's agents, sorted (kept for its buffer).
    pub(crate) input: Vec<AgentInput>,
    /// Reused lists of a frame: who records it (seen by others), who is processed, their
    /// latest positions and their outcomes, so that no frame allocates a list of every
    /// agent.
    pub(crate) members: Vec<u32>,
    pub(crate) work: Vec<u32>,
    pub(crate) latest: Vec<Vec2>,
    pub(crate) outcomes: Vec<Outcome>,
    /// Crowds at least this large share the agents' own bookkeeping between threads
    /// ([`PARALLEL_BOOKKEEPING_AGENTS`]; the tests set it to compare both ways).
    pub(crate) wide_from: usize,
}

/// Where an agent stands in the calls: it takes part in graph frames once `Active`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Stage {
    /// Joined in this call: takes part from its last graph frame.
    Joining,
    /// Joined in an earlier call that ran no graph frame: takes part from this call's
    /// first.
    Ready,
    Active,
}

/// An agent's share of a frame's bookkeeping, side by side with the others'.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Hot {
    pub id: u64,
    pub stage: Stage,
    /// Its detail is [`Detail::Off`] (under the learned timing on events).
    pub off: bool,
    /// Its plan's next change ([`crate::agent::Plan::due`]), for an agent off; whether
    /// it has been evaluated at all.
    pub due: i64,
    pub evaluated: bool,
}

/// The host's latest sample of an agent and the one before it, which the graph frames
/// between the two calls interpolate (`None` for an agent off, whose samples are not
/// kept, until its next).
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct Host {
    pub latest: Option<Sample>,
    pub prev: Option<Sample>,
}

/// What waits for an agent that has not joined yet.
#[derive(Debug, Clone, Default, PartialEq)]
pub(crate) struct Pending {
    /// Its action weights (empty: none set).
    pub weights: Vec<f64>,
    pub detail: Option<Detail>,
}

/// Where a fitter's clock stands.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct Clock {
    /// The last graph frame run.
    pub tick: Option<i64>,
    /// The host time of the last call, in seconds.
    pub time: Option<f64>,
}

/// At most this many agents not yet joined may have weights or a level of detail waiting
/// for them ([`Fitter::set_agent_weight`], [`Fitter::set_detail`]).
pub const MAX_PENDING_AGENTS: usize = 1 << 16;

/// The largest graph frame number (2^53, where f64 still counts every frame).
pub(crate) const MAX_TICK: i64 = 1 << 53;

/// What a call of [`Fitter::step`], [`Fitter::step_at`] or [`Fitter::advance`] returns.
#[derive(Debug, Clone, Copy)]
pub struct Step<'a> {
    /// Every present agent's tag, sorted by id.
    pub tags: &'a [(u64, Tag)],
    /// The actions that started and ended during the call, in order (by graph frame,
    /// then agent id; an agent that left ends its action at the call's first frame).
    pub events: &'a [Event],
    /// Graph frames the call ran (0 when the host ticks faster than the graph).
    pub frames: u32,
    /// The decisions of the call, explained, in order (empty unless
    /// [`FitterParams::with_explain`]).
    pub explanations: &'a [Explanation],
}

/// Checks a call's agents, in id order: `agents` itself when it is sorted, else `copy`
/// (filled and sorted here). One pass over a sorted list.
pub(crate) fn checked_agents<'a>(
    agents: &'a [AgentInput],
    copy: &'a mut Vec<AgentInput>,
) -> Result<&'a [AgentInput], InputError> {
    let mut sorted = true;
    let mut twice = None;
    let mut last: Option<u64> = None;
    for a in agents {
        if !a.pos.is_finite() || a.heading.is_some_and(|h| !h.is_finite()) {
            return Err(InputError::NonFiniteAgent(a.id));
        }
        if let Some(l) = last {
            if a.id == l {
                twice.get_or_insert(a.id);
            }
            sorted &= a.id > l;
        }
        last = Some(a.id);
    }
    if let Some(id) = twice {
        return Err(InputError::DuplicateAgent(id));
    }
    if sorted {
        return Ok(agents);
    }
    copy.clear();
    copy.extend_from_slice(agents);
    copy.sort_by_key(|a| a.id);
    if let Some(w) = copy.windows(2).find(|w| w[0].id == w[1].id) {
        return Err(InputError::DuplicateAgent(w[0].id));
    }
    Ok(copy)
}

/// Sorts a call's POIs by id and checks them.
pub(crate) fn check_pois(pois: &mut [PoiInput]) -> Result<(), InputError> {
    if let Some(p) = pois.iter().find(|p| !p.pos.is_finite()) {
        return Err(InputError::NonFinitePoi(p.id));
    }
    pois.sort_by_key(|p| p.id);
    if let Some(w) = pois.windows(2).find(|w| w[0].id == w[1].id) {
        return Err(InputError::DuplicatePoi(w[0].id));
    }
    Ok(())
}

/// Salt of the stand-or-walk draws ([`Fitter::speed_factor`]), apart from the agents'
/// decision streams.
const STAND_STREAM: u64 = 0x5354_414e_445f_4f52;

pub(crate) fn mix(seed: u64, id: u64) -> u64 {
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

/// The graph frames between two looks of an agent at `detail` (1 for full detail, 0
/// for off), or what is wrong with it.
pub(crate) fn look_every(detail: Detail, fps: f64) -> Result<u32, Error> {
    match detail {
        Detail::Full => Ok(1),
        Detail::Off => Ok(0),
        Detail::Reduced(s) => {
            if !(s > 0.0 && s <= 3600.0) {
                return Err(Error::Params(format!(
                    "a reduced detail's seconds between looks must be in (0, 3600], found {s}"
                )));
            }
            Ok((s * fps).round().clamp(1.0, 3600.0 * fps.max(1.0)) as u32)
        }
    }
}

impl Fitter {
    /// A fitter over `graph` (a [`Graph`] or an `Arc<Graph>` shared with other fitters).
    pub fn new(graph: impl Into<Arc<Graph>>, params: FitterParams) -> Result<Self, Error> {
        check_weight("none weight", params.none_weight)?;
        let c = params.max_catch_up_s;
        if !(c > 0.0 && c <= 3600.0) {
            return Err(Error::Params(format!(
                "max_catch_up_s must be in (0, 3600] seconds, found {c}"
            )));
        }
        let r = params.refresh_s;
        if !(r > 0.0 && r <= 3600.0) {
            return Err(Error::Params(format!(
                "refresh_s must be in (0, 3600] seconds, found {r}"
            )));
        }
        let graph = graph.into();
        let history_len =
            (graph.extract.history_frames as usize).max(graph.extract.heading.window_frames) + 1;
        Ok(Self {
            policy: Policy::new(&graph, params),
            graph,
            agents: Vec::new(),
            hot: Vec::new(),
            hosts: Vec::new(),
            tags: Vec::new(),
            waiting: 0,
            pois: Vec::new(),
            events: Vec::new(),
            explained: Vec::new(),
            stats: DecisionStats::default(),
            history_len,
            pending: BTreeMap::new(),
            groups: BTreeMap::new(),
            clock: Clock::default(),
            input: Vec::new(),
            members: Vec::new(),
            work: Vec::new(),
            latest: Vec::new(),
            outcomes: Vec::new(),
            wide_from: PARALLEL_BOOKKEEPING_AGENTS,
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

    /// The frames between decisions actually used on a clock (under the learned timing
    /// on events: the span each agent's first evaluation is staggered over).
    pub(crate) fn decide_every(&self) -> u32 {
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
        self.policy.generation += 1;
        Ok(())
    }

    /// Whether the agents decide on events (the learned timing of a graph built so, for
    /// the graph and the prior baseline), not on a clock.
    pub(crate) fn on_events(&self) -> bool {
        self.graph.timing.params.mode == crate::TimingMode::Learned
            && matches!(self.policy.params.method, Method::Graph | Method::Prior)
    }

    /// `action` when the graph has it (an id below the number of actions).
    fn known(&self, action: ActionId) -> Result<u16, Error> {
        if usize::from(action.0) < self.graph.actions.len() {
            Ok(action.0)
        } else {
            Err(Error::UnknownAction(
                format!("#{}", action.0),
                self.graph.actions.names().join(", "),
            ))
        }
    }

    /// Scales the weight of `action` for every agent. Validity holds whatever the weights.
    /// An action is named by its id everywhere ([`Graph::action_id`] finds it by name).
    pub fn set_action_weight(&mut self, action: ActionId, w: f64) -> Result<(), Error> {
        check_weight("weight", w)?;
        let a = self.known(action)?;
        self.policy.weights[a as usize] = w;
        self.policy.generation += 1;
        Ok(())
    }

    /// What waits for agent `id`, which has not joined; an error when too many agents
    /// have something waiting.
    fn pending_for(&mut self, id: u64) -> Result<&mut Pending, Error> {
        if !self.pending.contains_key(&id) && self.pending.len() >= MAX_PENDING_AGENTS {
            return Err(Error::Params(format!(
                "weights or levels of detail wait for {MAX_PENDING_AGENTS} agents that have \
                 not joined; clear them (clear_pending_weights) or set them once agents \
                 are present"
            )));
        }
        Ok(self.pending.entry(id).or_default())
    }

    /// Scales the weight of `action` for one agent. For an agent not seen yet the weight
    /// is kept and applies from its first step ([`MAX_PENDING_AGENTS`] such agents at
    /// most; [`Fitter::clear_pending_weights`] drops them); an agent that leaves takes its
    /// weights with it (an id that comes back is a new agent).
    pub fn set_agent_weight(&mut self, agent: u64, action: ActionId, w: f64) -> Result<(), Error> {
        check_weight("weight", w)?;
        let a = usize::from(self.known(action)?);
        let n = self.graph.actions.len();
        let weights = match self.index_of(agent) {
            Some(i) => {
                let a = &mut self.agents[i];
                // Its plan was made under the old weights.
                a.plan.refresh = i64::MIN;
                &mut a.weights
            }
            None => &mut self.pending_for(agent)?.weights,
        };
        if weights.is_empty() {
            *weights = vec![1.0; n];
        }
        weights[a] = w;
        Ok(())
    }

    /// Sets the host's level of detail for agent `id` (`docs/runtime.md`, "Levels of
    /// detail"); it takes effect at the next graph frame. For an agent not seen yet it is
    /// kept and applies from its first step, as [`Fitter::set_agent_weight`]'s weights
    /// are. [`Detail::Reduced`] takes seconds in (0, 3600].
    pub fn set_detail(&mut self, id: u64, detail: Detail) -> Result<(), Error> {
        let every = look_every(detail, self.graph.fps)?;
        match self.index_of(id) {
            Some(i) => self.apply_detail(i, detail, every),
            None => self.pending_for(id)?.detail = Some(detail),
        }
        Ok(())
    }

    /// Puts agent `id` in group `group` (`None`: in none), from the next graph frame on.
    /// People of one group are each other's companions: where the graph's training knew
    /// groups ([`Graph::companions`]), a companion is a stimulus type of its own, so an
    /// agent talks with its companions as the training's people did, and with strangers
    /// as they did. A group belongs to the id, present or not, until it is set again;
    /// groups are numbers of the host's choosing.
    pub fn set_group(&mut self, id: u64, group: Option<u64>) {
        match group {
            Some(g) => self.groups.insert(id, g),
            None => self.groups.remove(&id),
        };
        if let Some(i) = self.index_of(id) {
            let a = &mut self.agents[i];
            if a.group != group {
                a.group = group;
                // What it saw was seen with other companions.
                a.plan.sig = None;
                a.plan.refresh = i64::MIN;
            }
        }
    }

    /// Agent `id`'s group ([`Fitter::set_group`]).
    pub fn group(&self, id: u64) -> Option<u64> {
        self.groups.get(&id).copied()
    }

    /// Agent `id`'s level of detail (`None` for an agent not present).
    pub fn detail(&self, id: u64) -> Option<Detail> {
        self.find(id).map(|a| a.detail)
    }

    /// Gives agent `i` its level of detail: one that goes off forgets its history (it
    /// records none while off) and one that comes back looks at its stimuli again once it
    /// has a history.
    pub(crate) fn apply_detail(&mut self, i: usize, detail: Detail, every: u32) {
        let a = &mut self.agents[i];
        let was_off = a.detail == Detail::Off;
        let off = detail == Detail::Off;
        a.detail = detail;
        a.look_every = every;
        if off && !was_off {
            a.pos.clear();
            a.tags.clear();
            a.frames_present = 0;
        }
        if was_off && !off {
            // Evaluated afresh once its history is long enough, from its next sample on.
            a.plan.sig = None;
            a.plan.refresh = i64::MIN;
            self.hosts[i] = Host::default();
        }
        self.hot[i].off = off;
        self.hot[i].due = a.plan.due;
    }

    /// Drops the weights and levels of detail set for agents that have not joined (they
    /// would otherwise wait for ever); returns for how many agents they were dropped.
    pub fn clear_pending_weights(&mut self) -> usize {
        std::mem::take(&mut self.pending).len()
    }

    /// Advances one graph frame: `frame` counts frames of the graph's rate
    /// ([`Graph::fps`], 25 for the built-in scenes) and must increase from call to call.
    /// Use [`Fitter::advance`] or [`Fitter::step_at`] when the host ticks at another rate.
    ///
    /// `agents` are the agents present (in any order, ids unique); an agent missing from
    /// the list has left. Bad input (a frame not after the last, a non-finite position or
    /// heading, an id twice) is an [`Error::Input`] and leaves the fitter as it was.
    pub fn step(
        &mut self,
        frame: i64,
        agents: &[AgentInput],
        pois: &[PoiInput],
    ) -> Result<Step<'_>, Error> {
        if let Some(last) = self.clock.tick
            && frame <= last
        {
            return Err(InputError::FrameNotAfter { last, frame }.into());
        }
        if frame.unsigned_abs() > MAX_TICK as u64 {
            return Err(InputError::BadFrame(frame).into());
        }
        self.begin(agents, pois, frame)?;
        self.tick(frame, 1.0, true);
        self.clock.tick = Some(frame);
        self.clock.time = Some(frame as f64 / self.graph.fps);
        Ok(self.finish(1))
    }

    /// Advances the host's clock to `time` seconds (never backwards): runs every graph
    /// frame k with k / fps in (last time, `time`], on positions interpolated between the
    /// last call's and these, so decisions, minimal lengths and histories follow real
    /// time at any tick rate, fixed or variable. A call before the next graph frame only
    /// records the positions (no frame runs; the tags stay). The first call runs the
    /// frame at `time`. A call more than [`FitterParams::max_catch_up_s`] (default
    /// [`crate::MAX_CATCH_UP_S`]) after the last runs only the frames of its last that many
    /// seconds (a paused game does not replay the
    /// pause). Errors as [`Fitter::step`], and a time that is not finite.
    pub fn step_at(
        &mut self,
        time: f64,
        agents: &[AgentInput],
        pois: &[PoiInput],
    ) -> Result<Step<'_>, Error> {
        let fps = self.graph.fps;
        if !time.is_finite() || (time * fps).abs() > MAX_TICK as f64 {
            return Err(InputError::BadTime(time).into());
        }
        if let Some(last) = self.clock.time
            && time < last
        {
            return Err(InputError::TimeBackwards { last, time }.into());
        }
        // The graph frame at `time`; the epsilon keeps k / fps * fps from rounding below k.
        let end = (time * fps + 1e-7).floor() as i64;
        let first = self.clock.tick.map_or(end, |t| t + 1);
        let catch_up = (self.policy.params.max_catch_up_s * fps).ceil().max(1.0) as i64;
        let first = first.max(end - catch_up + 1);
        self.begin(agents, pois, first.min(end))?;
        let prev = self.clock.time;
        let mut frames = 0;
        for k in first..=end {
            let alpha = match prev {
                Some(tp) if time > tp => ((k as f64 / fps - tp) / (time - tp)).clamp(0.0, 1.0),
                _ => 1.0,
            };
            self.tick(k, alpha, k == end);
            frames += 1;
        }
        if frames > 0 {
            self.clock.tick = Some(end);
        }
        self.clock.time = Some(time);
        Ok(self.finish(frames))
    }

    /// Advances the host's clock by `dt` seconds (≥ 0) from the last call (from 0 at the
    /// first): [`Fitter::step_at`] the new time.
    pub fn advance(
        &mut self,
        dt: f64,
        agents: &[AgentInput],
        pois: &[PoiInput],
    ) -> Result<Step<'_>, Error> {
        if !(dt >= 0.0 && dt.is_finite()) {
            return Err(InputError::BadStep(dt).into());
        }
        // A step that takes the clock out of range is the step's fault.
        match self.step_at(self.clock.time.unwrap_or(0.0) + dt, agents, pois) {
            Err(Error::Input(InputError::BadTime(_))) => Err(InputError::BadStep(dt).into()),
            r => r,
        }
    }

    /// The last graph frame run (`None` before the first).
    pub fn frame(&self) -> Option<i64> {
        self.clock.tick
    }

    /// The host time of the last call, in seconds (`None` before the first).
    pub fn time(&self) -> Option<f64> {
        self.clock.time
    }

    /// Agent `id`'s last decision explained: each candidate's score, weight, probability
    /// and validity verdict, and the training examples behind its score. `None` unless
    /// the fitter records explanations ([`FitterParams::with_explain`]) and the agent
    /// has decided since it joined.
    pub fn explain(&self, id: u64) -> Option<&Explanation> {
        self.find(id)?.last.as_deref()
    }

    /// The factor on agent `id`'s preferred speed for a host whose idle walkers never
    /// stand: its current action's [`Graph::walking`], with this instance's draw. An instance
    /// stands (0) or walks (the gait's walk factor) from its first frame to its last; the
    /// draw comes from (seed, agent id, the frame the action started), so it is the same
    /// at any thread count and after a restore. 1 while idling; `None` for an agent not
    /// present.
    pub fn speed_factor(&self, id: u64) -> Option<f64> {
        let a = self.find(id)?;
        let walking = self.graph.walking(ActionId(a.action));
        let draw = mix(
            mix(self.policy.params.seed ^ STAND_STREAM, id),
            a.since as u64,
        );
        Some(walking.speed_factor((draw >> 11) as f64 / (1u64 << 53) as f64))
    }

    /// Every present agent's tag now, sorted by id: the last call's
    /// ([`Step::tags`]), or a restored snapshot's before any call.
    pub fn tags(&self) -> &[(u64, Tag)] {
        &self.tags
    }

    /// The current tag of an agent.
    pub fn tag(&self, id: u64) -> Option<Tag> {
        self.index_of(id).map(|i| self.tags[i].1)
    }

    /// The index of present agent `id`.
    pub(crate) fn index_of(&self, id: u64) -> Option<usize> {
        self.hot.binary_search_by_key(&id, |h| h.id).ok()
    }

    fn find(&self, id: u64) -> Option<&Agent> {
        self.index_of(id).map(|i| &*self.agents[i])
    }

    /// Whether this frame's agents share their own bookkeeping between threads.
    pub(crate) fn shares_bookkeeping(&self) -> bool {
        self.agents.len() >= self.wide_from
    }

    /// The stimuli configuration agent `id` sees now (as its next query would be built);
    /// `None` for an agent that has not taken part in a graph frame yet, or is off. (A
    /// game reads it through `build::FitterParts`.)
    pub(crate) fn config_of(&self, id: u64) -> Option<Config> {
        let i = self.index_of(id)?;
        let seen = |a: &Agent| !a.pos.is_empty();
        if !seen(&self.agents[i]) {
            return None;
        }
        let members: Vec<u32> = (0..self.agents.len() as u32)
            .filter(|&j| seen(&self.agents[j as usize]))
            .collect();
        let latest: Vec<Vec2> = members
            .iter()
            .map(|&j| *self.agents[j as usize].pos.back().unwrap_or(&Vec2::ZERO))
            .collect();
        let snap = Snapshot::at(
            &self.graph,
            &self.policy,
            &self.agents,
            &members,
            &self.pois,
            0,
            &latest,
        );
        let mut s = Scratch::default();
        snap.configure(i, &mut s);
        Some(s.config)
    }

    /// Number of agents present.
    pub fn agents(&self) -> usize {
        self.agents.len()
    }
}

/// Crowds smaller than this run a frame on one thread unless two decisions are due.
pub(crate) const SERIAL_BELOW_AGENTS: usize = 256;

/// Crowds this large share the agents' own bookkeeping (recording the frame, taking
/// the outcomes) between threads. Measured with `bench scale`: at 100,000 agents it
/// saves time; at 10,000, where the agents fit in the caches, it cost more than it
/// saved (the agents then move between the cores' caches).
pub(crate) const PARALLEL_BOOKKEEPING_AGENTS: usize = 50_000;
