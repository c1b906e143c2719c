//! Whom (`docs/runtime.md`, "Groups and companions"): on a graph whose training knew
//! groups, talk goes to companions — the host's groups, or those the detector infers
//! from how people walk — and without companions nobody talks.

use std::collections::HashMap;

use crowdfit_runtime::build::SceneFeed;
use crowdfit_runtime::{Fitter, FitterParams, TargetId};
use crowdfit_sim::storefront::{StorefrontParams, generate};

use super::graph;

/// (talk frames, those toward a member of the talker's own group) of a store-front crowd,
/// its groups given to the fitter or not, companions inferred or not.
fn talk(groups_given: bool, infer: bool) -> (u64, u64) {
    let scene = generate(
        &StorefrontParams {
            seconds: 300.0,
            arrivals_per_s: 0.5,
            ..StorefrontParams::default()
        },
        5,
    )
    .scene;
    let feed = SceneFeed::new(&scene);
    let id_of: HashMap<&str, u64> = scene
        .people
        .iter()
        .zip(&feed.ids)
        .map(|(t, &id)| (t.id.as_str(), id))
        .collect();
    let mut group_of: HashMap<u64, u64> = HashMap::new();
    for (g, members) in scene.groups.iter().enumerate() {
        for m in members {
            group_of.insert(id_of[m.as_str()], g as u64);
        }
    }
    let mut params = FitterParams::default().with_seed(3);
    if !infer {
        params = params.with_infer_companions(None);
    }
    let mut f = Fitter::new(graph(), params).unwrap();
    if groups_given {
        for (&id, &g) in &group_of {
            f.set_group(id, Some(g));
        }
    }
    let talk: Vec<bool> = (0..graph().actions().len() as u16)
        .map(|a| {
            graph()
                .action_name(crowdfit_runtime::ActionId(a))
                .starts_with("talk")
        })
        .collect();
    let (mut frames, mut own) = (0, 0);
    let mut input = Vec::new();
    let (f0, f1) = scene.frame_range();
    for fr in f0..f1 {
        feed.agents_at(fr, &mut input);
        for (id, t) in f.step(fr, &input, &feed.pois).unwrap().tags {
            if !talk[t.action.0 as usize] {
                continue;
            }
            frames += 1;
            if let Some(TargetId::Agent(o)) = t.target
                && group_of.contains_key(id)
                && group_of.get(id) == group_of.get(&o)
            {
                own += 1;
            }
        }
    }
    (frames, own)
}

#[test]
fn talk_goes_to_companions_given_or_inferred_and_nobody_talks_without_them() {
    assert!(graph().companions(), "the store-front scene has parties");
    let (given, given_own) = talk(true, false);
    let (inferred, inferred_own) = talk(false, true);
    let (none, _) = talk(false, false);
    eprintln!(
        "talk frames toward the own group: given {given_own}/{given}, inferred {inferred_own}/{inferred}"
    );
    assert!(given > 1000, "{given} talk frames with the groups given");
    assert!(
        given_own as f64 >= 0.95 * given as f64,
        "{given_own} of {given}"
    );
    assert!(
        inferred > 1000,
        "{inferred} talk frames with companions inferred"
    );
    assert!(
        inferred_own as f64 >= 0.85 * inferred as f64,
        "{inferred_own} of {inferred}"
    );
    assert_eq!(none, 0, "talk without companions");
}
