//! Companions inferred online from motion, for agents the host put in no group
//! (`docs/method.md`, "Companions"): every few graph frames each agent looks at the
//! agents near it, and a pair that has walked together — close, at a similar velocity —
//! for a while are each other's companions ([`crowdfit_traj::companions`], the same rule
//! `crowdfit companions` measures against human groups).

use crowdfit_traj::{PairClock, Vec2};

use crate::agent::{Agent, Snapshot};
use crate::params::Detector;

/// An agent's velocity over the last `w` frames of its history (zero without one).
fn velocity(a: &Agent, w: usize, fps: f64) -> Vec2 {
    let n = a.pos.len();
    let back = w.min(n.saturating_sub(1));
    if back == 0 {
        return Vec2::ZERO;
    }
    (a.pos[n - 1] - a.pos[n - 1 - back]) * (fps / back as f64)
}

/// Agent `i`'s pair clocks after a look at the snapshot's frame: those near it updated by
/// whether they are together, the others as apart; clocks run out are dropped. Sorted by
/// the other agent's id.
pub(crate) fn look(
    snap: &Snapshot<'_>,
    i: usize,
    d: &Detector,
    near: &mut Vec<u32>,
) -> Vec<(u64, PairClock)> {
    let fps = snap.graph.fps;
    let a = &snap.agents[i];
    let Some(&pa) = a.pos.back() else {
        return a.pairs.clone();
    };
    let va = velocity(a, d.window, fps);
    snap.grid.near(pa, d.p.near_m, near);
    let mut together: Vec<(u64, Option<bool>)> = near
        .iter()
        .filter_map(|&item| {
            let j = snap.members[item as usize] as usize;
            (j != i).then(|| {
                let b = &snap.agents[j];
                let pb = snap.latest[item as usize];
                (b.id, d.p.together(pa, va, pb, velocity(b, d.window, fps)))
            })
        })
        .collect();
    together.sort_unstable();
    let mut out: Vec<(u64, PairClock)> = Vec::with_capacity(together.len());
    // Merge the old clocks (sorted) with the agents near now (sorted).
    let (mut x, mut y) = (0, 0);
    let old = &a.pairs;
    while x < old.len() || y < together.len() {
        let (id, clock, now) = match (old.get(x), together.get(y)) {
            (Some(&(oi, c)), Some(&(ti, t))) if oi == ti => {
                x += 1;
                y += 1;
                (oi, c, t)
            }
            (Some(&(oi, c)), Some(&(ti, _))) if oi < ti => {
                x += 1;
                (oi, c, Some(false))
            }
            (Some(&(oi, c)), None) => {
                x += 1;
                (oi, c, Some(false))
            }
            (_, Some(&(ti, t))) => {
                y += 1;
                (ti, PairClock::default(), t)
            }
            (None, None) => break,
        };
        let c = clock.update(now, d.every, d.need);
        if c.0 > 0 {
            out.push((id, c));
        }
    }
    out
}
