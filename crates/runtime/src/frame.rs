//! A fitter's frame, inside: who joined and left, recording the graph frame, the
//! decisions of the agents due, and what they change (`docs/runtime.md`, "Per graph
//! frame").

use std::collections::VecDeque;

use crowdfit_traj::{Grid, NEIGHBOUR_CELL_M, NONE, Vec2};
use rand_chacha::ChaCha8Rng;
use rand_core::SeedableRng;

use crate::agent::{Agent, Plan, Scratch, Snapshot, sample_at};
use crate::decide::{Outcome, decide, validate};
use crate::fitter::{
    Host, Hot, SERIAL_BELOW_AGENTS, Stage, check_pois, checked_agents, look_every, mix,
};
use crate::inputs::{AgentInput, Detail, Event, EventKind, PoiInput, Tag, TargetId};
use crate::{ActionId, Error, Fitter};

impl Fitter {
    /// Checks a call's input, then applies who joined and left (left agents end their
    /// actions at `frame`) and records the new host samples. On an error nothing changes.
    pub(crate) fn begin(
        &mut self,
        agents: &[AgentInput],
        pois: &[PoiInput],
        frame: i64,
    ) -> Result<(), Error> {
        let mut copy = std::mem::take(&mut self.input);
        let mut sorted_pois = pois.to_vec();
        let checked = checked_agents(agents, &mut copy);
        let input = match checked.and_then(|a| check_pois(&mut sorted_pois).map(|()| a)) {
            Ok(a) => a,
            Err(e) => {
                self.input = copy;
                return Err(e.into());
            }
        };
        self.pois = sorted_pois;
        self.events.clear();
        self.explained.clear();
        // Who joined in a call that ran no graph frame takes part from this call's first.
        if self.waiting > 0 {
            for h in self.hot.iter_mut().filter(|h| h.stage == Stage::Joining) {
                h.stage = Stage::Ready;
            }
        }
        let sample = |inp: &AgentInput| (inp.pos, inp.heading.and_then(|h| h.try_normalize()));
        let same =
            input.len() == self.hot.len() && input.iter().zip(&self.hot).all(|(i, h)| i.id == h.id);
        if same {
            // An agent off records nothing: its samples are not kept (on events).
            let skip_off = self.on_events();
            for ((inp, h), host) in input.iter().zip(&self.hot).zip(self.hosts.iter_mut()) {
                if !(skip_off && h.off) {
                    host.prev = host.latest;
                    host.latest = Some(sample(inp));
                }
            }
        } else {
            self.rejoin(input, frame, sample);
        }
        self.input = copy;
        Ok(())
    }

    /// Rebuilds the lists of agents from a call's input (sorted, ids unique): who is not
    /// in it has left, who is new joins.
    fn rejoin(
        &mut self,
        input: &[AgentInput],
        frame: i64,
        sample: impl Fn(&AgentInput) -> crate::agent::Sample,
    ) {
        let de = self.decide_every();
        let skip_off = self.on_events();
        let old_agents = std::mem::take(&mut self.agents);
        let old_hot = std::mem::take(&mut self.hot);
        let old_hosts = std::mem::take(&mut self.hosts);
        let old_tags = std::mem::take(&mut self.tags);
        self.agents.reserve(input.len());
        self.hot.reserve(input.len());
        self.hosts.reserve(input.len());
        self.tags.reserve(input.len());
        let mut old = old_agents
            .into_iter()
            .zip(old_hot)
            .zip(old_hosts)
            .zip(old_tags)
            .peekable();
        for inp in input {
            while let Some((((gone, _), _), _)) = old.next_if(|(((_, h), _), _)| h.id < inp.id) {
                self.left(&gone, frame);
            }
            match old.next_if(|(((_, h), _), _)| h.id == inp.id) {
                Some((((a, h), mut host), t)) => {
                    if !(skip_off && h.off) {
                        host.prev = host.latest;
                        host.latest = Some(sample(inp));
                    }
                    self.agents.push(a);
                    self.hot.push(h);
                    self.hosts.push(host);
                    self.tags.push(t);
                }
                None => {
                    let a = self.fresh(inp.id, de);
                    self.hot.push(Hot {
                        id: inp.id,
                        stage: Stage::Joining,
                        off: a.detail == Detail::Off,
                        due: a.plan.due,
                        evaluated: false,
                    });
                    self.hosts.push(Host {
                        latest: Some(sample(inp)),
                        prev: None,
                    });
                    self.tags.push((
                        inp.id,
                        Tag {
                            action: ActionId(NONE),
                            target: None,
                        },
                    ));
                    self.agents.push(a);
                }
            }
        }
        for (((gone, _), _), _) in old {
            self.left(&gone, frame);
        }
        self.waiting = self.hot.iter().filter(|h| h.stage != Stage::Active).count();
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

    /// A new agent `id`, with what was waiting for it.
    fn fresh(&mut self, id: u64, decide_every: u32) -> Box<Agent> {
        let seed = mix(self.policy.params.seed, id);
        let pending = self.pending.remove(&id).unwrap_or_default();
        let detail = pending.detail.unwrap_or_default();
        Box::new(Agent {
            id,
            pos: VecDeque::with_capacity(self.history_len + 1),
            tags: VecDeque::with_capacity(self.history_len + 1),
            heading: None,
            action: NONE,
            since: i64::MIN / 2,
            target: None,
            rng: ChaCha8Rng::seed_from_u64(seed),
            weights: pending.weights,
            frames_present: 0,
            phase: (mix(seed, 7) % u64::from(decide_every.max(1))) as u32,
            last: None,
            plan: Plan::new(),
            detail,
            look_every: look_every(detail, self.graph.fps).unwrap_or(1),
            evaluated: false,
            group: self.groups.get(&id).copied(),
            pairs: Vec::new(),
        })
    }

    /// Runs graph frame `k`: every agent records its host sample interpolated at `alpha`,
    /// then decides or checks its action. With `admit`, the agents that joined take part.
    pub(crate) fn tick(&mut self, k: i64, alpha: f64, admit: bool) {
        if self.waiting > 0 {
            for h in self.hot.iter_mut() {
                if h.stage == Stage::Ready || (admit && h.stage == Stage::Joining) {
                    h.stage = Stage::Active;
                }
            }
            self.waiting = self.hot.iter().filter(|h| h.stage != Stage::Active).count();
        }
        let de = self.decide_every();
        let events = self.on_events();
        let wide = self.shares_bookkeeping();
        // Who records the frame (and is seen by others), and who is processed: every
        // active agent on a clock; on events, those not off, and those off whose plan is
        // due.
        let (mut members, mut work) = (
            std::mem::take(&mut self.members),
            std::mem::take(&mut self.work),
        );
        members.clear();
        work.clear();
        for (i, h) in self.hot.iter().enumerate() {
            if h.stage != Stage::Active {
                continue;
            }
            if !events || !h.off {
                members.push(i as u32);
                work.push(i as u32);
            } else if h.due <= k || !h.evaluated {
                work.push(i as u32);
            }
        }
        let (history_len, heading_params, fps) = (
            self.history_len,
            &self.graph.extract.heading,
            self.graph.fps,
        );
        let record = |(a, h): (&mut Agent, &Host)| -> Vec2 {
            let (pos, heading) = match h.latest {
                Some(latest) => sample_at(latest, h.prev, alpha),
                // (Never: a member has a sample.)
                None => (*a.pos.back().unwrap_or(&Vec2::ZERO), None),
            };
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
        map_each(
            picked(&mut self.agents, &self.hosts, &members),
            wide,
            record,
            &mut self.latest,
        );
        // The frame's grid of who is seen, built once. The companion detector looks every
        // few frames, at the positions just recorded; this frame's decisions and tests see
        // the companions it finds.
        let mut grid = Grid::new(NEIGHBOUR_CELL_M, self.latest.iter().copied());
        if let Some(d) = self
            .policy
            .detector
            .filter(|d| k.rem_euclid(i64::from(d.every)) == 0)
        {
            let snap = Snapshot::with_grid(
                &self.graph,
                &self.policy,
                &self.agents,
                &members,
                &self.pois,
                k,
                &self.latest,
                grid,
            );
            let mut near = Vec::new();
            let looks: Vec<Vec<(u64, crowdfit_traj::PairClock)>> = members
                .iter()
                .map(|&i| crate::companions::look(&snap, i as usize, &d, &mut near))
                .collect();
            grid = snap.grid;
            for (&i, pairs) in members.iter().zip(looks) {
                self.agents[i as usize].pairs = pairs;
            }
        }
        let mut outcomes = std::mem::take(&mut self.outcomes);
        {
            let snap = Snapshot::with_grid(
                &self.graph,
                &self.policy,
                &self.agents,
                &members,
                &self.pois,
                k,
                &self.latest,
                grid,
            );
            let due = |a: &Agent| {
                a.frames_present > u64::from(snap.graph.extract.history_frames)
                    && (k + i64::from(a.phase)).rem_euclid(i64::from(de)) == 0
            };
            let hot = &self.hot;
            let one = |j: usize, s: &mut Scratch| -> Outcome {
                let i = work[j] as usize;
                if events {
                    if hot[i].off {
                        crate::events::step_blind(&snap, i, s)
                    } else {
                        crate::events::step(&snap, i, s, de)
                    }
                } else if due(&snap.agents[i]) {
                    decide(&snap, i, s, de)
                } else {
                    validate(&snap, i, s)
                }
            };
            // A small crowd with at most one decision due has too little work to share
            // between threads: waking them would cost more.
            let parallel = work.len() >= SERIAL_BELOW_AGENTS
                || (!events
                    && work
                        .iter()
                        .filter(|&&i| due(&self.agents[i as usize]))
                        .nth(1)
                        .is_some());
            run_all(work.len(), one, parallel, &mut outcomes);
        }
        // Each agent takes its outcome (threads share it, as above); the outcome keeps
        // what the agent did before, for the events.
        let take = |(a, o): (&mut Agent, &mut Outcome)| {
            if let Some(w) = o.rng.take() {
                a.rng.set_word_pos(w);
            }
            if let Some(p) = o.plan.take() {
                a.plan = *p;
                a.evaluated = true;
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
            o.due = a.plan.due;
            o.evaluated = a.evaluated;
        };
        let refs = picked(&mut self.agents, &self.hosts, &work)
            .into_iter()
            .map(|(a, _)| a)
            .collect();
        zip_each(refs, &mut outcomes, wide, take);
        // Then, in agent order: the counters, the explanations, the events and the tags.
        for (j, o) in outcomes.drain(..).enumerate() {
            let i = work[j] as usize;
            if let Some(st) = &o.stats {
                self.stats.add(st);
            }
            let h = &mut self.hot[i];
            h.due = o.due;
            h.evaluated = o.evaluated;
            if o.explain.is_empty() && !o.changed {
                continue;
            }
            let a = &mut self.agents[i];
            if let Some(last) = o.explain.last() {
                a.last = Some(Box::new(last.clone()));
            }
            self.explained.extend(o.explain);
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
                    let (id, action, target) = (a.id, a.action, a.target);
                    self.events.push(Event {
                        frame: k,
                        agent: id,
                        kind: EventKind::Started,
                        action: ActionId(action),
                        target,
                    });
                    self.tags[i].1 = Tag {
                        action: ActionId(action),
                        target,
                    };
                    self.answered(k, id, action, target);
                } else {
                    self.tags[i].1 = Tag {
                        action: ActionId(a.action),
                        target: a.target,
                    };
                }
            }
        }
        self.outcomes = outcomes;
        self.members = members;
        self.work = work;
    }

    /// `Answered` when agent `id`'s new action, directed at another agent, meets that
    /// agent's action directed back at it: the two ends of a conversation, linked. When
    /// both started this frame, the one of the higher id answers (once).
    fn answered(&mut self, k: i64, id: u64, action: u16, target: Option<TargetId>) {
        let Some(TargetId::Agent(other)) = target else {
            return;
        };
        let Some(j) = self.index_of(other) else {
            return;
        };
        let b = &self.agents[j];
        if b.action == NONE || b.target != Some(TargetId::Agent(id)) {
            return;
        }
        if b.since == k && other > id {
            return;
        }
        self.events.push(Event {
            frame: k,
            agent: id,
            kind: EventKind::Answered,
            action: ActionId(action),
            target,
        });
    }

    /// What a call that ran `frames` graph frames returns.
    pub(crate) fn finish(&mut self, frames: u32) -> crate::Step<'_> {
        crate::Step {
            tags: &self.tags,
            events: &self.events,
            frames,
            explanations: &self.explained,
        }
    }
}

/// The agents at `indices` (ascending) with their host samples, as one list of
/// references (the boxes of the others are not touched).
fn picked<'a>(
    agents: &'a mut [Box<Agent>],
    hot: &'a [Host],
    indices: &[u32],
) -> Vec<(&'a mut Agent, &'a Host)> {
    let mut out = Vec::with_capacity(indices.len());
    let mut it = agents.iter_mut().zip(hot);
    let mut next = 0usize;
    for &i in indices {
        // (`nth` on these iterators skips without visiting.)
        if let Some((a, h)) = it.nth(i as usize - next) {
            out.push((&mut **a, h));
        }
        next = i as usize + 1;
    }
    out
}

/// The fewest agents a thread takes of the shared bookkeeping (a handful in the tests,
/// so that their small crowds are split too).
#[cfg(feature = "parallel")]
const BOOKKEEPING_CHUNK: usize = if cfg!(test) { 4 } else { 1024 };

/// `f` of every item, in order, into `out` (its room reused); in parallel with the
/// `parallel` feature when `parallel` says so. `f` touches only its item, so the result
/// is the same either way.
fn map_each<I: Send, T: Send>(
    items: Vec<I>,
    parallel: bool,
    f: impl Fn(I) -> T + Sync + Send,
    out: &mut Vec<T>,
) {
    #[cfg(feature = "parallel")]
    if parallel {
        use rayon::prelude::*;
        return items
            .into_par_iter()
            .with_min_len(BOOKKEEPING_CHUNK)
            .map(f)
            .collect_into_vec(out);
    }
    let _ = parallel;
    out.clear();
    out.extend(items.into_iter().map(f));
}

/// `f` of every agent with its outcome; in parallel as [`map_each`].
fn zip_each(
    agents: Vec<&mut Agent>,
    outcomes: &mut [Outcome],
    parallel: bool,
    f: impl Fn((&mut Agent, &mut Outcome)) + Sync + Send,
) {
    #[cfg(feature = "parallel")]
    if parallel {
        use rayon::prelude::*;
        return agents
            .into_par_iter()
            .zip(outcomes.par_iter_mut())
            .with_min_len(BOOKKEEPING_CHUNK)
            .for_each(f);
    }
    let _ = parallel;
    agents.into_iter().zip(outcomes.iter_mut()).for_each(f);
}

/// `one` of every item 0..n, in order, into `out` (its room reused); in parallel with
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

/// `one` of every item 0..n, in order, into `out` (its room reused).
#[cfg(not(feature = "parallel"))]
fn run_all(
    n: usize,
    one: impl Fn(usize, &mut Scratch) -> Outcome,
    _parallel: bool,
    out: &mut Vec<Outcome>,
) {
    run_serial(n, one, out);
}

/// `one` of every item 0..n on this thread, in order, into `out`.
fn run_serial(n: usize, one: impl Fn(usize, &mut Scratch) -> Outcome, out: &mut Vec<Outcome>) {
    let mut s = Scratch::default();
    out.clear();
    out.extend((0..n).map(|i| one(i, &mut s)));
}

#[cfg(all(test, feature = "parallel"))]
mod tests {
    use super::*;
    use crate::build::SceneFeed;
    use crate::{FitterParams, Graph};
    use crowdfit_sim::storefront::{StorefrontParams, generate};

    /// Every frame's tags and events of a store-front crowd fitted by a committed tiny
    /// graph (schema 9 decides on events, schema 8 on a clock), with the bookkeeping
    /// shared from `wide_from` agents on, on `threads`, a third of the agents at reduced
    /// detail and a tenth off for a while.
    fn run(fixture: &str, wide_from: usize, threads: usize) -> String {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../../fixtures/graphs")
            .join(fixture);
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
                for a in &agents {
                    let d = match a.id % 10 {
                        0 if (300..900).contains(&frame) => Detail::Off,
                        1..=3 => Detail::Reduced(0.5),
                        _ => Detail::Full,
                    };
                    if f.detail(a.id) != Some(d) {
                        f.set_detail(a.id, d).unwrap();
                    }
                }
                let step = f.step(frame, &agents, &feed.pois).unwrap();
                out.push_str(&format!("{frame} {:?} {:?}\n", step.tags, step.events));
            }
            out
        })
    }

    #[test]
    fn shared_bookkeeping_gives_the_same_tags_and_events_as_serial() {
        for fixture in ["tiny-v9.bin", "tiny-v8.bin"] {
            let serial = run(fixture, usize::MAX, 1);
            assert!(serial.contains("Started") && serial.contains("Ended"));
            for threads in [1, 4] {
                assert!(
                    run(fixture, 0, threads) == serial,
                    "{fixture}: shared bookkeeping on {threads} threads differs from the serial"
                );
            }
        }
    }
}
