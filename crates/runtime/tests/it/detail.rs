//! Levels of detail (`docs/runtime.md`, "Levels of detail"): an agent that goes off and
//! comes back keeps its action statistics, and an agent off costs no evaluation.

use std::collections::HashMap;

use crowdfit_runtime::build::SceneFeed;
use crowdfit_runtime::{Detail, Fitter, FitterParams, Tag};
use crowdfit_sim::storefront::{StorefrontParams, generate};

use super::graph;

/// Per run: agent-frames and acting agent-frames in the off window and in the two
/// seconds after it, and action starts, of the agents that go off.
#[derive(Debug, Default, Clone, Copy)]
struct Counts {
    window: u64,
    window_acting: u64,
    back: u64,
    back_acting: u64,
    starts: u64,
    frames: u64,
}

/// Where frame `k` of an agent's stay falls: the off window is its seconds 4 to 12.
fn phase(k: i64) -> u8 {
    match k {
        100..300 => 1,
        300..350 => 2,
        _ => 0,
    }
}

/// Fits a store-front crowd; with `off`, every agent with an even id is off from its
/// 4th to its 12th second on screen. With `reset` instead, those agents leave at their
/// 4th second and come back as new agents at their 12th (a host that drops and re-adds
/// them): the strawman a believable return must beat.
fn run(seed: u64, off: bool, reset: bool) -> (Counts, u64) {
    let scene = generate(
        &StorefrontParams {
            seconds: 600.0,
            arrivals_per_s: 0.5,
            ..StorefrontParams::default()
        },
        seed,
    )
    .scene;
    let feed = SceneFeed::new(&scene);
    let mut f = Fitter::new(graph(), FitterParams::default().with_seed(seed)).unwrap();
    let mut first: HashMap<u64, i64> = HashMap::new();
    let mut original: HashMap<u64, u64> = HashMap::new();
    let mut last: HashMap<u64, Tag> = HashMap::new();
    let mut c = Counts::default();
    let mut input = Vec::new();
    let (f0, f1) = scene.frame_range();
    for fr in f0..f1 {
        feed.agents_at(fr, &mut input);
        if reset {
            // Gone for the window, then back under a new id.
            input.retain(|a| a.id % 2 != 0 || phase(fr - *first.entry(a.id).or_insert(fr)) != 1);
            for a in input.iter_mut() {
                if a.id % 2 == 0 && fr - first[&a.id] >= 300 {
                    let new = a.id ^ RENAMED;
                    original.insert(new, a.id);
                    a.id = new;
                }
            }
        }
        for a in &input {
            let k = fr
                - *first
                    .entry(original.get(&a.id).copied().unwrap_or(a.id))
                    .or_insert(fr);
            if off && a.id % 2 == 0 {
                let want = if phase(k) == 1 {
                    Detail::Off
                } else {
                    Detail::Full
                };
                if f.detail(a.id) != Some(want) {
                    f.set_detail(a.id, want).unwrap();
                }
            }
        }
        let tags = f.step(fr, &input, &feed.pois).unwrap().tags.to_vec();
        for (id, t) in tags {
            let id = original.get(&id).copied().unwrap_or(id);
            if id % 2 != 0 {
                continue;
            }
            let k = fr - first[&id];
            let acting = !t.action.is_none();
            c.frames += 1;
            match phase(k) {
                1 => {
                    c.window += 1;
                    c.window_acting += u64::from(acting);
                }
                2 => {
                    c.back += 1;
                    c.back_acting += u64::from(acting);
                }
                _ => {}
            }
            if acting && last.get(&id).is_none_or(|p| p.action != t.action) {
                c.starts += 1;
            }
            last.insert(id, t);
        }
    }
    (c, f.stats().decisions)
}

/// Flipped in the id of an agent that comes back as a new one.
const RENAMED: u64 = 1 << 63;

fn share(a: u64, n: u64) -> f64 {
    a as f64 / n.max(1) as f64
}

#[test]
fn an_agent_that_goes_off_and_comes_back_keeps_its_action_statistics() {
    let (mut full, mut off) = (Counts::default(), Counts::default());
    let (mut d_full, mut d_off) = (0, 0);
    for seed in 1..=4 {
        let (a, da) = run(seed, false, false);
        let (b, db) = run(seed, true, false);
        for (t, x) in [(&mut full, a), (&mut off, b)] {
            t.window += x.window;
            t.window_acting += x.window_acting;
            t.back += x.back;
            t.back_acting += x.back_acting;
            t.starts += x.starts;
            t.frames += x.frames;
        }
        d_full += da;
        d_off += db;
    }
    let rows = [
        (
            "acting while off",
            share(full.window_acting, full.window),
            share(off.window_acting, off.window),
        ),
        (
            "acting in the 2 s after coming back",
            share(full.back_acting, full.back),
            share(off.back_acting, off.back),
        ),
        (
            "starts per agent-minute",
            share(full.starts, full.frames) * 1500.0,
            share(off.starts, off.frames) * 1500.0,
        ),
    ];
    for (what, a, b) in rows {
        println!("{what}: always fitted {a:.3}, off and back {b:.3}");
        assert!(
            (b / a - 1.0).abs() <= 0.25,
            "{what}: {b:.3} against {a:.3} for agents fitted all along"
        );
    }
    // Off costs no evaluation: the crowd with a window off evaluated less.
    println!("evaluations: always fitted {d_full}, off and back {d_off}");
    assert!(d_off < d_full, "{d_off} {d_full}");
    // The test can fail: agents that come back as new ones are far from acting as
    // those fitted all along in the seconds after.
    let mut reset = Counts::default();
    for seed in 1..=4 {
        let (x, _) = run(seed, false, true);
        reset.back += x.back;
        reset.back_acting += x.back_acting;
    }
    let (a, r) = (
        share(full.back_acting, full.back),
        share(reset.back_acting, reset.back),
    );
    println!("acting in the 2 s after coming back as new agents: {r:.3}");
    assert!((r / a - 1.0).abs() > 0.25, "{r:.3} against {a:.3}");
}
