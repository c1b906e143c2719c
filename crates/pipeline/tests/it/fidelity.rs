//! Fidelity on a held-out scene: the longest action keeps its length, and the share of
//! frames doing nothing per stimulus context holds.

use std::sync::Arc;

use crowdfit_pipeline::Quiet;
use crowdfit_pipeline::eval::{Measured, actions, summary};
use crowdfit_pipeline::fit::fit_scene;
use crowdfit_pipeline::runtime::{FitterParams, Graph};
use crowdfit_pipeline::sim::storefront::{StorefrontParams, generate};
use crowdfit_pipeline::traj::write_csv;
use crowdfit_pipeline::travel::travel;

/// The default graph of `scene` (written with its targets under `dir`).
fn default_graph(
    dir: &std::path::Path,
    scene: &crowdfit_pipeline::traj::Scene,
    targets: &crowdfit_pipeline::fit::Targets,
) -> Arc<Graph> {
    crate::graph_of(dir, |p| write_csv(p, scene, Some(targets)).unwrap())
}

/// Trained on a 20-minute store-front scene and fitted to another seed's, the action
/// with the longest true mean (the phone, about 8 s) comes out within 20% of it.
#[test]
fn the_longest_action_keeps_its_length_on_a_held_out_scene() {
    let dir = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("fidelity-longest");
    let p = StorefrontParams {
        seconds: 1200.0,
        ..StorefrontParams::default()
    };
    let train = generate(&p, 1);
    let test = generate(&p, 2);
    let graph = default_graph(&dir, &train.scene, &train.targets);
    let (fitted, targets) =
        fit_scene(graph, &test.scene, FitterParams::default(), &[], &Quiet).unwrap();
    let truth = Measured::of("truth", &test.scene, Some(&test.targets));
    let fit = Measured::of("fit", &fitted, Some(&targets));
    let names = actions(&[&truth, &fit]);
    let longest = names
        .iter()
        .filter(|n| truth.instances(n) >= 20)
        .max_by(|a, b| truth.mean_len(a).total_cmp(&truth.mean_len(b)))
        .unwrap();
    let s = summary(&truth, &fit, &names);
    let err = s.length_error(longest).unwrap();
    assert!(
        err <= 0.20,
        "{longest}: fitted mean {:.0} frames against {:.0} true ({err:.3})",
        fit.mean_len(longest),
        truth.mean_len(longest)
    );
    // And the fit as a whole stays near the truth (no thin air, instances near 1x).
    assert!(s.thin_air_rate <= 0.01, "{s:?}");
    assert!((0.8..=1.25).contains(&s.instance_ratio), "{s:?}");
}

/// *When* on a held-out scene: trained on a 10-minute plaza scene (the second scene
/// family, whose behaviour model is not the store-front's) and fitted to another seed's,
/// the share of frames doing nothing in each stimulus context is within 5 points of the
/// truth's (mean over 3 fitter seeds), and the context TV is below the prior baseline's,
/// which knows the training's own rates and lengths but not the stimuli.
#[test]
fn the_none_share_per_context_holds_on_a_held_out_scene() {
    use crowdfit_pipeline::context::CONTEXTS;
    use crowdfit_pipeline::runtime::Method;
    use crowdfit_pipeline::sim::plaza::{PlazaParams, generate as plaza};
    let dir = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("fidelity-context");
    let p = PlazaParams {
        seconds: 600.0,
        ..PlazaParams::default()
    };
    let train = plaza(&p, 1);
    let test = plaza(&p, 2);
    let graph = default_graph(&dir, &train.scene, &train.targets);
    let truth = Measured::of("truth", &test.scene, Some(&test.targets));
    let runs: Vec<(Method, u64)> = vec![
        (Method::Graph, 1),
        (Method::Graph, 2),
        (Method::Graph, 3),
        (Method::Prior, 1),
    ];
    let fits: Vec<Measured> = std::thread::scope(|sc| {
        let jobs: Vec<_> = runs
            .iter()
            .map(|&(m, seed)| {
                let (graph, test) = (graph.clone(), &test);
                sc.spawn(move || {
                    let params = FitterParams::default().with_seed(seed).with_method(m);
                    let (s, t) = fit_scene(graph, &test.scene, params, &[], &Quiet).unwrap();
                    Measured::of("fit", &s, Some(&t))
                })
            })
            .collect();
        jobs.into_iter().map(|j| j.join().unwrap()).collect()
    });
    let sums: Vec<_> = fits
        .iter()
        .map(|f| summary(&truth, f, &actions(&[&truth, f])))
        .collect();
    for (c, name) in CONTEXTS.iter().enumerate() {
        let t = &sums[0].context.rows[c];
        if t.frames < 5000 {
            continue;
        }
        let mean = sums[..3]
            .iter()
            .map(|s| s.context.rows[c].none_fitted)
            .sum::<f64>()
            / 3.0;
        assert!(
            (mean - t.none_truth).abs() <= 0.05,
            "{name}: none {:.1}% fitted against {:.1}% true",
            100.0 * mean,
            100.0 * t.none_truth
        );
    }
    let graph_tv = sums[..3].iter().map(|s| s.context.tv).sum::<f64>() / 3.0;
    assert!(
        graph_tv < sums[3].context.tv,
        "context TV {graph_tv:.3} against the prior's {:.3}",
        sums[3].context.tv
    );
}

/// The validity regions hold the true tags they were learned from (the keeping radius is
/// a 99% quantile), and a crowd whose people stand 60 m apart passes none of its talk: the
/// travel check of the matrix counts what the tests let through.
#[test]
fn validity_regions_hold_their_training_and_refuse_a_scattered_crowd() {
    let dir = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("fidelity-travel");
    let made = generate(
        &StorefrontParams {
            seconds: 300.0,
            ..StorefrontParams::default()
        },
        1,
    );
    let g = default_graph(&dir, &made.scene, &made.targets);
    let mut far = made.scene.clone();
    for (i, t) in far.people.iter_mut().enumerate() {
        for p in &mut t.positions {
            *p += crowdfit_pipeline::traj::Vec2::new(60.0 * i as f64, 0.0);
        }
    }
    let rows = travel(&g, &made.scene, &far).unwrap();
    let talk: Vec<_> = rows
        .iter()
        .filter(|t| t.action.starts_with("talk"))
        .collect();
    assert!(!talk.is_empty(), "talk is constrained: {rows:?}");
    for t in talk {
        assert!(t.train.starts > 0 && t.train.frames > 0, "{t:?}");
        assert!(t.train.keep_share() >= 0.95, "{t:?}");
        assert!(t.train.start_share() >= 0.8, "{t:?}");
        assert_eq!(t.test.frames, t.train.frames, "{t:?}");
        assert_eq!((t.test.keep_ok, t.test.start_ok), (0, 0), "{t:?}");
    }
}
