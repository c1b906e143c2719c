//! A rule-based crowd of individuals (social forces, Helbing & Molnár 1995): pedestrians
//! cross the sidewalk in both directions toward the far end, avoiding each other and the
//! walls; whoever leaves is replaced by a newcomer, so the count stays at `agents`.

use crowdfit_traj::{Scene, Track, Vec2};

use crate::Rng;
use crate::steer::{Forces, Walker, step};
use crate::world::{MAX_SPAWN_MISSES, World, quantise, spawn_crosser, untagged_scene};

/// Parameters of the rule-based crowd.
#[derive(Debug, Clone, PartialEq)]
pub struct RulesParams {
    pub seconds: f64,
    pub fps: f64,
    pub world: World,
    pub agents: usize,
    pub speed_mean_mps: f64,
    pub speed_sd_mps: f64,
}

impl Default for RulesParams {
    fn default() -> Self {
        Self {
            seconds: 120.0,
            fps: 25.0,
            world: World::default(),
            agents: 10,
            speed_mean_mps: 1.3,
            speed_sd_mps: 0.15,
        }
    }
}

/// The minimum centre distance the crowd keeps (the hard separation of the model).
pub const MIN_DIST_M: f64 = 0.45;

/// Generates the crowd. Nobody is in a group.
pub fn generate(p: &RulesParams, seed: u64) -> Scene {
    let mut rng = Rng::new(seed);
    let w = &p.world;
    let frames = (p.seconds * p.fps).round().max(1.0) as i64;
    let dt = 1.0 / p.fps;
    let forces = Forces {
        min_dist_m: MIN_DIST_M,
        ..Forces::default()
    };
    let mut walkers: Vec<Walker> = Vec::new();
    let mut ids: Vec<usize> = Vec::new();
    let mut tracks: Vec<Track> = Vec::new();
    let spawn = |rng: &mut Rng, anywhere: bool| -> Walker {
        let c = spawn_crosser(rng, w, p.speed_mean_mps, p.speed_sd_mps, anywhere);
        Walker {
            pos: c.pos,
            vel: Vec2::new(c.dir * c.v0, 0.0),
            dir: c.dir,
            lane_y: c.lane_y,
            v0: c.v0,
            party: 0,
        }
    };
    for f in 0..frames {
        let mut misses = 0;
        while walkers.len() < p.agents {
            let wk = spawn(&mut rng, f == 0);
            if walkers.iter().any(|o| (o.pos - wk.pos).length() < 0.8) {
                misses += 1;
                if f == 0 && misses < MAX_SPAWN_MISSES {
                    continue;
                }
                break;
            }
            misses = 0;
            walkers.push(wk);
            ids.push(tracks.len());
            tracks.push(Track {
                id: format!("r{:04}", tracks.len() + 1),
                start_frame: f,
                positions: Vec::new(),
                tags: Vec::new(),
                gaze_deg: None,
            });
        }
        // Each walker is its own party: party_x equals its own x, so no pull.
        for (k, wk) in walkers.iter_mut().enumerate() {
            wk.party = k;
        }
        let party_x: Vec<f64> = walkers.iter().map(|wk| wk.pos.x).collect();
        step(&mut walkers, &party_x, w, &forces, dt);
        let mut k = 0;
        while k < walkers.len() {
            let wk = &walkers[k];
            if wk.pos.x < -1.5 || wk.pos.x > w.length_m + 1.5 {
                walkers.swap_remove(k);
                ids.swap_remove(k);
                continue;
            }
            tracks[ids[k]].positions.push(quantise(wk.pos));
            k += 1;
        }
    }
    untagged_scene("rules", p.fps, tracks, w)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A roomy world (6 m² a person) takes the whole count on the first frame: newcomers
    /// that find no room are retried until 1,000 in a row fail, and far more than 1,000
    /// fail in all.
    #[test]
    fn the_first_frame_fills_a_roomy_world() {
        let agents = 8_000;
        let side = (agents as f64 * 6.0).sqrt();
        let p = RulesParams {
            seconds: 0.08,
            agents,
            world: World {
                length_m: side * 2.0,
                width_m: side / 2.0,
                window_x_m: vec![],
                ..World::default()
            },
            ..RulesParams::default()
        };
        let s = generate(&p, 1);
        assert_eq!(
            s.people.iter().filter(|t| t.start_frame == 0).count(),
            agents
        );
    }
}
