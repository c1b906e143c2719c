//! Tests of Sim against the committed vectors and of its fast forms against the definition.

use super::*;

fn sc<'a>(p: &'a SimParams, topo: &'a Topology) -> Scoring<'a> {
    Scoring {
        sim: p,
        topology: topo,
        kernel: Kernel::default(),
    }
}
use crowdfit_extract::StimKind;
use rand_chacha::ChaCha8Rng;
use rand_core::{Rng, SeedableRng};

fn vectors() -> serde_json::Value {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../fixtures/vectors/similarity.json"
    );
    let text = std::fs::read_to_string(path).expect("fixtures/vectors/similarity.json");
    serde_json::from_str(&text).expect("valid JSON")
}

fn traj(v: &serde_json::Value, pos: &mut Vec<[f64; 2]>, tags: &mut Vec<u16>) {
    for s in v.as_array().unwrap() {
        let s = s.as_array().unwrap();
        pos.push([s[0].as_f64().unwrap(), s[1].as_f64().unwrap()]);
        tags.push(s[2].as_u64().unwrap() as u16);
    }
}

fn config(v: &serde_json::Value) -> Config {
    let mut c = Config::default();
    traj(&v["subject"], &mut c.pos, &mut c.tags);
    c.n = c.pos.len() as u8;
    for s in v["stimuli"].as_array().unwrap() {
        c.kinds.push(match s["type"].as_str().unwrap() {
            "person" => StimKind::Person,
            _ => StimKind::Poi,
        });
        traj(&s["samples"], &mut c.pos, &mut c.tags);
    }
    c
}

#[test]
fn reproduces_the_independent_vectors_to_1e_9() {
    let v = vectors();
    let pr = &v["params"];
    let f = |k: &str| pr[k].as_f64().unwrap();
    let p = SimParams {
        alpha: f("alpha"),
        beta: f("beta"),
        c_t: pr["c_t"]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect(),
        k_min: f("k_min"),
        r_max_m: f("r_max"),
        r_min_cap: f("r_min_cap"),
    };
    // The vectors are the paper's form (with their own time weights): the cases are
    // computed with `SimParams::paper`, given those weights.
    let paper = SimParams::paper(p.c_t.len());
    let close = |a: f64, b: f64| (a - b).abs() < 1e-15;
    assert!(
        close(p.alpha, paper.alpha) && close(p.beta, paper.beta),
        "{p:?}"
    );
    assert!(close(p.k_min, paper.k_min) && close(p.r_max_m, paper.r_max_m));
    assert!(close(p.r_min_cap, paper.r_min_cap));
    let p = SimParams {
        c_t: p.c_t,
        ..paper
    };
    let topo_rows = v["topo"].as_array().unwrap();
    let n = topo_rows.len();
    let hops: Vec<u8> = topo_rows
        .iter()
        .flat_map(|r| {
            r.as_array()
                .unwrap()
                .iter()
                .map(|x| x.as_u64().unwrap() as u8)
        })
        .collect();
    let topo = Topology::from_hops(n, hops);
    assert_eq!(pr["max_topo"].as_u64().unwrap(), 3);
    let cases = v["cases"].as_array().unwrap();
    assert_eq!(cases.len(), 63);
    for case in cases {
        let q = config(&case["Q"]);
        let e = config(&case["E"]);
        let raw: Vec<f64> = case["Q"]["raw_weights"]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect();
        let mut w = vec![0.0];
        w.extend_from_slice(&raw);
        let sum: f64 = raw.iter().sum();
        // The maps crate's rule: w_p = mean of the raw weights (1 if none), then normalise.
        if raw.is_empty() {
            w[0] = 1.0;
        } else {
            w[0] = sum / raw.len() as f64;
            let total = w[0] + sum;
            w.iter_mut().for_each(|x| *x /= total);
        }
        let pq = Prepared::new(&p, &q, &w);
        let got = similarity(&sc(&p, &topo), Query::new(&q, &pq), &e);
        let want = case["expected_sim"].as_f64().unwrap();
        assert!(
            (got - want).abs() < 1e-9,
            "{}: got {got}, want {want}",
            case["name"]
        );
    }
}

/// Random configurations of people and POIs around a subject.
pub(crate) fn random_config(rng: &mut ChaCha8Rng, n: usize, tags: u16) -> Config {
    let u = |rng: &mut ChaCha8Rng| crowdfit_traj::unit_from_bits(rng.next_u64());
    let mut c = Config {
        n: n as u8,
        ..Config::default()
    };
    let speed = 0.02 + 0.04 * u(rng);
    let tag = (rng.next_u64() % tags as u64) as u16;
    for k in 0..n {
        c.pos.push([0.0, -speed * 3.0 * (n - 1 - k) as f64]);
        c.tags.push(tag);
    }
    let k = (rng.next_u64() % 5) as usize;
    for _ in 0..k {
        let kind = if rng.next_u64().is_multiple_of(3) {
            StimKind::Poi
        } else {
            StimKind::Person
        };
        let x = -1.75 + 3.5 * u(rng);
        let y = -3.5 + 7.0 * u(rng);
        let v = [(u(rng) - 0.5) * 0.15, (u(rng) - 0.5) * 0.15];
        let tag = if kind == StimKind::Poi {
            0
        } else {
            (rng.next_u64() % tags as u64) as u16
        };
        c.kinds.push(kind);
        for s in 0..n {
            let back = (n - 1 - s) as f64;
            let (dx, dy) = if kind == StimKind::Poi {
                (0.0, speed * 3.0 * back)
            } else {
                (-v[0] * back, -v[1] * back)
            };
            c.pos.push([x + dx, y + dy]);
            c.tags.push(tag);
        }
    }
    c
}

fn random_weights(rng: &mut ChaCha8Rng, q: &Config) -> Vec<f64> {
    let mut w = vec![0.0];
    for _ in 0..q.stimuli() {
        w.push((rng.next_u64() % 100) as f64 + 1.0);
    }
    let sum: f64 = w[1..].iter().sum();
    w[0] = if q.stimuli() == 0 {
        1.0
    } else {
        sum / q.stimuli() as f64
    };
    let total: f64 = w.iter().sum();
    w.iter().map(|x| x / total).collect()
}

fn topo5() -> Topology {
    Topology::from_edges(5, [(0, 1), (0, 2), (1, 3), (3, 4)])
}

#[test]
fn self_similarity_is_the_maximum_and_values_stay_in_unit_interval() {
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let p = SimParams::defaults(5);
    let topo = topo5();
    for _ in 0..2000 {
        let q = random_config(&mut rng, 5, 5);
        let e = random_config(&mut rng, 5, 5);
        let w = random_weights(&mut rng, &q);
        let pq = Prepared::new(&p, &q, &w);
        let own = similarity(&sc(&p, &topo), Query::new(&q, &pq), &q);
        assert!((own - 1.0).abs() < 1e-12, "Sim(Q, Q) = {own}");
        let s = similarity(&sc(&p, &topo), Query::new(&q, &pq), &e);
        assert!((0.0..=1.0 + 1e-12).contains(&s), "{s}");
        assert!(s <= own + 1e-12);
    }
}

#[test]
fn a_stimulus_of_the_other_type_is_never_matched() {
    let mut rng = ChaCha8Rng::seed_from_u64(12);
    let p = SimParams::defaults(5);
    let topo = topo5();
    for _ in 0..500 {
        let q = random_config(&mut rng, 5, 5);
        let w = random_weights(&mut rng, &q);
        let pq = Prepared::new(&p, &q, &w);
        // E = Q with every stimulus' type flipped: only the subject can match.
        let mut e = q.clone();
        for k in &mut e.kinds {
            *k = if *k == StimKind::Person {
                StimKind::Poi
            } else {
                StimKind::Person
            };
        }
        let s = similarity(&sc(&p, &topo), Query::new(&q, &pq), &e);
        let subject_only = w[0] * s_pair(&sc(&p, &topo), Query::new(&q, &pq), 0, &e, 0);
        let all_same_kind = q.kinds.windows(2).all(|k| k[0] == k[1]);
        if all_same_kind {
            assert!((s - subject_only).abs() < 1e-12, "{s} vs {subject_only}");
        }
        assert!(s <= 1.0);
    }
}

#[test]
fn moving_a_stimulus_farther_never_raises_its_s() {
    let mut rng = ChaCha8Rng::seed_from_u64(13);
    let p = SimParams::defaults(5);
    let topo = topo5();
    let mut checked = 0;
    for _ in 0..2000 {
        let q = random_config(&mut rng, 5, 5);
        if q.stimuli() == 0 {
            continue;
        }
        let w = random_weights(&mut rng, &q);
        let pq = Prepared::new(&p, &q, &w);
        let mut e = q.clone();
        let mut prev = f64::INFINITY;
        // Push stimulus 0 of E away from its Q position along a fixed direction.
        let n = q.n as usize;
        for step in 0..12 {
            let off = 0.15 * step as f64;
            for t in 0..n {
                e.pos[n + t] = [q.pos[n + t][0] + off * 0.6, q.pos[n + t][1] + off * 0.8];
            }
            let s = s_pair(&sc(&p, &topo), Query::new(&q, &pq), 1, &e, 1);
            assert!(
                s <= prev + 1e-12,
                "S rose from {prev} to {s} at step {step}"
            );
            prev = s;
            checked += 1;
        }
    }
    assert!(checked > 1000);
}

#[test]
fn topology_hops_and_normalisation() {
    let t = Topology::from_edges(4, [(0, 1), (1, 2), (2, 2)]);
    assert_eq!(t.hops[2], 2);
    assert_eq!(t.db(0, 2), 1.0);
    assert_eq!(t.db(0, 1), 0.5);
    assert_eq!(t.db(0, 3), 1.0, "unreachable");
    assert_eq!(t.db(3, 3), 0.0);
}

#[test]
fn sim_reaching_returns_sim_bit_for_bit_exactly_when_it_reaches_the_floor() {
    let mut rng = ChaCha8Rng::seed_from_u64(13);
    let p = SimParams::defaults(5);
    let topo = topo5();
    let (mut kept, mut dropped) = (0, 0);
    for i in 0..4000 {
        let q = random_config(&mut rng, 5, 5);
        // Half the time E is Q moved a little, so that many pairs sit near the floors.
        let e = if i % 2 == 0 {
            let mut e = q.clone();
            let shift = 0.3 * (rng.next_u64() % 100) as f64 / 100.0;
            for s in &mut e.pos {
                s[0] += shift;
            }
            e
        } else {
            random_config(&mut rng, 5, 5)
        };
        let w = random_weights(&mut rng, &q);
        let pq = Prepared::new(&p, &q, &w);
        let full = similarity(&sc(&p, &topo), Query::new(&q, &pq), &e);
        for floor in [0.2, 0.5, 0.8, 0.95] {
            match sim_reaching(&sc(&p, &topo), Query::new(&q, &pq), &e, floor) {
                Some(v) => {
                    assert_eq!(v.to_bits(), full.to_bits(), "floor {floor}");
                    assert!(v >= floor);
                    kept += 1;
                }
                None => {
                    assert!(full < floor + 1e-12, "dropped Sim {full} at floor {floor}");
                    dropped += 1;
                }
            }
        }
        assert_eq!(
            sim_reaching(&sc(&p, &topo), Query::new(&q, &pq), &e, f64::NEG_INFINITY)
                .map(f64::to_bits),
            Some(full.to_bits())
        );
    }
    assert!(
        kept > 1000 && dropped > 1000,
        "kept {kept}, dropped {dropped}"
    );
}

#[test]
fn branch_free_dp_matches_the_definition() {
    let mut rng = ChaCha8Rng::seed_from_u64(14);
    let r_max = 1.0;
    let mut inside = 0;
    for _ in 0..20000 {
        let r_min = 0.5 * (rng.next_u64() % 1000) as f64 / 1000.0;
        let inv = 1.0 / (r_max - r_min);
        let d = 2.0 * (rng.next_u64() % 100_000) as f64 / 100_000.0;
        let a = d_p(d, r_min, inv, r_max);
        let b = d_p_sq(d * d, r_min, inv);
        assert!((a - b).abs() < 1e-12, "d {d}, r_min {r_min}: {a} vs {b}");
        if d < r_min - 1e-9 {
            assert_eq!(b, 0.0);
        } else if d > r_max + 1e-9 {
            assert_eq!(b, 1.0);
        } else {
            inside += 1;
        }
    }
    assert!(inside > 1000);
    // r_min = r_max (no span): 0 up to it, 1 beyond, never NaN.
    assert_eq!(d_p_sq(0.25, 1.0, f64::INFINITY), 0.0);
    assert_eq!(d_p_sq(1.0, 1.0, f64::INFINITY), 0.0);
    assert_eq!(d_p_sq(1.21, 1.0, f64::INFINITY), 1.0);
}

/// α is checked where the parameters are made, not only by the command line (issue 39),
/// and β follows it.
#[test]
fn with_alpha_refuses_what_is_not_in_the_unit_interval() {
    for bad in [-0.1, 1.5, f64::NAN, f64::INFINITY] {
        assert!(SimParams::defaults(3).with_alpha(bad).is_err(), "{bad}");
    }
    let p = SimParams::defaults(3)
        .with_alpha(SimParams::PAPER_ALPHA)
        .unwrap();
    assert_eq!(p.alpha, SimParams::paper(3).alpha);
    assert_eq!(p.beta, 1.0 - SimParams::PAPER_ALPHA);
}
