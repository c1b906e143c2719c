//! Save and restore (`docs/runtime.md`, "Save and restore"): a run of 1,000 frames gives
//! byte-identical tags and events whether or not its fitter was snapshotted at frame 500
//! and restored, at 1 and at 4 threads; a snapshot restores onto its own graph only.

use std::sync::Arc;

use crowdfit_pipeline::runtime::build::SceneFeed;
use crowdfit_pipeline::runtime::{Error, Fitter, FitterParams, Graph};
use crowdfit_pipeline::sim::storefront::{StorefrontParams, generate};
use crowdfit_pipeline::traj::write_csv;

fn graph(name: &str, seed: u64) -> Arc<Graph> {
    let dir = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(name);
    let g = generate(
        &StorefrontParams {
            seconds: 120.0,
            ..StorefrontParams::default()
        },
        seed,
    );
    crate::graph_of(&dir, |p| write_csv(p, &g.scene, Some(&g.targets)).unwrap())
}

/// Every frame's tags and events of 1,000 frames of a crowd, as text; with `at`, the
/// fitter is snapshotted after that frame and the rest runs on a restored one.
fn run(g: &Arc<Graph>, at: Option<i64>) -> String {
    let crowd = generate(
        &StorefrontParams {
            seconds: 40.0,
            arrivals_per_s: 0.8,
            ..StorefrontParams::default()
        },
        9,
    );
    let feed = SceneFeed::new(&crowd.scene);
    let params = FitterParams::default().with_seed(4);
    let mut f = Fitter::new(Arc::clone(g), params).unwrap();
    f.set_action_weight(g.action_id("phone").unwrap(), 2.0)
        .unwrap();
    f.set_agent_weight(feed.ids[3], g.action_id("talk_left").unwrap(), 0.5)
        .unwrap();
    let mut out = String::new();
    let mut agents = Vec::new();
    for frame in 0..1000 {
        feed.agents_at(frame, &mut agents);
        let step = f.step(frame, &agents, &feed.pois).unwrap();
        out.push_str(&format!("{frame} {:?} {:?}\n", step.tags, step.events));
        if at == Some(frame) {
            let bytes = f.snapshot();
            f = Fitter::restore(Arc::clone(g), &bytes).unwrap();
            assert_eq!(
                f.snapshot(),
                bytes,
                "a restored fitter snapshots to the same bytes"
            );
        }
    }
    out
}

#[test]
fn a_run_snapshotted_and_restored_at_frame_500_gives_the_same_tags_and_events() {
    let g = graph("snapshot", 1);
    let mut runs = Vec::new();
    for threads in [1, 4] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        runs.push(pool.install(|| run(&g, None)));
        runs.push(pool.install(|| run(&g, Some(500))));
    }
    assert!(runs[0].lines().count() == 1000 && runs[0].contains("Started"));
    for (k, r) in runs.iter().enumerate() {
        assert!(
            r == &runs[0],
            "run {k} differs from the run never snapshotted"
        );
    }
}

#[test]
fn a_snapshot_restores_onto_its_own_graph_only_and_bad_bytes_are_refused() {
    let g = graph("snapshot-own", 1);
    let other = graph("snapshot-other", 2);
    let mut f = Fitter::new(Arc::clone(&g), FitterParams::default()).unwrap();
    let crowd = generate(&StorefrontParams::default(), 3);
    let feed = SceneFeed::new(&crowd.scene);
    let mut agents = Vec::new();
    for frame in 0..100 {
        feed.agents_at(frame, &mut agents);
        f.step(frame, &agents, &feed.pois).unwrap();
    }
    let bytes = f.snapshot();
    match Fitter::restore(Arc::clone(&other), &bytes) {
        Err(Error::Snapshot(m)) => assert!(m.contains("another graph"), "{m}"),
        other => panic!("restored onto another graph: {other:?}"),
    }
    // Truncated, or changed inside: the artifact's checks refuse it.
    assert!(Fitter::restore(Arc::clone(&g), &bytes[..bytes.len() / 2]).is_err());
    let mut flipped = bytes.clone();
    let last = flipped.len() - 1;
    flipped[last] ^= 1;
    let e = Fitter::restore(Arc::clone(&g), &flipped)
        .unwrap_err()
        .to_string();
    assert!(e.contains("checksum"), "{e}");
    assert!(Fitter::restore(g, b"not a snapshot").is_err());
}
