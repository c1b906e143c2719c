//! How much a joint bound over all stimuli could prune: a measurement of an idea that
//! was not built into the query (`docs/results.md`, "Why the exact query costs what it
//! does").
//!
//! The fast query bounds each query stimulus on its own. A joint bound uses how many
//! trajectories the other side has: if E has m people and Q has k > m, some of Q's people
//! share their best match in E, and one trajectory cannot be near two people far apart.
//! So Σ_i M_i ≤ the best, over the ways to split Q's people into m groups, of
//! Σ_groups (|group| − α Σ_t c_t · pen_t(group)), where pen_t(group) is at most
//! min over a point x of Σ_{i in group} dP(|q_i(t) − x|) (tags ignored; they only lower S).
//! The same holds the other way round (E's stimuli against Q's count), so a representative
//! is ruled out when either direction's bound, with the subject term at its most, stays
//! below the floor.
//!
//! Two penalties are measured:
//! - `pair` (a valid bound): the largest exact min over x of a pair's dP sum in the group;
//! - `ideal` (an estimate of the best any such bound could do, not a valid bound): the
//!   min over x of the whole group's sum, searched on a grid.
//!
//! On the query bench's 64 held-out decisions and 300 decisions of a dense crowd (the
//! same as `query_profile`), it prints how many of the representatives asked about each
//! bound rules out, and checks that none that reaches the floor is among them.
//!
//! Run: `cargo run --release -p crowdfit_lab --example count_bound` (about 2 minutes).

#[path = "../benches/common/mod.rs"]
#[allow(dead_code)]
mod common;

use std::cell::RefCell;
use std::collections::HashMap;

use crowdfit_cluster::{Prepared, Query, SimParams, pair_sim};
use crowdfit_extract::{Config, StimKind};

/// dP(d) = clamp((d − r_min) / (r_max − r_min), 0, 1)².
fn d_p(d: f64, r_min: f64, inv_span: f64) -> f64 {
    let u = ((d - r_min) * inv_span).clamp(0.0, 1.0);
    u * u
}

/// One stimulus at one sample: position, r_min and 1 / (r_max − r_min).
#[derive(Debug, Clone, Copy)]
struct Point {
    p: [f64; 2],
    r_min: f64,
    inv_span: f64,
}

fn dist(a: [f64; 2], b: [f64; 2]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt()
}

/// Exact min over x of dP_a(|a − x|) + dP_b(|b − x|): x on the segment (off it both
/// distances only grow), where the sum is two clamped quadratics of the distance to a,
/// so the min is at a piece's end or at the stationary point of both quadratics.
fn pair_penalty(a: Point, b: Point, r_max: f64) -> f64 {
    let dd = dist(a.p, b.p);
    let g = |d: f64| d_p(d, a.r_min, a.inv_span) + d_p(dd - d, b.r_min, b.inv_span);
    let (sa, sb) = (a.inv_span * a.inv_span, b.inv_span * b.inv_span);
    let mut at = vec![0.0, dd, a.r_min, r_max, dd - b.r_min, dd - r_max];
    if (sa + sb).is_finite() && sa + sb > 0.0 {
        at.push((sa * a.r_min + sb * (dd - b.r_min)) / (sa + sb));
    }
    at.into_iter()
        .filter(|d| (0.0..=dd).contains(d))
        .map(g)
        .fold(f64::INFINITY, f64::min)
}

/// Min over x of the group's dP sum, searched on a 25 × 25 grid over the points' box
/// and at the points themselves: an estimate from above, so not a valid bound.
fn group_penalty(pts: &[Point]) -> f64 {
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for q in pts {
        for d in 0..2 {
            lo[d] = lo[d].min(q.p[d]);
            hi[d] = hi[d].max(q.p[d]);
        }
    }
    let g = |x: [f64; 2]| -> f64 {
        pts.iter()
            .map(|q| d_p(dist(q.p, x), q.r_min, q.inv_span))
            .sum()
    };
    const STEPS: usize = 24;
    let mut best = pts.iter().map(|q| g(q.p)).fold(f64::INFINITY, f64::min);
    for a in 0..=STEPS {
        for b in 0..=STEPS {
            let f = |d: usize, s: usize| lo[d] + (hi[d] - lo[d]) * s as f64 / STEPS as f64;
            best = best.min(g([f(0, a), f(1, b)]));
        }
    }
    best
}

/// Which penalty of a group is used.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Penalty {
    Pair,
    Ideal,
}

/// An upper bound of Σ_i M_i over `c`'s stimuli of `kind` against any other side with
/// `m` trajectories of that kind (0 when m = 0; no penalty when m covers them all).
fn best_sum(
    p: &SimParams,
    c: &Config,
    pc: &Prepared,
    kind: StimKind,
    m: usize,
    how: Penalty,
) -> f64 {
    let n = c.n as usize;
    let idx: Vec<usize> = (0..c.stimuli()).filter(|&i| c.kinds[i] == kind).collect();
    let k = idx.len();
    if m == 0 {
        return 0.0;
    }
    // (Beyond 10 the splits are too many to enumerate: no bound.)
    if k <= m || k > 10 {
        return k as f64;
    }
    let point = |a: usize, t: usize| {
        let i = (idx[a] + 1) * n + t;
        Point {
            p: c.traj_pos(idx[a] + 1)[t],
            r_min: pc.r_min[i],
            inv_span: pc.inv_span[i],
        }
    };
    let mut pair = vec![0.0; k * k * n];
    for a in 0..k {
        for b in a + 1..k {
            for t in 0..n {
                let v = pair_penalty(point(a, t), point(b, t), p.r_max_m);
                pair[(a * k + b) * n + t] = v;
                pair[(b * k + a) * n + t] = v;
            }
        }
    }
    let memo = RefCell::new(HashMap::<u32, f64>::new());
    let penalty = |mask: u32| -> f64 {
        if let Some(&v) = memo.borrow().get(&mask) {
            return v;
        }
        let members: Vec<usize> = (0..k).filter(|a| mask >> a & 1 == 1).collect();
        let mut total = 0.0;
        for t in 0..n {
            let pen = match how {
                Penalty::Ideal => {
                    let pts: Vec<Point> = members.iter().map(|&a| point(a, t)).collect();
                    group_penalty(&pts)
                }
                Penalty::Pair => {
                    let mut worst: f64 = 0.0;
                    for (x, &a) in members.iter().enumerate() {
                        for &b in &members[x + 1..] {
                            worst = worst.max(pair[(a * k + b) * n + t]);
                        }
                    }
                    worst
                }
            };
            total += p.c_t[t] * pen;
        }
        let v = p.alpha * total;
        memo.borrow_mut().insert(mask, v);
        v
    };
    // Every split into exactly m groups (more groups never lower the sum): restricted
    // growth strings.
    struct Split<'a> {
        k: usize,
        m: usize,
        group: Vec<usize>,
        best: f64,
        penalty: &'a dyn Fn(u32) -> f64,
    }
    fn walk(s: &mut Split<'_>, i: usize, used: usize) {
        if s.k - i < s.m - used {
            return;
        }
        if i == s.k {
            let mut masks = vec![0u32; s.m];
            for (j, &g) in s.group.iter().enumerate() {
                masks[g] |= 1 << j;
            }
            let v: f64 = masks
                .iter()
                .map(|&ms| f64::from(ms.count_ones()) - (s.penalty)(ms))
                .sum();
            s.best = s.best.max(v);
            return;
        }
        for g in 0..used {
            s.group[i] = g;
            walk(s, i + 1, used);
        }
        if used < s.m {
            s.group[i] = used;
            walk(s, i + 1, used + 1);
        }
    }
    let mut s = Split {
        k,
        m,
        group: vec![0; k],
        best: f64::NEG_INFINITY,
        penalty: &penalty,
    };
    walk(&mut s, 0, 0);
    s.best
}

fn count(c: &Config, kind: StimKind) -> usize {
    c.kinds.iter().filter(|&&k| k == kind).count()
}

/// Upper bound of Sim(A, B) from A's geometry and B's counts, for uniform weights (the
/// default: every w_i equal).
fn bound(p: &SimParams, a: &Config, pa: &Prepared, b: &Config, how: Penalty) -> f64 {
    let w = pa.w.get(1).copied().unwrap_or(0.0);
    let sum = |kind| best_sum(p, a, pa, kind, count(b, kind), how);
    pa.w[0] + w * (sum(StimKind::Person) + sum(StimKind::Poi))
}

fn main() {
    let s = common::setup(420.0);
    let c = &s.clusters;
    let p = &c.params;
    let floor = p.kernel.floor;
    let dense = common::dense_queries();
    println!(
        "| decisions | penalty | representatives asked about | ruled out by Q's bound | \
         by E's bound | by either | reaching the floor | of those ruled out |"
    );
    println!("|---|---|---:|---:|---:|---:|---:|---:|");
    for (label, queries) in [("store-front", &s.queries), ("dense crowd", &dense)] {
        for how in [Penalty::Pair, Penalty::Ideal] {
            // E's bound depends on E and Q's counts only; Q's on Q and E's counts.
            let mut by_rep: HashMap<(u16, usize, usize, usize), f64> = HashMap::new();
            let (mut asked, mut fwd, mut rev, mut either, mut pass, mut wrong) = (0, 0, 0, 0, 0, 0);
            let (mut w, mut pq) = (Vec::new(), Prepared::default());
            for (from, q) in queries.iter() {
                for e in c.edges.iter().filter(|e| e.from == *from) {
                    let Some(cl) = e.clusters() else { continue };
                    p.weights(&s.maps, e.to, q, &mut w);
                    pq.reset(&p.sim, q, &w);
                    let sc = p.scoring(&c.topology);
                    let mut by_counts: HashMap<(usize, usize), f64> = HashMap::new();
                    for (r, rep) in cl.reps.iter().enumerate() {
                        asked += 1;
                        let pe = &cl.prepared[r];
                        let counts = (count(rep, StimKind::Person), count(rep, StimKind::Poi));
                        let fb = *by_counts
                            .entry(counts)
                            .or_insert_with(|| bound(&p.sim, q, &pq, rep, how));
                        let key = (
                            e.to * 256 + e.from,
                            r,
                            count(q, StimKind::Person),
                            count(q, StimKind::Poi),
                        );
                        let rb = *by_rep
                            .entry(key)
                            .or_insert_with(|| bound(&p.sim, rep, pe, q, how));
                        let (fo, ro) = (fb < floor - 1e-9, rb < floor - 1e-9);
                        fwd += usize::from(fo);
                        rev += usize::from(ro);
                        either += usize::from(fo || ro);
                        if pair_sim(&sc, Query::new(q, &pq), rep, Some(pe)) >= floor {
                            pass += 1;
                            wrong += usize::from(fo || ro);
                        }
                    }
                }
            }
            println!(
                "| {label} | {} | {asked} | {fwd} | {rev} | {either} ({:.1}%) | {pass} | {wrong} |",
                match how {
                    Penalty::Pair => "pair (valid)",
                    Penalty::Ideal => "ideal (estimate)",
                },
                100.0 * either as f64 / asked as f64
            );
        }
    }
}
