//! What each action does to walking, learned from the training examples (the paper's
//! future work, §7): how fast people move while doing it, how often they stand, and how
//! squarely they face what it is directed at. A host reads it to slow talkers or stop
//! phoners (`docs/runtime.md`, "Feedback to locomotion").

use crate::{Locomotion, Maps, STANDING_MPS, Validity};
use crowdfit_extract::ExamplesBody;
use crowdfit_traj::NONE;

#[derive(Default, Clone, Copy)]
struct Acc {
    n: u64,
    speed: f64,
    stopped: u64,
    facing: (u64, f64),
    chance: (u64, f64),
}

fn mean((n, s): (u64, f64)) -> Option<f64> {
    (n > 0).then(|| s / n as f64)
}

/// The locomotion of every action of `maps` (whose validity regions pick the targets),
/// by action id, from the examples they were built from.
pub fn locomotion(maps: &Maps, ex: &ExamplesBody) -> Vec<Locomotion> {
    let na = ex.actions.len();
    let mut acc = vec![Acc::default(); na];
    let p = &ex.params;
    let n = p.samples();
    let step_s = f64::from(p.stride_frames.max(1)) / ex.fps;
    let directed: Vec<u16> = (1..na as u16).filter(|&a| maps.constrained(a)).collect();
    for e in &ex.examples {
        let c = &e.config;
        if n < 2 || c.pos.len() < n {
            continue;
        }
        let tag = c.traj_tags(0)[n - 1];
        let Some(slot) = acc.get_mut(tag as usize) else {
            continue;
        };
        let pos = c.traj_pos(0);
        let (a, b) = (pos[n - 2], pos[n - 1]);
        let speed = ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2)).sqrt() / step_s;
        slot.n += 1;
        slot.speed += speed;
        slot.stopped += u64::from(speed < STANDING_MPS);
        // The local frame's +y is the heading at t: the cosine to a stimulus is y / |l|.
        let cos = |stim: usize| {
            let l = c.stim_at_t(stim);
            let d = l.length();
            (d > 1e-9).then(|| l.y / d)
        };
        let mut toward = |action: u16, into: fn(&mut Acc) -> &mut (u64, f64)| {
            if let Validity::Directed(st) = maps.validity(action, c)
                && let Some(v) = cos(st)
            {
                let m = into(&mut acc[action as usize]);
                m.0 += 1;
                m.1 += v;
            }
        };
        if tag == NONE {
            for &d in &directed {
                toward(d, |a| &mut a.chance);
            }
        } else if directed.contains(&tag) {
            toward(tag, |a| &mut a.facing);
        }
    }
    let none_speed = {
        let a = acc[NONE as usize];
        (a.n > 0).then(|| a.speed / a.n as f64)
    };
    acc.iter()
        .enumerate()
        .map(|(i, a)| {
            let mean_speed_mps = if a.n > 0 { a.speed / a.n as f64 } else { 0.0 };
            Locomotion {
                frames: a.n,
                mean_speed_mps,
                speed_factor: match none_speed {
                    Some(s) if s > 0.0 && a.n > 0 => mean_speed_mps / s,
                    _ => 1.0,
                },
                stop_share: if a.n > 0 {
                    a.stopped as f64 / a.n as f64
                } else {
                    0.0
                },
                facing: if directed.contains(&(i as u16)) {
                    mean(a.facing)
                } else {
                    None
                },
                facing_by_chance: mean(a.chance),
            }
        })
        .collect()
}
