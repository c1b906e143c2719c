//! A running fitter's state as a versioned artifact ([`crate::Fitter::snapshot`],
//! [`crate::Fitter::restore`]): every agent's action, age, history, generator position,
//! weights, level of detail and plan, the clock, the global and pending weights.
//! Explanations are not kept, nor the graph's evidence table (a cache: its values are
//! the keys' own).

use rand_chacha::ChaCha8Rng;
use rand_core::SeedableRng;
use serde::{Deserialize, Serialize};

use crowdfit_artifact::{ArtifactKind, Body, Digest};

use crate::agent::{Agent, Plan, Sample};
use crate::decide::DecisionStats;
use crate::fitter::{Clock, Host, Hot, MAX_PENDING_AGENTS, Pending, Stage, look_every};
use crate::inputs::{Detail, PoiInput, Tag, TargetId};
use crate::look::Sig;
use crate::{ActionId, Error, Fitter, FitterParams, Graph, KernelQuery, Method, Vec2};

/// The snapshot artifact's body.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SnapshotBody {
    /// Digest of the graph the fitter ran over: a snapshot restores only onto it.
    pub(crate) graph: Digest,
    pub(crate) params: ParamsState,
    /// How often the global weights changed (the agents' plans record it).
    pub(crate) generation: u64,
    /// Per action id, the global weight.
    pub(crate) weights: Vec<f64>,
    /// Every present agent, by id.
    pub(crate) agents: Vec<AgentState>,
    pub(crate) pois: Vec<(u64, Vec2)>,
    /// decisions, held_min_len, ended_invalid, continuation_refused, scored,
    /// stimuli_changed, refreshed, table_hits, table_misses.
    pub(crate) stats: [u64; 9],
    pub(crate) pending: Vec<(u64, Vec<f64>, Option<DetailState>)>,
    pub(crate) tick: Option<i64>,
    pub(crate) time: Option<f64>,
    /// The host's groups, by agent id.
    pub(crate) groups: Vec<(u64, u64)>,
}

impl Body for SnapshotBody {
    const KIND: ArtifactKind = ArtifactKind {
        magic: *b"CFFS",
        name: "fitter snapshot",
        // 2: the agents' plans of the learned timing on events, levels of detail, the
        // refresh and kernel settings; one list of agents with their stage. 3: the host's
        // groups.
        schema_version: 3,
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
    pub refresh_s: f64,
    /// 0 the default, 1 exact, 2 the table.
    pub kernel_query: u8,
    pub infer_companions: Option<crowdfit_traj::DetectorParams>,
}

impl ParamsState {
    fn of(p: &FitterParams) -> Self {
        Self {
            seed: p.seed,
            decide_every: p.decide_every,
            none_weight: p.none_weight,
            method: match p.method {
                Method::Graph => 0,
                Method::Random => 1,
                Method::RandomValidity => 2,
                Method::Prior => 3,
            },
            explain: p.explain,
            exhaustive: p.exhaustive,
            max_catch_up_s: p.max_catch_up_s,
            refresh_s: p.refresh_s,
            kernel_query: match p.kernel_query {
                None => 0,
                Some(KernelQuery::Exact) => 1,
                Some(KernelQuery::Table) => 2,
            },
            infer_companions: p.infer_companions,
        }
    }

    fn params(&self) -> Result<FitterParams, String> {
        let method = match self.method {
            0 => Method::Graph,
            1 => Method::Random,
            2 => Method::RandomValidity,
            3 => Method::Prior,
            m => return Err(format!("unknown method {m}")),
        };
        let mut p = FitterParams::default()
            .with_seed(self.seed)
            .with_decide_every(self.decide_every)
            .with_none_weight(self.none_weight)
            .with_method(method)
            .with_explain(self.explain)
            .with_max_catch_up(self.max_catch_up_s)
            .with_refresh(self.refresh_s);
        p.exhaustive = self.exhaustive;
        p.kernel_query = match self.kernel_query {
            0 => None,
            1 => Some(KernelQuery::Exact),
            2 => Some(KernelQuery::Table),
            k => return Err(format!("unknown kernel query {k}")),
        };
        if let Some(d) = &self.infer_companions {
            d.validate()?;
        }
        p.infer_companions = self.infer_companions;
        Ok(p)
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

/// A level of detail: 0 full, 1 reduced (with its seconds), 2 off.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub(crate) struct DetailState(u8, f64);

impl DetailState {
    fn of(d: Detail) -> Self {
        match d {
            Detail::Full => Self(0, 0.0),
            Detail::Reduced(s) => Self(1, s),
            Detail::Off => Self(2, 0.0),
        }
    }

    fn detail(self) -> Result<Detail, String> {
        match self {
            Self(0, _) => Ok(Detail::Full),
            Self(1, s) if s > 0.0 && s <= 3600.0 => Ok(Detail::Reduced(s)),
            Self(2, _) => Ok(Detail::Off),
            Self(k, s) => Err(format!("a level of detail {k} ({s} s) that does not exist")),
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
    /// 0 joining, 1 ready, 2 active.
    stage: u8,
    pos: Vec<Vec2>,
    tags: Vec<u16>,
    heading: Option<Vec2>,
    action: u16,
    since: i64,
    target: Option<TargetState>,
    /// The tag the fitter last reported.
    tag: (u16, Option<TargetState>),
    rng: RngState,
    weights: Vec<f64>,
    frames_present: u64,
    phase: u32,
    host: Option<Sample>,
    host_prev: Option<Sample>,
    plan: PlanState,
    detail: DetailState,
    evaluated: bool,
    /// The companion detector's clocks (other agent's id, frames), sorted by id.
    pairs: Vec<(u64, u32)>,
}

/// An agent's [`Plan`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(crate) struct PlanState {
    due: i64,
    refresh: i64,
    sig: Option<(u8, u64)>,
    generation: u64,
    dest: Vec<(u16, f64)>,
}

impl PlanState {
    fn of(p: &Plan) -> Self {
        Self {
            due: p.due,
            refresh: p.refresh,
            sig: p.sig.map(|s| (s.coarse, s.valid)),
            generation: p.generation,
            dest: p.dest.clone(),
        }
    }

    fn plan(&self, actions: usize) -> Result<Plan, String> {
        if !self
            .dest
            .iter()
            .all(|&(k, w)| usize::from(k) < actions && w.is_finite() && w >= 0.0)
        {
            return Err("a plan with an action the graph does not have or a bad rate".into());
        }
        if self
            .sig
            .is_some_and(|(c, _)| usize::from(c) >= crate::timing::COARSE)
        {
            return Err("a plan with a coarse configuration that does not exist".into());
        }
        Ok(Plan {
            due: self.due,
            refresh: self.refresh,
            sig: self.sig.map(|(coarse, valid)| Sig { coarse, valid }),
            generation: self.generation,
            dest: self.dest.clone(),
        })
    }
}

impl AgentState {
    fn of(a: &Agent, h: &Hot, host: &Host, t: &Tag) -> Self {
        Self {
            id: a.id,
            stage: match h.stage {
                Stage::Joining => 0,
                Stage::Ready => 1,
                Stage::Active => 2,
            },
            pos: a.pos.iter().copied().collect(),
            tags: a.tags.iter().copied().collect(),
            heading: a.heading,
            action: a.action,
            since: a.since,
            target: a.target.map(TargetState::of),
            tag: (t.action.0, t.target.map(TargetState::of)),
            rng: RngState::of(&a.rng),
            weights: a.weights.clone(),
            frames_present: a.frames_present,
            phase: a.phase,
            host: host.latest,
            host_prev: host.prev,
            plan: PlanState::of(&a.plan),
            detail: DetailState::of(a.detail),
            evaluated: a.evaluated,
            pairs: a.pairs.iter().map(|(id, c)| (*id, c.0)).collect(),
        }
    }

    /// The agent, if the state is one a fitter over `actions` actions at `fps`, keeping
    /// `history` samples and deciding every `every` frames, could have made; else what is
    /// wrong.
    fn agent(
        &self,
        actions: usize,
        history: usize,
        every: u32,
        fps: f64,
    ) -> Result<(Box<Agent>, Hot, Host, Tag), String> {
        let id = self.id;
        if self.pos.len() != self.tags.len() || self.pos.len() > history + 1 {
            return Err(format!(
                "agent {id}: a history of {} samples",
                self.pos.len()
            ));
        }
        if !self.pairs.windows(2).all(|w| w[0].0 < w[1].0) {
            return Err(format!("agent {id}: companion clocks out of order"));
        }
        let action_ok = |a: u16| usize::from(a) < actions;
        if !action_ok(self.action)
            || !action_ok(self.tag.0)
            || !self.tags.iter().all(|&t| action_ok(t))
        {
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
        let host_ok = |(p, h): &Sample| finite(p) && h.as_ref().is_none_or(finite);
        if !self.pos.iter().all(finite)
            || !self.heading.as_ref().is_none_or(finite)
            || !self.host.as_ref().is_none_or(host_ok)
            || !self.host_prev.as_ref().is_none_or(host_ok)
        {
            return Err(format!("agent {id}: a position that is not finite"));
        }
        let stage = match self.stage {
            0 => Stage::Joining,
            1 => Stage::Ready,
            2 => Stage::Active,
            s => return Err(format!("agent {id}: stage {s}")),
        };
        let detail = self
            .detail
            .detail()
            .map_err(|e| format!("agent {id}: {e}"))?;
        let plan = self
            .plan
            .plan(actions)
            .map_err(|e| format!("agent {id}: {e}"))?;
        let a = Agent {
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
            last: None,
            detail,
            look_every: look_every(detail, fps).map_err(|e| format!("agent {id}: {e}"))?,
            evaluated: self.evaluated,
            plan,
            // Set from the snapshot's groups once every agent is read.
            group: None,
            pairs: self
                .pairs
                .iter()
                .map(|&(id, c)| (id, crowdfit_traj::PairClock(c)))
                .collect(),
        };
        let host = Host {
            latest: self.host,
            prev: self.host_prev,
        };
        let h = Hot {
            id,
            stage,
            off: detail == Detail::Off,
            due: a.plan.due,
            evaluated: a.evaluated,
        };
        let t = Tag {
            action: ActionId(self.tag.0),
            target: self.tag.1.map(TargetState::id),
        };
        Ok((Box::new(a), h, host, t))
    }
}

impl Fitter {
    /// The fitter's whole state as a versioned artifact (magic `CFFS`): every agent's
    /// action, age, history, generator position, weights, level of detail and schedule,
    /// the clock, the global and pending weights and the parameters.
    /// [`Fitter::restore`] over the same graph continues exactly where this fitter
    /// stands: the same tags and events as if it had never stopped. The last decisions'
    /// explanations are not kept.
    pub fn snapshot(&self) -> Vec<u8> {
        let s = &self.stats;
        let body = SnapshotBody {
            graph: self.graph.digest(),
            params: ParamsState::of(&self.policy.params),
            generation: self.policy.generation,
            weights: self.policy.weights.clone(),
            agents: self
                .agents
                .iter()
                .zip(&self.hot)
                .zip(&self.hosts)
                .zip(&self.tags)
                .map(|(((a, h), host), t)| AgentState::of(a, h, host, &t.1))
                .collect(),
            pois: self.pois.iter().map(|p| (p.id, p.pos)).collect(),
            stats: [
                s.decisions,
                s.held_min_len,
                s.ended_invalid,
                s.continuation_refused,
                s.scored,
                s.stimuli_changed,
                s.refreshed,
                s.table_hits,
                s.table_misses,
            ],
            pending: self
                .pending
                .iter()
                .map(|(id, p)| (*id, p.weights.clone(), p.detail.map(DetailState::of)))
                .collect(),
            tick: self.clock.tick,
            time: self.clock.time,
            groups: self.groups.iter().map(|(id, g)| (*id, *g)).collect(),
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
    pub fn restore(graph: impl Into<std::sync::Arc<Graph>>, bytes: &[u8]) -> Result<Self, Error> {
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
        let params = b.params.params().map_err(bad)?;
        // Parameters no fitter could have been made with are a bad snapshot, not a bad
        // parameter of the caller's.
        let mut f = Self::new(graph, params).map_err(|e| match e {
            Error::Params(m) => bad(format!("its parameters: {m}")),
            e => e,
        })?;
        f.policy.generation = b.generation;
        let n = f.graph.actions.len();
        if b.weights.len() != n || !b.weights.iter().all(|w| w.is_finite() && *w >= 0.0) {
            return Err(bad("bad action weights".to_owned()));
        }
        f.policy.weights = b.weights;
        let (every, history, fps) = (f.decide_every(), f.history_len, f.graph.fps);
        for s in &b.agents {
            let (a, h, host, t) = s.agent(n, history, every, fps).map_err(bad)?;
            f.tags.push((a.id, t));
            f.agents.push(a);
            f.hot.push(h);
            f.hosts.push(host);
        }
        if !f.hot.windows(2).all(|w| w[0].id < w[1].id) {
            return Err(bad("agents out of order".to_owned()));
        }
        f.waiting = f.hot.iter().filter(|h| h.stage != Stage::Active).count();
        if !b.pois.iter().all(|(_, p)| p.is_finite()) {
            return Err(bad("a POI position that is not finite".to_owned()));
        }
        f.pois = b
            .pois
            .iter()
            .map(|&(id, pos)| PoiInput { id, pos })
            .collect();
        let [
            decisions,
            held_min_len,
            ended_invalid,
            continuation_refused,
            scored,
            stimuli_changed,
            refreshed,
            table_hits,
            table_misses,
        ] = b.stats;
        f.stats = DecisionStats {
            decisions,
            held_min_len,
            ended_invalid,
            continuation_refused,
            scored,
            stimuli_changed,
            refreshed,
            table_hits,
            table_misses,
        };
        if b.pending.len() > MAX_PENDING_AGENTS
            || !b
                .pending
                .iter()
                .all(|(_, w, _)| w.is_empty() || w.len() == n)
        {
            return Err(bad("bad pending weights".to_owned()));
        }
        for (id, weights, detail) in b.pending {
            let detail = detail.map(DetailState::detail).transpose().map_err(bad)?;
            f.pending.insert(id, Pending { weights, detail });
        }
        f.groups = b.groups.into_iter().collect();
        for a in &mut f.agents {
            a.group = f.groups.get(&a.id).copied();
        }
        // The clock within the range `step` and `step_at` accept, so that the restored
        // fitter can be advanced (a clock of 1e300 restored, then every call failed).
        let max_time = crate::fitter::MAX_TICK as f64 / fps;
        if b.time
            .is_some_and(|t| !(t.is_finite() && t.abs() <= max_time))
            || b.tick
                .is_some_and(|t| t.unsigned_abs() > crate::fitter::MAX_TICK as u64)
        {
            return Err(bad(format!(
                "a clock outside ±{max_time:.3e} s (±2^53 graph frames)"
            )));
        }
        f.clock = Clock {
            tick: b.tick,
            time: b.time,
        };
        Ok(f)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::AgentInput;

    fn graph() -> std::sync::Arc<Graph> {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../../fixtures/graphs/tiny-v10.bin");
        std::sync::Arc::new(Graph::load(&path).unwrap())
    }

    /// A fitter that has run 80 frames with six agents walking in pairs.
    fn running(g: &std::sync::Arc<Graph>) -> Fitter {
        let mut f = Fitter::new(g.clone(), FitterParams::default().with_seed(5)).unwrap();
        for frame in 0..80 {
            let agents: Vec<AgentInput> = (0..6)
                .map(|i| AgentInput {
                    id: i + 1,
                    pos: Vec2::new(
                        (i / 2) as f64 * 1.5 + 0.05 * frame as f64,
                        1.0 + 0.6 * (i % 2) as f64,
                    ),
                    heading: None,
                })
                .collect();
            f.step(frame, &agents, &[]).unwrap();
        }
        f
    }

    /// The snapshot's bytes with its body changed by `edit`.
    fn crafted(f: &Fitter, edit: impl FnOnce(&mut SnapshotBody)) -> Vec<u8> {
        let mut a: crowdfit_artifact::Artifact<SnapshotBody> = crowdfit_artifact::decode(
            std::path::Path::new("<snapshot>"),
            &f.snapshot(),
            crowdfit_artifact::DEFAULT_SIZE_LIMIT,
        )
        .unwrap();
        edit(&mut a.body);
        crowdfit_artifact::encode(&a).unwrap()
    }

    /// Issue 38, items 12 and 13: a clock of 1e300 restored with OK (and every advance
    /// then failed); a NaN `none_weight` or an out-of-range `max_catch_up` was a bad
    /// parameter, not a bad snapshot.
    #[test]
    fn a_snapshot_no_fitter_could_have_made_is_a_bad_snapshot() {
        let g = graph();
        let f = running(&g);
        type Edit = Box<dyn FnOnce(&mut SnapshotBody)>;
        let cases: [(&str, Edit); 6] = [
            ("clock", Box::new(|b| b.time = Some(1e300))),
            ("clock", Box::new(|b| b.time = Some(-1e300))),
            ("clock", Box::new(|b| b.tick = Some(i64::MAX))),
            ("none_weight", Box::new(|b| b.params.none_weight = f64::NAN)),
            ("catch", Box::new(|b| b.params.max_catch_up_s = 1e300)),
            ("catch", Box::new(|b| b.params.max_catch_up_s = -1.0)),
        ];
        for (what, edit) in cases {
            let bytes = crafted(&f, edit);
            match Fitter::restore(g.clone(), &bytes) {
                Err(Error::Snapshot(m)) => {
                    assert!(m.contains(what) || m.contains("parameters"), "{what}: {m}")
                }
                Err(e) => panic!("{what}: not a snapshot error: {e:?}"),
                Ok(_) => panic!("{what}: restored"),
            }
        }
        // The snapshot as taken restores and advances.
        let mut r = Fitter::restore(g.clone(), &f.snapshot()).unwrap();
        assert!(r.advance(0.04, &[], &[]).is_ok());
    }

    /// Issue 38, item 14: a restored fitter's tags were empty until its next call.
    #[test]
    fn a_restored_fitter_has_its_tags_before_any_call() {
        let g = graph();
        let f = running(&g);
        assert_eq!(f.tags().len(), 6);
        let r = Fitter::restore(g, &f.snapshot()).unwrap();
        assert_eq!(r.tags(), f.tags());
    }
}
