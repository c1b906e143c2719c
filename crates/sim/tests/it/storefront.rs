use crowdfit_sim::storefront::{StorefrontParams, generate, side};
use crowdfit_traj::{HeadingParams, LocalFrame, Scene, write_csv_string};

fn stats_line(s: &Scene) -> String {
    let st = s.action_stats();
    (1..s.actions.len() as u16)
        .map(|a| {
            format!(
                "{} {:.1}% {:.0}f",
                s.actions.name(a),
                100.0 * st.share(a),
                st.mean_len(a)
            )
        })
        .collect::<Vec<_>>()
        .join(", ")
}

#[test]
fn same_seed_same_bytes_other_seed_other_crowd() {
    let p = StorefrontParams {
        seconds: 60.0,
        ..StorefrontParams::default()
    };
    let a = generate(&p, 1);
    let b = generate(&p, 1);
    let c = generate(&p, 2);
    let ta = write_csv_string(&a.scene, Some(&a.targets)).unwrap();
    assert_eq!(ta, write_csv_string(&b.scene, Some(&b.targets)).unwrap());
    assert_ne!(ta, write_csv_string(&c.scene, Some(&c.targets)).unwrap());
}

/// Every tag obeys the behaviour model's own rules on the generated tracks.
#[test]
fn tags_follow_their_rules() {
    let g = generate(&StorefrontParams::default(), 7);
    let s = &g.scene;
    println!("{}", stats_line(s));
    let groups = s.group_index();
    let hp = HeadingParams::default();
    let mut checked = 0;
    for (ti, t) in s.people.iter().enumerate() {
        let heads = hp.track(&t.positions, s.fps);
        for (k, &tag) in t.tags.iter().enumerate() {
            let name = s.actions.name(tag);
            if name == "none" {
                continue;
            }
            checked += 1;
            let frame = LocalFrame::new(t.positions[k], heads[k]);
            let f = t.start_frame + k as i64;
            let target = g.targets[ti][k].as_deref();
            let local_of_person = |id: &str| {
                let o = s.people.iter().find(|o| o.id == id).expect("target exists");
                frame.local_from_world(o.positions[o.index_of(f).expect("target present")])
            };
            let local_of_poi = |id: &str| {
                frame.local_from_world(s.pois.iter().find(|p| p.id == id).expect("poi").pos)
            };
            match name {
                "talk_left" => assert!(
                    side::talk_left(local_of_person(target.unwrap())),
                    "{} f{f}",
                    t.id
                ),
                "talk_right" => assert!(
                    side::talk_right(local_of_person(target.unwrap())),
                    "{} f{f}",
                    t.id
                ),
                "look_left" | "point_left" => {
                    assert!(side::window_left(local_of_poi(target.unwrap())))
                }
                "look_right" | "point_right" => {
                    assert!(side::window_right(local_of_poi(target.unwrap())))
                }
                "phone" | "comb_hair" | "look_at_watch" | "look_down" => {
                    assert!(
                        !groups.contains_key(t.id.as_str()),
                        "solo action {name} by grouped {}",
                        t.id
                    )
                }
                "look_back" => {
                    if let Some(id) = target {
                        assert!(side::behind(local_of_person(id)));
                    }
                }
                other => panic!("unexpected action {other}"),
            }
            if name.starts_with("talk") {
                let mate = target.unwrap();
                assert_eq!(
                    groups.get(t.id.as_str()),
                    groups.get(mate),
                    "talks to a party member"
                );
            }
        }
    }
    assert!(checked > 5000, "only {checked} tagged frames");
}

#[test]
fn scene_shape_matches_the_brief() {
    let g = generate(&StorefrontParams::default(), 3);
    let s = &g.scene;
    let (f0, f1) = s.frame_range();
    assert!(f0 == 0 && (7000..=7500).contains(&f1), "{f0}..{f1}");
    let mut counts = vec![0usize; (f1 - f0) as usize];
    for t in &s.people {
        for k in 0..t.len() {
            counts[(t.start_frame + k as i64 - f0) as usize] += 1;
        }
    }
    let mean = counts.iter().sum::<usize>() as f64 / counts.len() as f64;
    let max = *counts.iter().max().unwrap();
    println!(
        "people at once: mean {mean:.2}, max {max}; {} people, {} groups",
        s.people.len(),
        s.groups.len()
    );
    assert!((4.5..=7.0).contains(&mean), "mean people {mean}");
    assert!(max <= 18);
    // Over seeds 1-6 the 5-minute scene averages about five people at once.
    let means: Vec<f64> = (1..=6)
        .map(|seed| {
            let s = generate(&StorefrontParams::default(), seed).scene;
            let (f0, f1) = s.frame_range();
            s.people.iter().map(|t| t.len()).sum::<usize>() as f64 / (f1 - f0) as f64
        })
        .collect();
    let overall = means.iter().sum::<f64>() / means.len() as f64;
    println!("people at once by seed 1-6: {means:.2?}, overall {overall:.2}");
    assert!((4.5..=6.5).contains(&overall), "{means:?}");
    assert_eq!(s.pois.len(), 4);
    // Walking speeds are realistic.
    let mut v: Vec<f64> = s.frame_speeds().collect();
    v.sort_by(f64::total_cmp);
    let med = v[v.len() / 2];
    assert!((1.15..=1.45).contains(&med), "median speed {med}");
    let st = s.action_stats();
    let share = |n: &str| st.share(s.actions.id(n).unwrap());
    let len = |n: &str| st.mean_len(s.actions.id(n).unwrap());
    assert!(
        share("talk_left") + share("talk_right") + share("look_left") + share("look_right") > 0.5
    );
    assert!(
        len("phone") > 2.0 * len("look_left"),
        "phone calls are long"
    );
}
