//! The fitter: the per-frame API a game calls.

use std::collections::{BTreeMap, VecDeque};
use std::sync::Arc;

use crowdfit_extract::Config;
use crowdfit_traj::{NONE, Vec2};
use rand_chacha::ChaCha8Rng;
use rand_core::SeedableRng;

use crate::agent::{Agent, Scratch, Snapshot};
use crate::decide::{DecisionStats, Outcome, decide, validate};
use crate::explanation::Explanation;
use crate::inputs::{AgentInput, Event, EventKind, PoiInput, Tag};
use crate::params::Policy;
use crate::{ActionId, Error, FitterParams, Graph, InputError, Locomotion};

/// The fitter: tags every agent of a running crowd, frame by frame.
#[derive(Debug)]
#[expect(
    clippy::vec_box,
    reason = "boxed agents: see `agents` (measured: a third of the fitter's time outside \
              the query at 10,000 agents)"
)]
pub struct Fitter {
    graph: Arc<Graph>,
    policy: Policy,
    /// Sorted by id. Boxed: the lists are rebuilt whenever someone joins or leaves, which
    /// then moves a pointer per agent rather than the whole agent.
    agents: Vec<Box<Agent>>,
    pois: Vec<PoiInput>,
    tags: Vec<(u64, Tag)>,
    events: Vec<Event>,
    /// The decisions of the last call, explained (when explanations are on).
    explained: Vec<Explanation>,
    stats: DecisionStats,
    history_len: usize,
    /// Weights set for agents not seen yet, applied at their first step.
    pending: BTreeMap<u64, Vec<f64>>,
    clock: Clock,
    /// The last call's agents, sorted (kept for its buffer).
    input: Vec<AgentInput>,
    /// Agents that joined in this call: they take part from its last graph frame, never
    /// at frames before they came.
    joining: Vec<Box<Agent>>,
    /// Agents that joined in an earlier call that ran no graph frame: they take part from
    /// this call's first.
    ready: Vec<Box<Agent>>,
    /// An empty list with room for everyone, swapped with `agents` when it is rebuilt, so
    /// that no frame allocates (and faults in) a list of every agent.
    spare: Vec<Box<Agent>>,
    /// The last frame's outcomes (reused for the same reason).
    outcomes: Vec<Outcome>,
    /// Every agent's position at the last graph frame, in `agents`' order: the frame's
    /// neighbour grid is built from it rather than through every agent's box and ring.
    latest: Vec<Vec2>,
    /// Crowds at least this large share the agents' own bookkeeping between threads
    /// ([`PARALLEL_BOOKKEEPING_AGENTS`]; the tests set it to compare both ways).
    wide_from: usize,
}

/// Merges `b` (sorted by id, like `a`) into `a`, through `spare` (left empty, with room),
/// and returns `b` emptied (with its room).
#[expect(clippy::vec_box, reason = "the fitter's lists (see `Fitter`)")]
fn merge_into(
    a: &mut Vec<Box<Agent>>,
    mut b: Vec<Box<Agent>>,
    spare: &mut Vec<Box<Agent>>,
) -> Vec<Box<Agent>> {
    if b.is_empty() {
        return b;
    }
    let mut out = std::mem::take(spare);
    out.clear();
    out.reserve(a.len() + b.len());
    {
        let mut x = a.drain(..).peekable();
        let mut y = b.drain(..).peekable();
        loop {
            let next = match (x.peek(), y.peek()) {
                (Some(p), Some(q)) if q.id < p.id => y.next(),
                (Some(_), _) => x.next(),
                (None, _) => y.next(),
            };
            match next {
                Some(v) => out.push(v),
                None => break,
            }
        }
    }
    *spare = std::mem::replace(a, out);
    b
}

/// Where a fitter's clock stands.
#[derive(Debug, Clone, Copy, Default)]
struct Clock {
    /// The last graph frame run.
    tick: Option<i64>,
    /// The host time of the last call, in seconds.
    time: Option<f64>,
}

/// At most this many agents not yet joined may have weights waiting for them
/// ([`Fitter::set_agent_weight`]).
pub const MAX_PENDING_AGENTS: usize = 1 << 16;

/// The largest graph frame number (2^53, where f64 still counts every frame).
const MAX_TICK: i64 = 1 << 53;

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

/// Sorts a call's agents and POIs by id and checks them.
fn check_input(agents: &mut [AgentInput], pois: &mut [PoiInput]) -> Result<(), InputError> {
    for a in agents.iter() {
        if !a.pos.is_finite() || a.heading.is_some_and(|h| !h.is_finite()) {
            return Err(InputError::NonFiniteAgent(a.id));
        }
    }
    agents.sort_by_key(|a| a.id);
    if let Some(w) = agents.windows(2).find(|w| w[0].id == w[1].id) {
        return Err(InputError::DuplicateAgent(w[0].id));
    }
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
        let c = params.max_catch_up_s;
        if !(c > 0.0 && c <= 3600.0) {
            return Err(Error::Params(format!(
                "max_catch_up_s must be in (0, 3600] seconds, found {c}"
            )));
        }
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
            events: Vec::new(),
            explained: Vec::new(),
            stats: DecisionStats::default(),
            history_len,
            pending: BTreeMap::new(),
            clock: Clock::default(),
            input: Vec::new(),
            joining: Vec::new(),
            ready: Vec::new(),
            spare: Vec::new(),
            outcomes: Vec::new(),
            latest: Vec::new(),
            wide_from: PARALLEL_BOOKKEEPING_AGENTS,
        })
    }

    /// The fitter's whole state as a versioned artifact (magic `CFFS`): every agent's
    /// action, age, history, generator position and weights, the clock, the global and
    /// pending weights and the parameters. [`Fitter::restore`] over the same graph
    /// continues exactly where this fitter stands: the same tags and events as if it had
    /// never stopped. The last decisions' explanations are not kept.
    pub fn snapshot(&self) -> Vec<u8> {
        use crate::snapshot::{AgentState, ParamsState, SnapshotBody, TargetState};
        let states = |v: &[Box<Agent>]| v.iter().map(|a| AgentState::of(a)).collect();
        let p = &self.policy.params;
        let s = &self.stats;
        let body = SnapshotBody {
            graph: self.graph.digest(),
            params: ParamsState {
                seed: p.seed,
                decide_every: p.decide_every,
                none_weight: p.none_weight,
                method: ParamsState::method_of(p.method),
                explain: p.explain,
                exhaustive: p.exhaustive,
                max_catch_up_s: p.max_catch_up_s,
            },
            weights: self.policy.weights.clone(),
            agents: states(&self.agents),
            ready: states(&self.ready),
            joining: states(&self.joining),
            pois: self.pois.iter().map(|p| (p.id, p.pos)).collect(),
            tags: self
                .tags
                .iter()
                .map(|(id, t)| (*id, t.action.0, t.target.map(TargetState::of)))
                .collect(),
            stats: [
                s.decisions,
                s.held_min_len,
                s.ended_invalid,
                s.continuation_refused,
                s.scored,
            ],
            pending: self
                .pending
                .iter()
                .map(|(id, w)| (*id, w.clone()))
                .collect(),
            tick: self.clock.tick,
            time: self.clock.time,
        };
        crowdfit_artifact::encode(&crowdfit_artifact::Artifact {
            provenance: crowdfit_artifact::Provenance::new("fitter snapshot"),
            body,
        })
        .expect("a snapshot encodes")
    }

    /// A fitter restored from [`Fitter::snapshot`]'s bytes over `graph`, which must be the
    /// graph the snapshot was taken against (else [`Error::Snapshot`]). Bytes that are no
    /// snapshot, or one no fitter could have made, are refused with what is wrong.
    pub fn restore(graph: impl Into<Arc<Graph>>, bytes: &[u8]) -> Result<Self, Error> {
        use crate::snapshot::SnapshotBody;
        let graph = graph.into();
        let a: crowdfit_artifact::Artifact<SnapshotBody> = crowdfit_artifact::decode(
            std::path::Path::new("<snapshot>"),
            bytes,
            crowdfit_artifact::DEFAULT_SIZE_LIMIT,
        )?;
        let b = a.body;
        let bad = |m: String| Error::Snapshot(m);
        if b.graph != graph.digest() {
            return Err(bad(
                "it was taken against another graph than this one".to_owned()
            ));
        }
        let method = b
            .params
            .method()
            .ok_or_else(|| bad(format!("unknown method {}", b.params.method)))?;
        let mut params = FitterParams::default()
            .with_seed(b.params.seed)
            .with_decide_every(b.params.decide_every)
            .with_none_weight(b.params.none_weight)
            .with_method(method)
            .with_explain(b.params.explain)
            .with_max_catch_up(b.params.max_catch_up_s);
        params.exhaustive = b.params.exhaustive;
        let mut f = Self::new(graph, params)?;
        let n = f.graph.actions.len();
        if b.weights.len() != n || !b.weights.iter().all(|w| w.is_finite() && *w >= 0.0) {
            return Err(bad("bad action weights".to_owned()));
        }
        f.policy.weights = b.weights;
        let every = f.decide_every();
        let history = f.history_len;
        let agents = |v: &[crate::snapshot::AgentState]| -> Result<Vec<Box<Agent>>, Error> {
            let mut out = Vec::with_capacity(v.len());
            for s in v {
                out.push(Box::new(s.agent(n, history, every).map_err(bad)?));
            }
            if !out.windows(2).all(|w| w[0].id < w[1].id) {
                return Err(bad("agents out of order".to_owned()));
            }
            Ok(out)
        };
        f.agents = agents(&b.agents)?;
        f.ready = agents(&b.ready)?;
        f.joining = agents(&b.joining)?;
        if !b.pois.iter().all(|(_, p)| p.is_finite()) {
            return Err(bad("a POI position that is not finite".to_owned()));
        }
        f.pois = b
            .pois
            .iter()
            .map(|&(id, pos)| PoiInput { id, pos })
            .collect();
        if !b.tags.iter().all(|t| usize::from(t.1) < n) {
            return Err(bad("a tag of an action the graph does not have".to_owned()));
        }
        f.tags = b
            .tags
            .iter()
            .map(|&(id, a, t)| {
                (
                    id,
                    Tag {
                        action: ActionId(a),
                        target: t.map(|t| t.id()),
                    },
                )
            })
            .collect();
        let [
            decisions,
            held_min_len,
            ended_invalid,
            continuation_refused,
            scored,
        ] = b.stats;
        f.stats = DecisionStats {
            decisions,
            held_min_len,
            ended_invalid,
            continuation_refused,
            scored,
        };
        if b.pending.len() > MAX_PENDING_AGENTS || !b.pending.iter().all(|(_, w)| w.len() == n) {
            return Err(bad("bad pending weights".to_owned()));
        }
        f.pending = b.pending.into_iter().collect();
        if b.time.is_some_and(|t| !t.is_finite()) {
            return Err(bad("a clock that is not finite".to_owned()));
        }
        f.clock = Clock {
            tick: b.tick,
            time: b.time,
        };
        Ok(f)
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

    /// Scales the weight of `action` for one agent. For an agent not seen yet the weight
    /// is kept and applies from its first step ([`MAX_PENDING_AGENTS`] such agents at
    /// most; [`Fitter::clear_pending_weights`] drops them); an agent that leaves takes its
    /// weights with it (an id that comes back is a new agent).
    pub fn set_agent_weight(&mut self, agent: u64, action: &str, w: f64) -> Result<(), Error> {
        check_weight("weight", w)?;
        let a = self.action_id(action)? as usize;
        let n = self.graph.actions.len();
        let present = self.find(agent).is_some();
        if !present
            && !self.pending.contains_key(&agent)
            && self.pending.len() >= MAX_PENDING_AGENTS
        {
            return Err(Error::Params(format!(
                "weights wait for {MAX_PENDING_AGENTS} agents that have not joined; clear \
                 them (clear_pending_weights) or set weights once agents are present"
            )));
        }
        let weights = match self.find_mut(agent) {
            Some(a) => &mut a.weights,
            None => self.pending.entry(agent).or_default(),
        };
        if weights.is_empty() {
            *weights = vec![1.0; n];
        }
        weights[a] = w;
        Ok(())
    }

    /// Drops the weights set for agents that have not joined (they would otherwise wait
    /// for ever); returns how many agents' weights were dropped.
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
        self.step_at(self.clock.time.unwrap_or(0.0) + dt, agents, pois)
    }

    /// The last graph frame run (`None` before the first).
    pub fn frame(&self) -> Option<i64> {
        self.clock.tick
    }

    /// The host time of the last call, in seconds (`None` before the first).
    pub fn time(&self) -> Option<f64> {
        self.clock.time
    }

    /// Checks a call's input, then applies who joined and left (left agents end their
    /// actions at `frame`) and records the new host samples. On an error nothing changes.
    fn begin(&mut self, agents: &[AgentInput], pois: &[PoiInput], frame: i64) -> Result<(), Error> {
        let mut input = std::mem::take(&mut self.input);
        input.clear();
        input.extend_from_slice(agents);
        let mut sorted_pois = pois.to_vec();
        let checked = check_input(&mut input, &mut sorted_pois);
        if let Err(e) = checked {
            self.input = input;
            return Err(e.into());
        }
        self.pois = sorted_pois;
        self.events.clear();
        self.explained.clear();
        let de = self.decide_every();
        self.ready = merge_into(
            &mut self.agents,
            std::mem::take(&mut self.ready),
            &mut self.spare,
        );
        self.joining = merge_into(
            &mut self.agents,
            std::mem::take(&mut self.joining),
            &mut self.spare,
        );
        let mut before = std::mem::replace(&mut self.agents, std::mem::take(&mut self.spare));
        self.agents.clear();
        self.agents.reserve(input.len());
        let mut old = before.drain(..).peekable();
        for inp in &input {
            while let Some(gone) = old.next_if(|a| a.id < inp.id) {
                self.left(&gone, frame);
            }
            let sample = (inp.pos, inp.heading.and_then(|h| h.try_normalize()));
            let a = match old.next_if(|a| a.id == inp.id) {
                Some(mut a) => {
                    a.host_prev = Some(a.host);
                    a.host = sample;
                    if a.pos.is_empty() {
                        self.ready.push(a);
                        continue;
                    }
                    a
                }
                None => {
                    let mut a = self.fresh(inp.id, de);
                    a.host = sample;
                    self.joining.push(a);
                    continue;
                }
            };
            self.agents.push(a);
        }
        for gone in old {
            self.left(&gone, frame);
        }
        self.spare = before;
        self.input = input;
        Ok(())
    }

    fn left(&mut self, a: &Agent, frame: i64) {
        if a.action != NONE {
            self.events.push(Event {
                frame,
                agent: a.id,
                kind: EventKind::Ended,
                action: ActionId(a.action),
                target: a.target,
            });
        }
    }

    /// Runs graph frame `k`: every agent records its host sample interpolated at `alpha`,
    /// then decides or checks its action. With `admit`, the agents that joined take part.
    fn tick(&mut self, k: i64, alpha: f64, admit: bool) {
        self.ready = merge_into(
            &mut self.agents,
            std::mem::take(&mut self.ready),
            &mut self.spare,
        );
        if admit {
            self.joining = merge_into(
                &mut self.agents,
                std::mem::take(&mut self.joining),
                &mut self.spare,
            );
        }
        let de = self.decide_every();
        // Each agent's own bookkeeping touches only that agent, so large crowds share it
        // between threads (at 100,000 agents it had been a sixth of the frame, serial).
        let wide = self.shares_bookkeeping();
        let (history_len, heading_params, fps) = (
            self.history_len,
            &self.graph.extract.heading,
            self.graph.fps,
        );
        let record = |a: &mut Agent| -> Vec2 {
            let (pos, heading) = a.sample_at(alpha);
            a.pos.push_back(pos);
            a.tags.push_back(a.action);
            if a.pos.len() > history_len {
                a.pos.pop_front();
                a.tags.pop_front();
            }
            a.frames_present += 1;
            a.heading = match heading {
                Some(h) => Some(h),
                // (Read in the ring: making it contiguous moved the whole history of
                // every agent every frame.)
                None => heading_params.step_at(a.pos.len(), |i| a.pos[i], fps, a.heading),
            };
            pos
        };
        map_each(&mut self.agents, wide, record, &mut self.latest);
        let mut outcomes = std::mem::take(&mut self.outcomes);
        {
            let snap = self.frame_view(k, &self.latest);
            let due = |a: &Agent| {
                a.frames_present > u64::from(snap.graph.extract.history_frames)
                    && (k + i64::from(a.phase)).rem_euclid(i64::from(de)) == 0
            };
            let one = |i: usize, s: &mut Scratch| -> Outcome {
                if due(&snap.agents[i]) {
                    decide(&snap, i, s, de)
                } else {
                    validate(&snap, i, s)
                }
            };
            // A small crowd with at most one decision due has too little work to share
            // between threads: waking them would cost more.
            let parallel = self.agents.len() >= SERIAL_BELOW_AGENTS
                || self.agents.iter().filter(|a| due(a)).nth(1).is_some();
            run_all(self.agents.len(), one, parallel, &mut outcomes);
        }
        // Each agent takes its outcome (threads share it, as above); the outcome keeps
        // what the agent did before, for the events.
        let take = |a: &mut Agent, o: &mut Outcome| {
            if let Some(rng) = o.rng.take() {
                a.rng = *rng;
            }
            if o.action != a.action {
                a.since = k;
            }
            o.changed = o.action != a.action || o.target != a.target;
            std::mem::swap(&mut a.action, &mut o.action);
            std::mem::swap(&mut a.target, &mut o.target);
            if let Some(t) = a.tags.back_mut() {
                *t = a.action;
            }
        };
        zip_each(&mut self.agents, &mut outcomes, wide, take);
        // Then, in agent order: the counters, the explanations and the events.
        for (i, o) in outcomes.drain(..).enumerate() {
            self.stats.add(&o.stats);
            if o.explain.is_none() && !o.changed {
                continue;
            }
            let a = &mut self.agents[i];
            if let Some(e) = o.explain {
                self.explained.push((*e).clone());
                a.last = Some(e);
            }
            if o.changed {
                if o.action != NONE {
                    self.events.push(Event {
                        frame: k,
                        agent: a.id,
                        kind: EventKind::Ended,
                        action: ActionId(o.action),
                        target: o.target,
                    });
                }
                if a.action != NONE {
                    self.events.push(Event {
                        frame: k,
                        agent: a.id,
                        kind: EventKind::Started,
                        action: ActionId(a.action),
                        target: a.target,
                    });
                }
            }
        }
        self.outcomes = outcomes;
    }

    /// The tags of every present agent after a call that ran `frames` graph frames.
    fn finish(&mut self, frames: u32) -> Step<'_> {
        let tag_of = |a: &Agent| {
            (
                a.id,
                Tag {
                    action: ActionId(a.action),
                    target: a.target,
                },
            )
        };
        let mut tags = std::mem::take(&mut self.tags);
        let wide = self.shares_bookkeeping();
        map_each(&mut self.agents, wide, |a| tag_of(a), &mut tags);
        tags.extend(self.ready.iter().chain(&self.joining).map(|a| tag_of(a)));
        if !self.joining.is_empty() || !self.ready.is_empty() {
            tags.sort_by_key(|t| t.0);
        }
        self.tags = tags;
        Step {
            tags: &self.tags,
            events: &self.events,
            frames,
            explanations: &self.explained,
        }
    }

    fn fresh(&mut self, id: u64, decide_every: u32) -> Box<Agent> {
        let seed = mix(self.policy.params.seed, id);
        Box::new(Agent {
            id,
            pos: VecDeque::with_capacity(self.history_len + 1),
            tags: VecDeque::with_capacity(self.history_len + 1),
            heading: None,
            action: NONE,
            since: i64::MIN / 2,
            target: None,
            rng: ChaCha8Rng::seed_from_u64(seed),
            weights: self.pending.remove(&id).unwrap_or_default(),
            frames_present: 0,
            phase: (mix(seed, 7) % u64::from(decide_every.max(1))) as u32,
            host: (Vec2::ZERO, None),
            host_prev: None,
            last: None,
        })
    }

    /// Agent `id`'s last decision explained: each candidate's score, weight, probability
    /// and validity verdict, and the training examples behind its score. `None` unless
    /// the fitter records explanations ([`FitterParams::with_explain`]) and the agent
    /// has decided since it joined.
    pub fn explain(&self, id: u64) -> Option<&Explanation> {
        self.find(id)?.last.as_deref()
    }

    /// What agent `id`'s current action does to walking, learned from the training
    /// tracks ([`Graph::locomotion`]): its mean speed factor, share standing and how
    /// squarely it faces the tag's target. [`Fitter::speed_factor`] turns the first two
    /// into this instance's speed.
    pub fn locomotion(&self, id: u64) -> Option<Locomotion> {
        let a = self.find(id)?;
        Some(self.graph.locomotion(ActionId(a.action)))
    }

    /// The factor on agent `id`'s preferred speed for a host whose idle walkers never
    /// stand: its current action's [`Graph::gait`], with this instance's draw. An instance
    /// stands (0) or walks (the gait's walk factor) from its first frame to its last; the
    /// draw comes from (seed, agent id, the frame the action started), so it is the same
    /// at any thread count and after a restore. 1 while idling; `None` for an agent not
    /// present.
    pub fn speed_factor(&self, id: u64) -> Option<f64> {
        let a = self.find(id)?;
        let gait = self.graph.gait(ActionId(a.action));
        let draw = mix(
            mix(self.policy.params.seed ^ STAND_STREAM, id),
            a.since as u64,
        );
        Some(gait.speed_factor((draw >> 11) as f64 / (1u64 << 53) as f64))
    }

    /// The current tag of an agent.
    pub fn tag(&self, id: u64) -> Option<Tag> {
        self.find(id).map(|a| Tag {
            action: ActionId(a.action),
            target: a.target,
        })
    }

    /// The present agent `id`: the three lists are each sorted by id.
    fn find(&self, id: u64) -> Option<&Agent> {
        [&self.agents, &self.ready, &self.joining]
            .into_iter()
            .find_map(|l| l.binary_search_by_key(&id, |a| a.id).ok().map(|i| &*l[i]))
    }

    fn find_mut(&mut self, id: u64) -> Option<&mut Agent> {
        [&mut self.agents, &mut self.ready, &mut self.joining]
            .into_iter()
            .find_map(|l| {
                let i = l.binary_search_by_key(&id, |a| a.id).ok()?;
                Some(&mut *l[i])
            })
    }

    /// Whether this frame's agents share their own bookkeeping between threads.
    fn shares_bookkeeping(&self) -> bool {
        self.agents.len() >= self.wide_from
    }

    /// What every decision of a frame reads, the agents' latest positions being `latest`.
    fn frame_view(&self, frame: i64, latest: &[Vec2]) -> Snapshot<'_> {
        Snapshot::at(
            &self.graph,
            &self.policy,
            &self.agents,
            &self.pois,
            frame,
            latest,
        )
    }

    /// The stimuli configuration agent `id` sees now (as its next query would be built);
    /// `None` for an agent that has not taken part in a graph frame yet. (A game reads it
    /// through `build::FitterParts`.)
    pub(crate) fn config_of(&self, id: u64) -> Option<Config> {
        let i = self.agents.binary_search_by_key(&id, |a| a.id).ok()?;
        let latest: Vec<Vec2> = self
            .agents
            .iter()
            .map(|a| *a.pos.back().unwrap_or(&Vec2::ZERO))
            .collect();
        let snap = self.frame_view(0, &latest);
        let mut s = Scratch::default();
        snap.configure(i, &mut s);
        Some(s.config)
    }

    /// Number of agents present.
    pub fn agents(&self) -> usize {
        self.agents.len() + self.ready.len() + self.joining.len()
    }
}

/// Crowds smaller than this run a frame on one thread unless two decisions are due.
const SERIAL_BELOW_AGENTS: usize = 256;

/// Crowds this large share the agents' own bookkeeping (recording the frame, taking
/// the outcomes, the tags) between threads. Measured with `bench scale`: at 100,000
/// agents it saves time; at 10,000, where the agents fit in the caches, it cost more
/// than it saved (the agents then move between the cores' caches).
const PARALLEL_BOOKKEEPING_AGENTS: usize = 50_000;

/// The fewest agents a thread takes of the shared bookkeeping (a handful in the tests,
/// so that their small crowds are split too).
#[cfg(feature = "parallel")]
const BOOKKEEPING_CHUNK: usize = if cfg!(test) { 4 } else { 1024 };

/// `f` of every agent, in order, into `out` (its room reused); in parallel with the
/// `parallel` feature when `parallel` says so. `f` touches only its agent, so the result
/// is the same either way.
fn map_each<T: Send>(
    agents: &mut [Box<Agent>],
    parallel: bool,
    f: impl Fn(&mut Agent) -> T + Sync + Send,
    out: &mut Vec<T>,
) {
    #[cfg(feature = "parallel")]
    if parallel {
        use rayon::prelude::*;
        return agents
            .par_iter_mut()
            .with_min_len(BOOKKEEPING_CHUNK)
            .map(|a| f(a))
            .collect_into_vec(out);
    }
    let _ = parallel;
    out.clear();
    out.extend(agents.iter_mut().map(|a| f(a)));
}

/// `f` of every agent with its outcome; in parallel as [`map_each`].
fn zip_each(
    agents: &mut [Box<Agent>],
    outcomes: &mut [Outcome],
    parallel: bool,
    f: impl Fn(&mut Agent, &mut Outcome) + Sync + Send,
) {
    #[cfg(feature = "parallel")]
    if parallel {
        use rayon::prelude::*;
        return agents
            .par_iter_mut()
            .zip(outcomes.par_iter_mut())
            .with_min_len(BOOKKEEPING_CHUNK)
            .for_each(|(a, o)| f(a, o));
    }
    let _ = parallel;
    agents.iter_mut().zip(outcomes).for_each(|(a, o)| f(a, o));
}

/// `one` of every agent 0..n, in order, into `out` (its room reused); in parallel with
/// the `parallel` feature when `parallel` says so. The result is the same either way.
#[cfg(feature = "parallel")]
fn run_all(
    n: usize,
    one: impl Fn(usize, &mut Scratch) -> Outcome + Sync,
    parallel: bool,
    out: &mut Vec<Outcome>,
) {
    use rayon::prelude::*;
    if !parallel {
        return run_serial(n, one, out);
    }
    (0..n)
        .into_par_iter()
        .map_init(Scratch::default, |s, i| one(i, s))
        .collect_into_vec(out);
}

/// `one` of every agent 0..n, in order, into `out` (its room reused).
#[cfg(not(feature = "parallel"))]
fn run_all(
    n: usize,
    one: impl Fn(usize, &mut Scratch) -> Outcome,
    _parallel: bool,
    out: &mut Vec<Outcome>,
) {
    run_serial(n, one, out);
}

/// `one` of every agent 0..n on this thread, in order, into `out`.
fn run_serial(n: usize, one: impl Fn(usize, &mut Scratch) -> Outcome, out: &mut Vec<Outcome>) {
    let mut s = Scratch::default();
    out.clear();
    out.extend((0..n).map(|i| one(i, &mut s)));
}

#[cfg(all(test, feature = "parallel"))]
mod tests {
    use super::*;
    use crate::SceneFeed;
    use crowdfit_sim::storefront::{StorefrontParams, generate};

    /// Every frame's tags and events of a store-front crowd fitted by the committed tiny
    /// graph, with the bookkeeping shared from `wide_from` agents on, on `threads`.
    fn run(wide_from: usize, threads: usize) -> String {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../../fixtures/graphs/tiny-v8.bin");
        let graph = Graph::load(&path).unwrap();
        let crowd = generate(
            &StorefrontParams {
                seconds: 60.0,
                arrivals_per_s: 1.0,
                ..StorefrontParams::default()
            },
            5,
        );
        let feed = SceneFeed::new(&crowd.scene);
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let mut f = Fitter::new(graph, FitterParams::default().with_seed(2)).unwrap();
            f.wide_from = wide_from;
            let (mut agents, mut out) = (Vec::new(), String::new());
            for frame in 0..1500 {
                feed.agents_at(frame, &mut agents);
                let step = f.step(frame, &agents, &feed.pois).unwrap();
                out.push_str(&format!("{frame} {:?} {:?}\n", step.tags, step.events));
            }
            out
        })
    }

    #[test]
    fn shared_bookkeeping_gives_the_same_tags_and_events_as_serial() {
        let serial = run(usize::MAX, 1);
        assert!(serial.contains("Started") && serial.contains("Ended"));
        for threads in [1, 4] {
            assert!(
                run(0, threads) == serial,
                "shared bookkeeping on {threads} threads differs from the serial"
            );
        }
    }
}
