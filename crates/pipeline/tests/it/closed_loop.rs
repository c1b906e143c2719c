//! The closed loop (`crowdfit simulate orca --behaviour`): ORCA walkers whose preferred
//! speed follows their current action's learned gait walk slower on a slow action, by its
//! factor, stand on an action that stops people as often as it adds standing, and the
//! loop is deterministic.

use std::fmt::Write as _;
use std::sync::Arc;

use crowdfit_pipeline::runtime::{Graph, STANDING_MPS};
use crowdfit_pipeline::sim::orca::OrcaParams;
use crowdfit_pipeline::simulate::orca_closed_loop;

/// An annotated corridor where phoning halves the walking speed and waiting stops half
/// of those who do it: a walker enters every 2 s at 1.1–1.4 m/s and now and then takes a
/// 3–8 s call or waits 3–8 s, standing for all of it or walking on (a small LCG keeps it
/// plain).
fn training_csv() -> String {
    let mut s = String::from("frame,id,kind,x,y,action\n");
    let mut r: u64 = 12345;
    let mut u = || {
        r = r
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (r >> 11) as f64 / (1u64 << 53) as f64
    };
    let fps = 25.0;
    for (k, start) in (0..7500).step_by(50).enumerate() {
        let v = 1.1 + 0.3 * u();
        let (mut x, y) = (0.0, 1.0 + 3.0 * u());
        // (frames left, action, speed factor while doing it)
        let mut on = (0, "", 1.0);
        let mut f = start;
        while x < 30.0 && f < 7500 {
            if on.0 == 0 && u() < 1.0 / (8.0 * fps) {
                let len = (fps * (3.0 + 5.0 * u())) as i32;
                on = if u() < 0.5 {
                    (len, "phone", 0.5)
                } else {
                    (len, "wait", if u() < 0.5 { 0.0 } else { 1.0 })
                };
            }
            let (action, factor) = if on.0 > 0 { (on.1, on.2) } else { ("", 1.0) };
            writeln!(s, "{f},w{k},person,{x:.4},{y:.4},{action}").unwrap();
            x += factor * v / fps;
            on.0 = (on.0 - 1).max(0);
            f += 1;
        }
    }
    s
}

fn phone_graph() -> Arc<Graph> {
    let dir = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("closed-loop");
    crate::graph_of(&dir, |p| std::fs::write(p, training_csv()).unwrap())
}

#[test]
fn walkers_slow_down_and_stand_as_their_actions_did_and_the_loop_is_deterministic() {
    let g = phone_graph();
    let phone = g.action_id("phone").unwrap();
    let factor = g.locomotion(phone).speed_factor;
    assert!(
        factor < 0.7,
        "the training halves the speed: factor {factor}"
    );
    let p = OrcaParams {
        seconds: 180.0,
        agents: 30,
        ..OrcaParams::default()
    };
    // Per action: (speed sum, frames, frames standing), over each next frame, pooled
    // over four seeds; each seed's figures are printed.
    type Acc = std::collections::BTreeMap<String, (f64, u64, u64)>;
    let mean = |a: (f64, u64, u64)| a.0 / a.1 as f64;
    let tally = |scene: &crowdfit_pipeline::traj::Scene, by: &mut Acc| {
        for t in &scene.people {
            for k in 0..t.positions.len() - 1 {
                let v = (t.positions[k + 1] - t.positions[k]).length() * scene.fps;
                let acc = by
                    .entry(scene.actions.name(t.tags[k]).to_owned())
                    .or_default();
                acc.0 += v;
                acc.1 += 1;
                acc.2 += u64::from(v < STANDING_MPS);
            }
        }
    };
    let (wl, wg) = (
        g.locomotion(g.action_id("wait").unwrap()),
        g.gait(g.action_id("wait").unwrap()),
    );
    eprintln!(
        "learned: phone x{factor:.3}; wait x{:.3}, standing {:.3}, stop chance {:.3}",
        wl.speed_factor, wl.stop_share, wg.stop_chance
    );
    let mut by = Acc::new();
    let mut first = None;
    for seed in 3..=6 {
        let (scene, targets) = orca_closed_loop(&p, seed, Arc::clone(&g)).unwrap();
        assert_eq!(targets.len(), scene.people.len());
        let mut one = Acc::new();
        tally(&scene, &mut one);
        let (ph, no, wa) = (one["phone"], one["none"], one["wait"]);
        eprintln!(
            "seed {seed}: phone walks at {:.3} of idle; wait stands {:.3} of its frames, \
             walks at {:.3} of idle",
            mean(ph) / mean(no),
            wa.2 as f64 / wa.1 as f64,
            mean(wa) / mean(no)
        );
        tally(&scene, &mut by);
        first.get_or_insert((scene, targets));
    }
    let (scene, targets) = first.unwrap();
    let stats = format!("{by:?}");
    let (slow, rest, wait) = (by["phone"], by["none"], by["wait"]);
    assert!(slow.1 > 8000 && rest.1 > 8000 && wait.1 > 8000, "{stats}");
    let ratio = mean(slow) / mean(rest);
    assert!(ratio < 0.9, "measurably slower: {ratio}");
    assert!(
        (ratio / factor - 1.0).abs() <= 0.2,
        "speed ratio {ratio} against the factor {factor}"
    );
    // Waiting: half its instances stand, the rest walk on at full speed.
    let w = g.action_id("wait").unwrap();
    let gait = g.gait(w);
    assert!(
        (0.3..0.7).contains(&gait.stop_chance),
        "half the training's waits stand: {gait:?}"
    );
    let standing = wait.2 as f64 / wait.1 as f64;
    let idle_standing = rest.2 as f64 / rest.1 as f64;
    assert!(idle_standing < 0.05, "idle walkers walk: {idle_standing}");
    assert!(
        (standing - gait.stop_chance).abs() <= 0.15,
        "{standing} of the waiting frames stand, against a chance of {}",
        gait.stop_chance
    );
    let ratio = mean(wait) / mean(rest);
    let factor = g.locomotion(w).speed_factor;
    assert!(
        (ratio / factor - 1.0).abs() <= 0.2,
        "waiting: speed ratio {ratio} against the factor {factor}"
    );
    // The same inputs, the same crowd, at one thread and at two.
    for threads in [1, 2] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        let again = pool.install(|| orca_closed_loop(&p, 3, Arc::clone(&g)).unwrap());
        assert!(
            again == (scene.clone(), targets.clone()),
            "{threads} threads"
        );
    }
}
