//! What a game host meets: any tick rate, events, and bad input.

use std::collections::BTreeMap;

use crowdfit_runtime::build::SceneFeed;
use crowdfit_runtime::{
    ActionId, AgentInput, Error, EventKind, Fitter, FitterParams, InputError, PoiInput, Tag,
    TargetId, Vec2, id_of,
};
use crowdfit_sim::storefront::{StorefrontParams, generate};
use crowdfit_traj::Scene;

use super::graph;
use crowdfit_runtime::build::{FitterParts, GraphParts};

/// The agents of `scene` at host time `t` seconds, positions interpolated between frames.
fn agents_at_time(scene: &Scene, t: f64, out: &mut Vec<AgentInput>) {
    out.clear();
    let f = t * scene.fps;
    for tr in &scene.people {
        let rel = f - tr.start_frame as f64;
        if rel < 0.0 || rel > (tr.len() - 1) as f64 {
            continue;
        }
        let k = rel.floor() as usize;
        let a = rel - k as f64;
        let p0 = tr.positions[k];
        let p1 = tr.positions[(k + 1).min(tr.len() - 1)];
        out.push(AgentInput {
            id: id_of(&tr.id),
            pos: p0.lerp(p1, a),
            heading: None,
        });
    }
}

fn pois(scene: &Scene) -> Vec<PoiInput> {
    SceneFeed::new(scene).pois
}

/// Behaviour statistics measured in host time: per action, instances and seconds.
#[derive(Debug, Default, Clone)]
struct Stats {
    seconds: f64,
    per_action: BTreeMap<u16, (u64, f64)>,
}

impl Stats {
    fn instances(&self) -> u64 {
        self.per_action.values().map(|v| v.0).sum()
    }
    fn action_seconds(&self) -> f64 {
        self.per_action.values().map(|v| v.1).sum()
    }
    fn per_minute(&self) -> f64 {
        self.instances() as f64 / (self.seconds / 60.0)
    }
    fn mean_len(&self) -> f64 {
        self.action_seconds() / self.instances() as f64
    }
}

/// Steps a fitter over `scene` at host times `times` (seconds, increasing) with
/// `Fitter::step_at`; each tag holds until the next host time. With `count_frames`, it
/// calls `Fitter::step` with the host tick's index instead, as if the host ran at the
/// graph's rate (the mistake time-based stepping removes).
fn host_run(scene: &Scene, times: &[f64], count_frames: bool) -> Stats {
    let mut f = Fitter::new(graph(), FitterParams::default().with_seed(3)).unwrap();
    let pois = pois(scene);
    let mut input = Vec::new();
    let mut last: BTreeMap<u64, ActionId> = BTreeMap::new();
    let mut st = Stats {
        seconds: times.last().unwrap() - times[0],
        ..Stats::default()
    };
    for (j, &t) in times.iter().enumerate() {
        agents_at_time(scene, t, &mut input);
        let step = if count_frames {
            f.step(j as i64, &input, &pois).unwrap()
        } else {
            f.step_at(t, &input, &pois).unwrap()
        };
        let dt = times.get(j + 1).map_or(0.0, |n| n - t);
        let mut now = BTreeMap::new();
        for (id, tag) in step.tags {
            if !tag.action.is_none() {
                let e = st.per_action.entry(tag.action.0).or_default();
                if last.get(id) != Some(&tag.action) {
                    e.0 += 1;
                }
                e.1 += dt;
            }
            now.insert(*id, tag.action);
        }
        last = now;
    }
    st
}

fn scene(seconds: f64, seed: u64) -> Scene {
    generate(
        &StorefrontParams {
            seconds,
            ..StorefrontParams::default()
        },
        seed,
    )
    .scene
}

/// Host times at a fixed rate over the scene, or jittered around 60 Hz.
fn times(scene: &Scene, hz: Option<f64>) -> Vec<f64> {
    let (f0, f1) = scene.frame_range();
    let (t0, t1) = (f0 as f64 / scene.fps, (f1 - 1) as f64 / scene.fps);
    let mut out = Vec::new();
    match hz {
        Some(hz) => {
            let n = ((t1 - t0) * hz).floor() as usize;
            out.extend((0..=n).map(|j| t0 + j as f64 / hz));
        }
        None => {
            // A variable step: 1/60 s ± 60 %, from a fixed sequence.
            let mut t = t0;
            let mut x: u64 = 0x2545_F491_4F6C_DD1D;
            while t <= t1 {
                out.push(t);
                x ^= x << 13;
                x ^= x >> 7;
                x ^= x << 17;
                let u = (x >> 11) as f64 / (1u64 << 53) as f64;
                t += (0.4 + 1.2 * u) / 60.0;
            }
        }
    }
    out
}

#[test]
fn behaviour_statistics_do_not_depend_on_the_tick_rate() {
    let s = scene(600.0, 11);
    let rates: [(&str, Option<f64>); 6] = [
        ("25 Hz", Some(25.0)),
        ("30 Hz", Some(30.0)),
        ("60 Hz", Some(60.0)),
        ("144 Hz", Some(144.0)),
        ("jittered ~60 Hz", None),
        ("10 Hz", Some(10.0)),
    ];
    let runs: Vec<(&str, Stats)> = rates
        .iter()
        .map(|(name, hz)| (*name, host_run(&s, &times(&s, *hz), false)))
        .collect();
    // Counting host ticks as graph frames at 60 Hz: the statistics move by far more.
    let naive = host_run(&s, &times(&s, Some(60.0)), true);
    let reference = &runs[0].1;
    let g = graph();
    println!("| host rate | instances / min | mean length (s) | per action: instances, mean s |");
    println!("|---|---|---|---|");
    for (name, st) in &runs {
        let per: Vec<String> = st
            .per_action
            .iter()
            .map(|(a, (n, secs))| format!("{} {n}, {:.2}", g.actions().name(*a), secs / *n as f64))
            .collect();
        println!(
            "| {name} | {:.2} | {:.3} | {} |",
            st.per_minute(),
            st.mean_len(),
            per.join("; ")
        );
    }
    println!(
        "| 60 Hz, host ticks counted as frames | {:.2} | {:.3} | |",
        naive.per_minute(),
        naive.mean_len()
    );
    assert!(reference.instances() > 200, "{reference:?}");
    let r = naive.mean_len() / reference.mean_len();
    assert!(r < 0.8, "frame counting should shorten actions: {r:.3}");
    for (name, st) in &runs[1..] {
        let r = st.per_minute() / reference.per_minute();
        assert!(
            (r - 1.0).abs() <= 0.05,
            "{name}: instances/min ratio {r:.3}"
        );
        let r = st.mean_len() / reference.mean_len();
        assert!((r - 1.0).abs() <= 0.05, "{name}: mean length ratio {r:.3}");
        // Every action common enough to measure (50 instances at 25 Hz) holds too.
        for (a, (n, secs)) in &reference.per_action {
            if *n < 50 {
                continue;
            }
            let (m, msecs) = st.per_action.get(a).copied().unwrap_or_default();
            let rn = m as f64 / *n as f64;
            let rl = (msecs / m as f64) / (secs / *n as f64);
            let name_a = g.actions().name(*a);
            assert!(
                (rn - 1.0).abs() <= 0.05,
                "{name}: {name_a} instances ratio {rn:.3}"
            );
            assert!(
                (rl - 1.0).abs() <= 0.05,
                "{name}: {name_a} length ratio {rl:.3}"
            );
        }
    }
}

#[test]
fn step_at_on_graph_frames_is_step() {
    // A host ticking at the graph's own rate gets exactly what frame stepping gives.
    let s = scene(90.0, 12);
    let mut a = Fitter::new(graph(), FitterParams::default()).unwrap();
    let mut b = Fitter::new(graph(), FitterParams::default()).unwrap();
    let feed = SceneFeed::new(&s);
    let mut input = Vec::new();
    let (f0, f1) = s.frame_range();
    for fr in f0..f1 {
        feed.agents_at(fr, &mut input);
        let ta = a.step(fr, &input, &feed.pois).unwrap().tags.to_vec();
        let sb = b.step_at(fr as f64 / s.fps, &input, &feed.pois).unwrap();
        assert_eq!(sb.frames, 1);
        assert_eq!(ta, sb.tags, "frame {fr}");
    }
    assert_eq!(decided(a.stats()), decided(b.stats()));
}

/// The counters of what the fitters decided (not of what the graph's shared evidence
/// table already held, which depends on who asked first).
fn decided(s: &crowdfit_runtime::DecisionStats) -> [u64; 4] {
    [
        s.decisions,
        s.held_min_len,
        s.ended_invalid,
        s.continuation_refused,
    ]
}

#[test]
fn events_say_every_change_of_the_tags() {
    let s = scene(120.0, 13);
    let mut f = Fitter::new(graph(), FitterParams::default()).unwrap();
    let pois = pois(&s);
    let mut input = Vec::new();
    // The state a host keeps from events alone.
    let mut state: BTreeMap<u64, Tag> = BTreeMap::new();
    let (mut started, mut ended, mut answered) = (0, 0, 0);
    for &t in &times(&s, Some(60.0)) {
        agents_at_time(&s, t, &mut input);
        let step = f.step_at(t, &input, &pois).unwrap();
        for e in step.events {
            assert!(!e.action.is_none());
            match e.kind {
                EventKind::Started => {
                    started += 1;
                    let before = state.insert(
                        e.agent,
                        Tag {
                            action: e.action,
                            target: e.target,
                        },
                    );
                    assert!(before.is_none(), "started over a running action: {e:?}");
                }
                EventKind::Ended => {
                    ended += 1;
                    let before = state.remove(&e.agent);
                    assert_eq!(
                        before,
                        Some(Tag {
                            action: e.action,
                            target: e.target
                        }),
                        "ended what was not running: {e:?}"
                    );
                }
                EventKind::Answered => {
                    // Its action is running toward an agent whose action is directed back.
                    answered += 1;
                    let mine = state.get(&e.agent).copied();
                    assert_eq!(
                        mine,
                        Some(Tag {
                            action: e.action,
                            target: e.target
                        }),
                        "answered with what was not running: {e:?}"
                    );
                    let Some(TargetId::Agent(o)) = e.target else {
                        panic!("answered no agent: {e:?}");
                    };
                    assert_eq!(
                        state.get(&o).and_then(|t| t.target),
                        Some(TargetId::Agent(e.agent)),
                        "answered one not talking back: {e:?}"
                    );
                }
            }
        }
        let running: BTreeMap<u64, Tag> = step
            .tags
            .iter()
            .filter(|(_, t)| !t.action.is_none())
            .copied()
            .collect();
        assert_eq!(state, running, "at {t} s");
    }
    assert!(started > 50 && ended > 40, "{started} {ended}");
    assert!(
        answered > 0,
        "no conversation was answered in {started} starts"
    );
}

fn walker(id: u64, x: f64) -> AgentInput {
    AgentInput {
        id,
        pos: Vec2::new(x, 0.5 * id as f64),
        heading: None,
    }
}

#[test]
fn bad_input_is_a_typed_error_and_changes_nothing() {
    let s = scene(60.0, 14);
    let feed = SceneFeed::new(&s);
    let mut clean = Fitter::new(graph(), FitterParams::default()).unwrap();
    let mut hit = Fitter::new(graph(), FitterParams::default()).unwrap();
    let mut input = Vec::new();
    let (f0, f1) = s.frame_range();
    let mut refused = 0;
    for fr in f0..f1 {
        feed.agents_at(fr, &mut input);
        let want = clean.step(fr, &input, &feed.pois).unwrap().tags.to_vec();
        if fr > f0 && !input.is_empty() && fr % 7 == 0 {
            // Each bad call is refused with its own error, and leaves no trace.
            let err = |r: Result<_, Error>| match r {
                Err(Error::Input(e)) => e,
                other => panic!("expected an input error, got {:?}", other.map(|_| ())),
            };
            let last = hit.frame().unwrap();
            assert_eq!(
                err(hit.step(last, &input, &feed.pois).map(|_| ())),
                InputError::FrameNotAfter { last, frame: last }
            );
            assert_eq!(
                err(hit.step(last - 5, &input, &feed.pois).map(|_| ())),
                InputError::FrameNotAfter {
                    last,
                    frame: last - 5
                }
            );
            let mut bad = input.clone();
            bad[0].pos.x = f64::NAN;
            assert_eq!(
                err(hit.step(fr, &bad, &feed.pois).map(|_| ())),
                InputError::NonFiniteAgent(bad[0].id)
            );
            let mut bad = input.clone();
            bad[0].heading = Some(Vec2::new(f64::INFINITY, 0.0));
            assert_eq!(
                err(hit.step(fr, &bad, &feed.pois).map(|_| ())),
                InputError::NonFiniteAgent(bad[0].id)
            );
            let mut bad = input.clone();
            bad.push(input[0]);
            assert_eq!(
                err(hit.step(fr, &bad, &feed.pois).map(|_| ())),
                InputError::DuplicateAgent(input[0].id)
            );
            let mut bad_pois = feed.pois.clone();
            bad_pois.push(feed.pois[0]);
            assert_eq!(
                err(hit.step(fr, &input, &bad_pois).map(|_| ())),
                InputError::DuplicatePoi(feed.pois[0].id)
            );
            bad_pois.pop();
            bad_pois[0].pos.y = f64::NEG_INFINITY;
            assert_eq!(
                err(hit.step(fr, &input, &bad_pois).map(|_| ())),
                InputError::NonFinitePoi(bad_pois[0].id)
            );
            let t = hit.time().unwrap();
            assert_eq!(
                err(hit.step_at(t - 0.5, &input, &feed.pois).map(|_| ())),
                InputError::TimeBackwards {
                    last: t,
                    time: t - 0.5
                }
            );
            assert!(matches!(
                err(hit.step_at(f64::NAN, &input, &feed.pois).map(|_| ())),
                InputError::BadTime(_)
            ));
            assert!(matches!(
                err(hit.advance(-0.01, &input, &feed.pois).map(|_| ())),
                InputError::BadStep(_)
            ));
            // A step that takes the clock past 2^53 frames is the step's fault, and its
            // message is short (1e308 printed 309 digits; issue 38, item 18).
            let huge = err(hit.advance(1e308, &input, &feed.pois).map(|_| ()));
            assert_eq!(huge, InputError::BadStep(1e308));
            let m = huge.to_string();
            assert!(m.contains("1e308") && m.len() < 120, "{m}");
            refused += 11;
        }
        let got = hit.step(fr, &input, &feed.pois).unwrap().tags.to_vec();
        assert_eq!(want, got, "frame {fr}");
    }
    assert_eq!(decided(clean.stats()), decided(hit.stats()));
    assert!(refused > 100);
}

#[test]
fn weights_set_before_an_agent_arrives_apply_from_its_first_step() {
    let s = scene(120.0, 15);
    let g = graph();
    let feed = SceneFeed::new(&s);
    let run = |mute: Option<u64>| {
        let mut f = Fitter::new(g.clone(), FitterParams::default()).unwrap();
        if let Some(id) = mute {
            for a in 1..g.actions().len() as u16 {
                f.set_agent_weight(id, ActionId(a), 0.0).unwrap();
            }
        }
        let mut acted: BTreeMap<u64, u64> = BTreeMap::new();
        let mut input = Vec::new();
        let (f0, f1) = s.frame_range();
        for fr in f0..f1 {
            feed.agents_at(fr, &mut input);
            for (id, t) in f.step(fr, &input, &feed.pois).unwrap().tags {
                if !t.action.is_none() {
                    *acted.entry(*id).or_default() += 1;
                }
            }
        }
        acted
    };
    let free = run(None);
    // The busiest agent that is not there at the first frame.
    let (f0, _) = s.frame_range();
    let late: Vec<u64> = s
        .people
        .iter()
        .filter(|t| t.start_frame > f0 + 100)
        .map(|t| id_of(&t.id))
        .collect();
    let (&busy, &frames) = free
        .iter()
        .filter(|(id, _)| late.contains(id))
        .max_by_key(|(_, n)| **n)
        .unwrap();
    assert!(frames > 25, "{frames}");
    let muted = run(Some(busy));
    assert_eq!(
        muted.get(&busy),
        None,
        "muted before it arrived, it never acts"
    );
}

#[test]
fn a_host_faster_than_the_graph_runs_frames_only_when_due() {
    let mut f = Fitter::new(graph(), FitterParams::default()).unwrap();
    let fps = f.graph().fps();
    let mut frames = 0;
    let mut x = 0.0;
    for j in 0..=600 {
        x += 0.01;
        frames += f.advance(1.0 / 120.0, &[walker(1, x)], &[]).unwrap().frames;
        if j == 0 {
            assert_eq!(f.frame(), Some(0));
        }
    }
    // 5 s of 120 Hz ticks run 5 s of graph frames (and the frame at 1/120 s).
    assert_eq!(f64::from(frames), 5.0 * fps + 1.0);
    // A long pause catches up on at most MAX_CATCH_UP_S of frames.
    let step = f.advance(60.0, &[walker(1, x)], &[]).unwrap();
    assert_eq!(
        f64::from(step.frames),
        (crowdfit_runtime::MAX_CATCH_UP_S * fps).ceil()
    );
    // An engine's own limit: half a second of frames, then refused settings.
    let p = FitterParams::default().with_max_catch_up(0.5);
    let mut g = Fitter::new(f.shared_graph().clone(), p).unwrap();
    g.advance(0.0, &[walker(1, 0.0)], &[]).unwrap();
    let step = g.advance(60.0, &[walker(1, 1.0)], &[]).unwrap();
    assert_eq!(f64::from(step.frames), (0.5 * fps).ceil());
    for bad in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        let p = FitterParams::default().with_max_catch_up(bad);
        assert!(Fitter::new(f.shared_graph().clone(), p).is_err(), "{bad}");
    }
}

#[test]
fn an_agent_that_joins_between_graph_frames_waits_for_the_next() {
    let mut f = Fitter::new(graph(), FitterParams::default()).unwrap();
    let fps = f.graph().fps();
    f.step_at(0.0, &[walker(1, 0.0)], &[]).unwrap();
    // Half a graph frame later: no frame runs; the newcomer is present, tagged none,
    // and has no configuration yet.
    let step = f
        .step_at(0.5 / fps, &[walker(1, 0.02), walker(2, 1.0)], &[])
        .unwrap();
    assert_eq!(step.frames, 0);
    assert_eq!(step.tags.len(), 2);
    assert_eq!(f.tag(2).map(|t| t.action), Some(ActionId::NONE));
    assert!(f.config_of(2).is_none() && f.config_of(1).is_some());
    // A call that runs 5 frames: both take part in all of them.
    let step = f
        .step_at(5.5 / fps, &[walker(1, 0.2), walker(2, 1.2)], &[])
        .unwrap();
    assert_eq!(step.frames, 5);
    assert!(f.config_of(2).is_some());
    // One that joins in a call of 5 frames takes part only in its last.
    f.step_at(
        10.5 / fps,
        &[walker(1, 0.4), walker(2, 1.4), walker(3, 2.0)],
        &[],
    )
    .unwrap();
    let c3 = f.config_of(3).unwrap();
    let c1 = f.config_of(1).unwrap();
    assert_ne!(c1, c3);
    assert_eq!(f.agents(), 3);
}

#[test]
fn explanations_account_for_every_decision() {
    use crowdfit_runtime::Verdict;
    let s = scene(120.0, 16);
    let g = graph();
    let feed = SceneFeed::new(&s);
    let mut plain = Fitter::new(g.clone(), FitterParams::default()).unwrap();
    let mut told = Fitter::new(g.clone(), FitterParams::default().with_explain(true)).unwrap();
    let mut input = Vec::new();
    let (f0, f1) = s.frame_range();
    let (mut decisions, mut with_evidence) = (0, 0);
    let (mut evaluations, mut changes) = (0, 0);
    let src = &g.sources()[0];
    for fr in f0..f1 {
        feed.agents_at(fr, &mut input);
        let want = plain.step(fr, &input, &feed.pois).unwrap().tags.to_vec();
        let step = told.step(fr, &input, &feed.pois).unwrap();
        assert_eq!(want, step.tags, "explaining changes nothing");
        let explained = step.explanations.to_vec();
        for e in &explained {
            decisions += 1;
            assert_eq!(e.frame, fr);
            let total: f64 = e.candidates.iter().map(|c| c.probability).sum();
            assert!((total - 1.0).abs() < 1e-9, "{e:?}");
            if let Some(due) = e.due {
                // An evaluation on events schedules the next change; it draws nothing.
                assert_eq!(e.chosen, e.from, "{e:?}");
                assert!(due >= fr, "{e:?}");
                evaluations += 1;
            } else {
                // The draw lands in the chosen action's share.
                let mut acc = 0.0;
                let mut drawn = None;
                for c in e.candidates.iter().filter(|c| c.probability > 0.0) {
                    acc += c.probability;
                    if e.draw < acc {
                        drawn = Some(c.action);
                        break;
                    }
                }
                assert_eq!(drawn.unwrap_or(e.chosen), e.chosen, "{e:?}");
                changes += 1;
            }
            let weighted: f64 = e
                .candidates
                .iter()
                .filter(|c| !c.continuation_refused && c.validity != Verdict::Invalid)
                .map(|c| {
                    // The timing model's chance, or the paper's score; `none` scores at
                    // least a tiny floor (docs/runtime.md, step 5).
                    let v = c.chance.unwrap_or(c.score);
                    // (Where `none` is a candidate: a change on events draws only
                    // among the actions it changes to.)
                    if c.action.is_none() && v <= 0.0 && c.probability > 0.0 {
                        1e-6 * c.weight
                    } else {
                        v * c.weight
                    }
                })
                .sum();
            for c in &e.candidates {
                if c.validity == Verdict::Invalid || c.continuation_refused {
                    assert_eq!(c.probability, 0.0, "{c:?}");
                    continue;
                }
                if weighted > 0.0 && !c.action.is_none() {
                    let p = c.chance.unwrap_or(c.score) * c.weight / weighted;
                    assert!((p - c.probability).abs() < 1e-9, "{p} {c:?}");
                }
                let sum: f64 = c.evidence.iter().map(|v| v.contribution).sum();
                assert!(sum <= c.score * (1.0 + 1e-12), "{c:?}");
                if !c.evidence.is_empty() {
                    with_evidence += 1;
                }
                for v in &c.evidence {
                    assert_eq!(v.source, src.name);
                    assert!(src.people.contains(&v.person), "{v:?}");
                    assert!(v.contribution > 0.0 && v.examples >= 1.0);
                }
            }
            assert_eq!(told.explain(e.agent).map(|x| x.frame), Some(fr));
        }
    }
    assert_eq!(decided(plain.stats()), decided(told.stats()));
    assert_eq!(decisions, told.stats().decisions);
    assert!(with_evidence > decisions, "{with_evidence} {decisions}");
    // Both kinds were explained: evaluations that scheduled, and the changes they drew.
    assert!(evaluations > 100 && changes > 20, "{evaluations} {changes}");
}

#[test]
fn walking_is_measured_for_every_action_with_frames() {
    let g = graph();
    let none = g.walking(ActionId::NONE);
    assert!(none.frames > 1000 && (none.speed_ratio - 1.0).abs() < 1e-12);
    assert_eq!((none.stop_chance, none.walk_factor), (0.0, 1.0), "idling");
    println!(
        "| action | frames | mean speed (m/s) | speed ratio | standing | facing | by chance | stop chance | walk factor |"
    );
    for (i, name) in g.actions().names().iter().enumerate() {
        let l = g.walking(ActionId(i as u16));
        println!(
            "| {name} | {} | {:.2} | {:.2} | {:.2} | {:?} | {:?} | {:.2} | {:.2} |",
            l.frames,
            l.mean_speed_mps,
            l.speed_ratio,
            l.stop_share,
            l.facing,
            l.facing_by_chance,
            l.stop_chance,
            l.walk_factor
        );
        assert!((0.0..=1.0).contains(&l.stop_share));
        assert!((0.0..=1.0).contains(&l.stop_chance));
        assert!(l.speed_ratio.is_finite() && l.speed_ratio >= 0.0);
        // An instance stands or walks: over instances, the mean is at most the measured
        // ratio (the cap keeps the few walkers of a mostly standing action from rushing).
        let mean = (1.0 - l.stop_chance) * l.walk_factor;
        assert!(mean <= l.speed_ratio.max(1.0) + 1e-9, "{name}: {l:?}");
        for c in [l.facing, l.facing_by_chance].into_iter().flatten() {
            assert!((-1.0..=1.0).contains(&c), "{name}: {c}");
        }
        assert_eq!(
            l.facing.is_some(),
            g.maps().constrained(i as u16) && l.frames > 0
        );
    }
    // An id past the graph's actions walks as idling does.
    assert_eq!(
        g.walking(ActionId(g.actions().len() as u16)).walk_factor,
        1.0
    );
    // Per agent: the one speed factor, 1 while idling; none for an agent not present.
    let mut f = Fitter::new(g.clone(), FitterParams::default()).unwrap();
    f.step(0, &[walker(1, 0.0)], &[]).unwrap();
    assert_eq!(f.speed_factor(1), Some(1.0));
    assert_eq!(f.speed_factor(2), None);
}

#[test]
fn graphs_are_shared_and_fitters_move_between_threads() {
    fn send_sync<T: Send + Sync>() {}
    fn send<T: Send>() {}
    send_sync::<crowdfit_runtime::Graph>();
    send::<Fitter>();
    let g = graph();
    let handles: Vec<_> = (0..2)
        .map(|k| {
            let g = g.clone();
            std::thread::spawn(move || {
                let mut f = Fitter::new(g, FitterParams::default()).unwrap();
                for fr in 0..100 {
                    f.step(fr, &[walker(k, 0.05 * fr as f64)], &[]).unwrap();
                }
                f.stats().decisions
            })
        })
        .collect();
    for h in handles {
        assert!(h.join().unwrap() > 0);
    }
}

#[test]
fn weights_reach_an_agent_that_joined_between_graph_frames() {
    let g = graph();
    let run = |mute: bool| {
        let mut f = Fitter::new(g.clone(), FitterParams::default().with_seed(5)).unwrap();
        let fps = f.graph().fps();
        let pair = |t: f64| {
            [
                walker(1, 1.3 * t),
                AgentInput {
                    id: 2,
                    pos: Vec2::new(1.3 * t, 1.25),
                    heading: None,
                },
            ]
        };
        f.step_at(0.0, &pair(0.0)[..1], &[]).unwrap();
        // Agent 2 arrives half a graph frame later: no frame runs, it waits.
        assert_eq!(
            f.step_at(0.5 / fps, &pair(0.5 / fps), &[]).unwrap().frames,
            0
        );
        if mute {
            for a in 1..g.actions().len() as u16 {
                f.set_agent_weight(2, ActionId(a), 0.0).unwrap();
            }
        }
        let mut acted = 0;
        for k in 1..(120.0 * fps) as i64 {
            let t = k as f64 / fps;
            let step = f.step_at(t, &pair(t), &[]).unwrap();
            acted += step
                .tags
                .iter()
                .filter(|(id, tg)| *id == 2 && !tg.action.is_none())
                .count();
        }
        acted
    };
    assert!(run(false) > 0, "the pair acts when free");
    assert_eq!(
        run(true),
        0,
        "weights set while it waited for its first frame hold"
    );
}
