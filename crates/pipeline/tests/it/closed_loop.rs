//! The closed loop (`crowdfit simulate orca --behaviour`): ORCA walkers whose preferred
//! speed follows their current action's learned gait walk slower on a slow action, by its
//! factor, stand on an action that stops people as often as it adds standing, and the
//! loop is deterministic.

use std::sync::Arc;

use crowdfit_pipeline::runtime::Graph;
use crowdfit_pipeline::sim::corridor::{self, CorridorParams};
use crowdfit_pipeline::sim::orca::OrcaParams;
use crowdfit_pipeline::simulate::{Walking, orca_closed_loop, walking_by_action};
use crowdfit_pipeline::traj::write_csv;

/// The built-in corridor (`crowdfit simulate corridor`): phoning halves the walking
/// speed, half of the waits stand still for their whole length.
fn phone_graph() -> Arc<Graph> {
    let dir = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("closed-loop");
    crate::graph_of(&dir, |p| {
        let scene = corridor::generate(&CorridorParams::default(), 3);
        write_csv(p, &scene, None).unwrap();
    })
}

#[test]
fn walkers_slow_down_and_stand_as_their_actions_did_and_the_loop_is_deterministic() {
    let g = phone_graph();
    let phone = g.action_id("phone").unwrap();
    let factor = g.walking(phone).speed_ratio;
    assert!(
        factor < 0.7,
        "the training halves the speed: factor {factor}"
    );
    let p = OrcaParams {
        seconds: 180.0,
        agents: 30,
        ..OrcaParams::default()
    };
    // Per action, over each next frame, pooled over four seeds; each seed's figures
    // are printed.
    let mean = |a: &Walking| a.mean_mps();
    let wl = g.walking(g.action_id("wait").unwrap());
    eprintln!(
        "learned: phone x{factor:.3}; wait x{:.3}, standing {:.3}, stop chance {:.3}",
        wl.speed_ratio, wl.stop_share, wl.stop_chance
    );
    let mut by = std::collections::BTreeMap::<String, Walking>::new();
    let mut first = None;
    for seed in 3..=6 {
        let (scene, targets) = orca_closed_loop(&p, seed, Arc::clone(&g)).unwrap();
        assert_eq!(targets.len(), scene.people.len());
        let one = walking_by_action(&scene);
        let (ph, no, wa) = (&one["phone"], &one["none"], &one["wait"]);
        eprintln!(
            "seed {seed}: phone walks at {:.3} of idle; wait stands {:.3} of its frames, \
             walks at {:.3} of idle",
            mean(ph) / mean(no),
            wa.standing_share(),
            mean(wa) / mean(no)
        );
        for (a, w) in one {
            let acc = by.entry(a).or_default();
            acc.frames += w.frames;
            acc.speed_sum += w.speed_sum;
            acc.standing += w.standing;
        }
        first.get_or_insert((scene, targets));
    }
    let (scene, targets) = first.unwrap();
    let stats = format!("{by:?}");
    let (slow, rest, wait) = (&by["phone"], &by["none"], &by["wait"]);
    assert!(
        slow.frames > 8000 && rest.frames > 8000 && wait.frames > 8000,
        "{stats}"
    );
    let ratio = mean(slow) / mean(rest);
    assert!(ratio < 0.9, "measurably slower: {ratio}");
    assert!(
        (ratio / factor - 1.0).abs() <= 0.2,
        "speed ratio {ratio} against the factor {factor}"
    );
    // Waiting: half its instances stand, the rest walk on at full speed.
    let w = g.action_id("wait").unwrap();
    let gait = g.walking(w);
    assert!(
        (0.3..0.7).contains(&gait.stop_chance),
        "half the training's waits stand: {gait:?}"
    );
    let standing = wait.standing_share();
    let idle_standing = rest.standing_share();
    assert!(idle_standing < 0.05, "idle walkers walk: {idle_standing}");
    assert!(
        (standing - gait.stop_chance).abs() <= 0.15,
        "{standing} of the waiting frames stand, against a chance of {}",
        gait.stop_chance
    );
    let ratio = mean(wait) / mean(rest);
    let factor = g.walking(w).speed_ratio;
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
