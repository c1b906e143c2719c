//! Runtime behaviour on graphs trained from the built-in store-front scene.

use std::sync::{Arc, OnceLock};

use crowdfit_cluster::{ClusterParams, cluster_examples};
use crowdfit_extract::{ExtractParams, extract};
use crowdfit_maps::{MapParams, Validity, build_maps};
use crowdfit_runtime::build::SceneFeed;
use crowdfit_runtime::build::{FitterParts, GraphParts};
use crowdfit_runtime::build::{GraphParams, build_graph};
use crowdfit_runtime::{ActionId, AgentInput, Fitter, FitterParams, Graph};
use crowdfit_sim::rules::{RulesParams, generate as rules};
use crowdfit_sim::storefront::{StorefrontParams, generate};
use crowdfit_traj::Scene;

mod api;
mod compat;
mod detail;
mod groups;
mod host;
mod migration;

pub(crate) fn graph() -> Arc<Graph> {
    static G: OnceLock<Arc<Graph>> = OnceLock::new();
    G.get_or_init(|| {
        let g = generate(
            &StorefrontParams {
                seconds: 240.0,
                ..StorefrontParams::default()
            },
            1,
        );
        let ex = extract(&[&g.scene], &ExtractParams::default()).unwrap();
        let maps = build_maps(&ex, &MapParams::default()).unwrap();
        let c = cluster_examples(&ex, &maps, &ClusterParams::defaults(ex.params.samples()));
        Arc::new(build_graph(&ex, maps, c, GraphParams::default()).unwrap())
    })
    .clone()
}

/// Runs a fitter over a scene; calls `check` after every frame.
fn fit(
    scene: &Scene,
    params: FitterParams,
    setup: impl Fn(&mut Fitter),
    mut check: impl FnMut(&Fitter, i64, &[(u64, crowdfit_runtime::Tag)]),
) -> (u64, u64) {
    let mut f = Fitter::new(graph(), params).unwrap();
    setup(&mut f);
    let feed = SceneFeed::new(scene);
    let pois = feed.pois.clone();
    let mut input = Vec::new();
    let (f0, f1) = scene.frame_range();
    let mut instances = 0;
    let mut frames = 0;
    let mut last: std::collections::HashMap<u64, ActionId> = Default::default();
    for fr in f0..f1 {
        feed.agents_at(fr, &mut input);
        let tags = f.step(fr, &input, &pois).unwrap().tags.to_vec();
        for (id, t) in &tags {
            if !t.action.is_none() {
                frames += 1;
                if last.get(id) != Some(&t.action) {
                    instances += 1;
                }
            }
            last.insert(*id, t.action);
        }
        check(&f, fr, &tags);
    }
    (instances, frames)
}

#[test]
fn no_fitted_directed_tag_ever_fails_its_validity_test() {
    let g = graph();
    let constrained: Vec<u16> = (0..g.actions().len() as u16)
        .filter(|&a| g.maps().constrained(a))
        .collect();
    assert!(
        constrained
            .iter()
            .any(|&a| g.actions().name(a).starts_with("talk")),
        "talk must be constrained"
    );
    let mut checked = 0;
    for seed in 0..4u64 {
        // Random crowds, random weights favouring the constrained actions.
        let crowd = rules(
            &RulesParams {
                seconds: 40.0,
                agents: 8 + 4 * seed as usize,
                ..RulesParams::default()
            },
            seed,
        );
        let weights: Vec<(String, f64)> = constrained
            .iter()
            .map(|&a| {
                (
                    g.actions().name(a).to_owned(),
                    1.0 + 20.0 * ((seed + a as u64) % 3) as f64,
                )
            })
            .collect();
        fit(
            &crowd,
            FitterParams::default()
                .with_seed(seed)
                .with_none_weight(0.1 * seed as f64),
            |f| {
                for (a, w) in &weights {
                    let id = f.graph().action_id(a).unwrap();
                    f.set_action_weight(id, *w).unwrap();
                }
            },
            |f, fr, tags| {
                for (id, t) in tags {
                    if constrained.contains(&t.action.0) {
                        let q = f.config_of(*id).unwrap();
                        // An action under way holds while its stimulus is inside the
                        // grown (keeping) circles.
                        assert!(
                            g.maps().keeping(t.action.0, &q) != Validity::Invalid,
                            "frame {fr}: agent {id} does {} to thin air",
                            g.actions().name(t.action.0)
                        );
                        assert!(t.target.is_some(), "a directed action names its target");
                        checked += 1;
                    }
                }
            },
        );
    }
    println!("checked {checked} directed tags");
    assert!(
        checked > 100,
        "the weights must make directed actions happen: {checked}"
    );
}

#[test]
fn raising_none_weight_lowers_the_number_of_actions() {
    let scene = &generate(
        &StorefrontParams {
            seconds: 120.0,
            ..StorefrontParams::default()
        },
        5,
    )
    .scene;
    let runs: Vec<(u64, u64)> = [0.0, 1.0, 10.0, 40.0, 100.0]
        .iter()
        .map(|&w| {
            fit(
                scene,
                FitterParams::default().with_none_weight(w),
                |_| {},
                |_, _, _| {},
            )
        })
        .collect();
    println!("(instances, action frames) by W_none 0/1/10/40/100: {runs:?}");
    // Action frames fall at every step of the sweep.
    assert!(runs.windows(2).all(|c| c[1].1 < c[0].1), "{runs:?}");
    // Instances fall from W_none = 1 on; at W_none = 0 actions chain into each other, so
    // instances may merge, but not by more than a tenth.
    assert!(runs[1..].windows(2).all(|c| c[1].0 <= c[0].0), "{runs:?}");
    assert!(runs[0].0 as f64 >= 0.9 * runs[1].0 as f64, "{runs:?}");
    assert!(runs[1].0 > 3 * runs[4].0, "{runs:?}");
}

#[test]
fn results_do_not_depend_on_input_order() {
    let scene = &generate(
        &StorefrontParams {
            seconds: 60.0,
            ..StorefrontParams::default()
        },
        6,
    )
    .scene;
    let mut a = Fitter::new(graph(), FitterParams::default()).unwrap();
    let mut b = Fitter::new(graph(), FitterParams::default()).unwrap();
    let feed = SceneFeed::new(scene);
    let pois = feed.pois.clone();
    let mut input = Vec::new();
    let mut rev_pois = pois.clone();
    rev_pois.reverse();
    let (f0, f1) = scene.frame_range();
    let mut acted = 0;
    for fr in f0..f1 {
        feed.agents_at(fr, &mut input);
        let mut shuffled = input.clone();
        shuffled.reverse();
        shuffled.rotate_left(input.len() / 3);
        let ta = a.step(fr, &input, &pois).unwrap().tags.to_vec();
        let tb = b.step(fr, &shuffled, &rev_pois).unwrap().tags.to_vec();
        assert_eq!(ta, tb, "frame {fr}");
        acted += ta.iter().filter(|(_, t)| !t.action.is_none()).count();
    }
    assert!(acted > 100);
}

#[test]
fn weights_and_errors() {
    let mut f = Fitter::new(graph(), FitterParams::default()).unwrap();
    assert!(
        f.graph()
            .action_id("dance")
            .unwrap_err()
            .to_string()
            .contains("unknown action `dance`")
    );
    let past = ActionId(f.graph().actions().len() as u16);
    assert!(
        f.set_action_weight(past, 1.0)
            .unwrap_err()
            .to_string()
            .contains(&format!("unknown action `#{}`", past.0))
    );
    let phone = f.graph().action_id("phone").unwrap();
    assert!(f.set_none_weight(f64::NAN).is_err());
    f.step(
        0,
        &[AgentInput {
            id: 42,
            pos: crowdfit_traj::Vec2::ZERO,
            heading: None,
        }],
        &[],
    )
    .unwrap();
    assert!(f.set_agent_weight(42, phone, 2.0).is_ok());
    assert_eq!(f.agents(), 1);
    f.step(1, &[], &[]).unwrap();
    assert_eq!(f.agents(), 0, "an agent missing from the input has left");
    // Zero weight for an action: it never appears.
    let scene = &generate(
        &StorefrontParams {
            seconds: 60.0,
            ..StorefrontParams::default()
        },
        8,
    )
    .scene;
    let g = graph();
    let talk = g.actions().id("talk_left").unwrap();
    fit(
        scene,
        FitterParams::default(),
        |f| f.set_action_weight(ActionId(talk), 0.0).unwrap(),
        |_, _, tags| {
            assert!(tags.iter().all(|(_, t)| t.action != ActionId(talk)));
        },
    );
}

#[test]
fn calibration_probabilities_are_a_decision_s_own() {
    use crowdfit_runtime::build::Calibration;
    let g = graph();
    let held_out = generate(
        &StorefrontParams {
            seconds: 60.0,
            ..StorefrontParams::default()
        },
        5,
    );
    let ex = extract(&[&held_out.scene], g.extract_params()).unwrap();
    let mut cal = Calibration::new(&g, FitterParams::default());
    let mut zero_none = Calibration::new(&g, FitterParams::default().with_none_weight(0.0));
    let (mut scored, mut invalid_seen) = (0, 0);
    for e in ex.examples.iter().step_by(7) {
        let Some(from) = g.actions().id(ex.actions.name(e.from)) else {
            continue;
        };
        let probs = cal.probabilities(ActionId(from), &e.config);
        // `none` never scores zero, so a decision always has probabilities.
        assert!(!probs.is_empty());
        let sum: f64 = probs.iter().map(|p| p.1).sum();
        assert!((sum - 1.0).abs() < 1e-9, "probabilities sum to {sum}");
        for &(ActionId(k), p) in &probs {
            assert!(p >= 0.0);
            // The action under way is judged by its keeping test, the others by the
            // start test.
            let ok = if k == from {
                g.maps().keeping(k, &e.config) != Validity::Invalid
            } else {
                g.maps().valid(k, &e.config)
            };
            if k != 0 && !ok {
                panic!("{} is invalid here but has p = {p}", g.actions().name(k));
            }
        }
        invalid_seen += (0..g.actions().len() as u16)
            .filter(|&k| k != 0 && !g.maps().valid(k, &e.config))
            .count();
        // W_none = 0 takes `none` out unless nothing else is possible.
        let z = zero_none.probabilities(ActionId(from), &e.config);
        if z.iter().any(|&(k, p)| !k.is_none() && p > 0.0) {
            assert!(z.iter().all(|&(k, p)| !k.is_none() || p == 0.0));
        }
        scored += 1;
    }
    assert!(scored > 100 && invalid_seen > 0, "{scored} {invalid_seen}");
}

/// Weights set for ids that never join were kept for ever (+9.9 MB an hour at 20 a
/// second): they are bounded, and can be dropped.
#[test]
fn weights_waiting_for_agents_are_bounded_and_can_be_cleared() {
    use crowdfit_runtime::MAX_PENDING_AGENTS;
    let mut f = Fitter::new(graph(), FitterParams::default()).unwrap();
    let phone = f.graph().action_id("phone").unwrap();
    for id in 0..MAX_PENDING_AGENTS as u64 {
        f.set_agent_weight(id, phone, 2.0).unwrap();
    }
    // Again for one already waiting is fine; one more agent is not.
    f.set_agent_weight(7, phone, 3.0).unwrap();
    let e = f.set_agent_weight(u64::MAX, phone, 2.0).unwrap_err();
    assert!(e.to_string().contains("clear"), "{e}");
    assert_eq!(f.clear_pending_weights(), MAX_PENDING_AGENTS);
    f.set_agent_weight(u64::MAX, phone, 2.0).unwrap();
    assert_eq!(f.clear_pending_weights(), 1);
}
