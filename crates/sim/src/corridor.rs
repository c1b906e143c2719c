//! An annotated corridor whose actions change walking: the training input of the closed
//! loop (`crowdfit simulate orca --behaviour`, `docs/runtime.md`, "The closed loop").
//!
//! Walkers cross the shared sidewalk ([`World`]) one way or the other at their own speed
//! and now and then do something for a few seconds: `phone`, walking at `phone_factor` of
//! their speed, or `wait`, where `wait_stand_share` of the instances stand still for their
//! whole length and the others walk on. Nobody avoids anybody; the scene exists to say how
//! actions move people, and the store-front and plaza scenes say when.

use crowdfit_traj::{Scene, Track, Vec2};

use crate::Rng;
use crate::world::{MAX_V0_MPS, MIN_V0_MPS, World, quantise};

/// Parameters of the corridor.
#[derive(Debug, Clone, PartialEq)]
pub struct CorridorParams {
    pub seconds: f64,
    pub fps: f64,
    pub world: World,
    /// Walkers entering per second, both ends together.
    pub arrivals_per_s: f64,
    pub speed_mean_mps: f64,
    pub speed_sd_mps: f64,
    /// Chance per second that a walker doing nothing starts an action.
    pub action_rate_per_s: f64,
    /// Shortest and longest action, seconds (uniform between).
    pub action_s: (f64, f64),
    /// A phoning walker's speed over its own.
    pub phone_factor: f64,
    /// Share of the waits that stand still (the rest walk on at full speed).
    pub wait_stand_share: f64,
}

impl Default for CorridorParams {
    fn default() -> Self {
        Self {
            seconds: 300.0,
            fps: 25.0,
            world: World::default(),
            arrivals_per_s: 0.5,
            speed_mean_mps: 1.25,
            speed_sd_mps: 0.15,
            action_rate_per_s: 0.125,
            action_s: (3.0, 8.0),
            phone_factor: 0.5,
            wait_stand_share: 0.5,
        }
    }
}

/// One walker in the corridor.
struct Walker {
    track: usize,
    pos: Vec2,
    vel: f64,
    /// (frames left, action id, speed factor while doing it).
    on: (u32, u16, f64),
}

/// Generates the corridor; its actions are undirected, so the scene has no targets.
pub fn generate(p: &CorridorParams, seed: u64) -> Scene {
    let mut rng = Rng::new(seed);
    let w = &p.world;
    let mut scene = Scene::new("corridor", p.fps);
    let (phone, wait) = (scene.actions.intern("phone"), scene.actions.intern("wait"));
    let frames = (p.seconds * p.fps).round().max(1.0) as i64;
    let start_chance = (p.action_rate_per_s / p.fps).clamp(0.0, 1.0);
    let arrive_chance = (p.arrivals_per_s / p.fps).clamp(0.0, 1.0);
    let (lo, hi) = (
        p.action_s.0.max(0.0),
        p.action_s.1.max(p.action_s.0.max(0.0)),
    );
    let mut walkers: Vec<Walker> = Vec::new();
    let mut tracks: Vec<Track> = Vec::new();
    for f in 0..frames {
        if rng.chance(arrive_chance) {
            let dir = if rng.chance(0.5) { 1.0 } else { -1.0 };
            let y = rng.range(0.5, (w.width_m - 0.5).max(0.5));
            let x = if dir > 0.0 { 0.0 } else { w.length_m };
            let v0 =
                (p.speed_mean_mps + p.speed_sd_mps * rng.normal()).clamp(MIN_V0_MPS, MAX_V0_MPS);
            walkers.push(Walker {
                track: tracks.len(),
                pos: Vec2::new(x, y),
                vel: dir * v0,
                on: (0, 0, 1.0),
            });
            tracks.push(Track {
                id: format!("c{:04}", tracks.len() + 1),
                start_frame: f,
                positions: Vec::new(),
                tags: Vec::new(),
                gaze_deg: None,
            });
        }
        for k in &mut walkers {
            if k.on.0 == 0 && rng.chance(start_chance) {
                let len = (p.fps * rng.range(lo, hi)).round().max(1.0) as u32;
                k.on = if rng.chance(0.5) {
                    (len, phone, p.phone_factor)
                } else {
                    let stands = rng.chance(p.wait_stand_share);
                    (len, wait, if stands { 0.0 } else { 1.0 })
                };
            }
            let (tag, factor) = if k.on.0 > 0 {
                (k.on.1, k.on.2)
            } else {
                (0, 1.0)
            };
            let t = &mut tracks[k.track];
            t.positions.push(quantise(k.pos));
            t.tags.push(tag);
            k.pos.x += factor * k.vel / p.fps;
            k.on.0 = k.on.0.saturating_sub(1);
        }
        walkers.retain(|k| (0.0..=w.length_m).contains(&k.pos.x));
    }
    scene.people = tracks
        .into_iter()
        .filter(|t| t.positions.len() >= 2)
        .collect();
    scene.pois = w.pois();
    scene.canonicalize();
    scene
}

#[cfg(test)]
mod tests {
    use super::*;

    /// (speed sum, frames, frames standing) of each action: none, phone, wait.
    fn by_action(s: &Scene) -> [(f64, u64, u64); 3] {
        let mut by = [(0.0, 0, 0); 3];
        for t in &s.people {
            for k in 0..t.len() - 1 {
                let v = (t.positions[k + 1] - t.positions[k]).length() * s.fps;
                let a = &mut by[usize::from(t.tags[k])];
                a.0 += v;
                a.1 += 1;
                a.2 += u64::from(v < 0.2);
            }
        }
        by
    }

    #[test]
    fn phoning_halves_the_speed_and_half_the_waits_stand() {
        let s = generate(&CorridorParams::default(), 3);
        assert_eq!(s.actions.names(), ["none", "phone", "wait"]);
        let [none, phone, wait] = by_action(&s);
        assert!(phone.1 > 5000 && wait.1 > 5000, "{phone:?} {wait:?}");
        let mean = |a: (f64, u64, u64)| a.0 / a.1 as f64;
        let ratio = mean(phone) / mean(none);
        assert!((ratio - 0.5).abs() < 0.05, "phone at {ratio}");
        assert_eq!(none.2 + phone.2, 0, "only waiting stands");
        let standing = wait.2 as f64 / wait.1 as f64;
        assert!(
            (standing - 0.5).abs() < 0.1,
            "{standing} of the waits stand"
        );
        assert!(s.people.iter().all(|t| {
            t.positions
                .iter()
                .all(|q| (-1e-9..=24.0 + 1e-9).contains(&q.x))
        }));
    }

    #[test]
    fn the_same_seed_gives_the_same_corridor() {
        let p = CorridorParams {
            seconds: 60.0,
            ..CorridorParams::default()
        };
        assert_eq!(generate(&p, 5), generate(&p, 5));
        assert_ne!(generate(&p, 5), generate(&p, 6));
    }
}
