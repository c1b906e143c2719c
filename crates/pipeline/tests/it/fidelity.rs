//! Fidelity on a held-out scene: the longest action keeps its length.

use std::sync::Arc;

use crowdfit_pipeline::Quiet;
use crowdfit_pipeline::eval::{Measured, actions, summary};
use crowdfit_pipeline::fit::fit_scene;
use crowdfit_pipeline::params::PreprocessOptions;
use crowdfit_pipeline::runtime::{FitterParams, Graph};
use crowdfit_pipeline::sim::storefront::{StorefrontParams, generate};
use crowdfit_pipeline::stages::preprocess;
use crowdfit_pipeline::traj::write_csv;

/// Trained on a 20-minute store-front scene and fitted to another seed's, the action
/// with the longest true mean (the phone, about 8 s) comes out within 20% of it.
#[test]
fn the_longest_action_keeps_its_length_on_a_held_out_scene() {
    let dir = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("fidelity-longest");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let p = StorefrontParams {
        seconds: 1200.0,
        ..StorefrontParams::default()
    };
    let train = generate(&p, 1);
    let test = generate(&p, 2);
    write_csv(&dir.join("train.csv"), &train.scene, Some(&train.targets)).unwrap();
    let pre = preprocess(
        &[dir.join("train.csv")],
        &PreprocessOptions::default(),
        &dir.join("g"),
        false,
        &Quiet,
    )
    .unwrap();
    let graph = Arc::new(Graph::load(&pre.graph).unwrap());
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
