//! The closed loop (`crowdfit simulate orca --behaviour`): ORCA walkers whose preferred
//! speed follows their current action's learned speed factor walk slower on that action,
//! by the factor, and the loop is deterministic.

use std::fmt::Write as _;
use std::sync::Arc;

use crowdfit_pipeline::runtime::Graph;
use crowdfit_pipeline::sim::orca::OrcaParams;
use crowdfit_pipeline::simulate::orca_closed_loop;

/// An annotated corridor where phoning halves the walking speed: a walker enters every
/// 2 s at 1.1–1.4 m/s and now and then takes a 3–8 s call (a small LCG keeps it plain).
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
        let mut call = 0;
        let mut f = start;
        while x < 30.0 && f < 7500 {
            if call == 0 && u() < 1.0 / (8.0 * fps) {
                call = (fps * (3.0 + 5.0 * u())) as i32;
            }
            let action = if call > 0 { "phone" } else { "" };
            writeln!(s, "{f},w{k},person,{x:.4},{y:.4},{action}").unwrap();
            x += if call > 0 { 0.5 * v } else { v } / fps;
            call = (call - 1).max(0);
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
fn walkers_on_a_slow_action_walk_slower_by_its_factor_and_the_loop_is_deterministic() {
    let g = phone_graph();
    let phone = g.action_id("phone").unwrap();
    let factor = g.locomotion(phone).speed_factor;
    assert!(
        factor < 0.7,
        "the training halves the speed: factor {factor}"
    );
    let p = OrcaParams {
        seconds: 60.0,
        agents: 30,
        ..OrcaParams::default()
    };
    let (scene, targets) = orca_closed_loop(&p, 3, Arc::clone(&g)).unwrap();
    assert_eq!(targets.len(), scene.people.len());
    // Speed over each next frame, by the action at the frame.
    let (mut slow, mut rest) = ((0.0, 0u64), (0.0, 0u64));
    for t in &scene.people {
        for k in 0..t.positions.len() - 1 {
            let v = (t.positions[k + 1] - t.positions[k]).length() * scene.fps;
            let a = scene.actions.name(t.tags[k]);
            let acc = if a == "phone" { &mut slow } else { &mut rest };
            acc.0 += v;
            acc.1 += 1;
        }
    }
    assert!(slow.1 > 2000 && rest.1 > 2000, "{slow:?} {rest:?}");
    let ratio = (slow.0 / slow.1 as f64) / (rest.0 / rest.1 as f64);
    assert!(ratio < 0.9, "measurably slower: {ratio}");
    assert!(
        (ratio / factor - 1.0).abs() <= 0.2,
        "speed ratio {ratio} against the factor {factor}"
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
