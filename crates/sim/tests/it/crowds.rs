use crowdfit_sim::flock::{FlockParams, generate as flock};
use crowdfit_sim::rules::{MIN_DIST_M, RulesParams, generate as rules};
use crowdfit_traj::{Scene, write_csv_string};

fn min_pair_distance(s: &Scene) -> f64 {
    let (f0, f1) = s.frame_range();
    let mut best = f64::INFINITY;
    for f in f0..f1 {
        let pts: Vec<_> = s
            .people
            .iter()
            .filter_map(|t| t.index_of(f).map(|k| t.positions[k]))
            .collect();
        for i in 0..pts.len() {
            for j in i + 1..pts.len() {
                best = best.min((pts[i] - pts[j]).length());
            }
        }
    }
    best
}

#[test]
fn flock_stays_one_cohesive_group() {
    let s = flock(&FlockParams::default(), 5);
    assert_eq!(s.groups.len(), 1);
    assert_eq!(s.groups[0].len(), 12);
    let (f0, f1) = s.frame_range();
    let mut worst: f64 = 0.0;
    for f in f0..f1 {
        let pts: Vec<_> = s
            .people
            .iter()
            .map(|t| t.positions[t.index_of(f).unwrap()])
            .collect();
        let c = pts.iter().copied().sum::<crowdfit_traj::Vec2>() / pts.len() as f64;
        worst = worst.max(pts.iter().map(|p| (*p - c).length()).fold(0.0, f64::max));
    }
    println!(
        "flock: farthest from centre {worst:.2} m, min pair {:.3}",
        min_pair_distance(&s)
    );
    assert!(worst < 3.5, "flock spread {worst}");
    assert!(min_pair_distance(&s) > 0.4);
    // It actually walks: the centre covers most of the sidewalk.
    let xs: Vec<f64> = (f0..f1)
        .map(|f| {
            s.people
                .iter()
                .map(|t| t.positions[t.index_of(f).unwrap()].x)
                .sum::<f64>()
                / 12.0
        })
        .collect();
    let span =
        xs.iter().copied().fold(f64::MIN, f64::max) - xs.iter().copied().fold(f64::MAX, f64::min);
    assert!(span > 15.0, "span {span}");
}

#[test]
fn rule_based_agents_keep_apart_and_walk_alone() {
    let s = rules(&RulesParams::default(), 9);
    assert!(s.groups.is_empty());
    assert!(
        s.people.len() > 30,
        "people keep coming: {}",
        s.people.len()
    );
    let d = min_pair_distance(&s);
    println!("rules: {} people, min pair distance {d:.3}", s.people.len());
    // The documented bound: the hard separation less 0.05 m of numerical slack.
    assert!(d > MIN_DIST_M - 0.05, "min pair distance {d}");
}

#[test]
fn crowds_are_deterministic() {
    let p = RulesParams {
        seconds: 20.0,
        ..RulesParams::default()
    };
    assert_eq!(
        write_csv_string(&rules(&p, 1), None).unwrap(),
        write_csv_string(&rules(&p, 1), None).unwrap()
    );
    assert_ne!(
        write_csv_string(&rules(&p, 1), None).unwrap(),
        write_csv_string(&rules(&p, 2), None).unwrap()
    );
    let q = FlockParams {
        seconds: 20.0,
        ..FlockParams::default()
    };
    assert_eq!(
        write_csv_string(&flock(&q, 1), None).unwrap(),
        write_csv_string(&flock(&q, 1), None).unwrap()
    );
    assert_ne!(
        write_csv_string(&flock(&q, 1), None).unwrap(),
        write_csv_string(&flock(&q, 2), None).unwrap()
    );
}
