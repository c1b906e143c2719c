//! A flock (Reynolds 1987): separation, alignment and cohesion plus goal seeking. One large
//! group walks the sidewalk end to end and back for the whole run.

use crowdfit_traj::{Scene, Track, Vec2};

use crate::Rng;
use crate::steer::separate;
use crate::world::{World, quantise};

/// Parameters of the flock.
#[derive(Debug, Clone, PartialEq)]
pub struct FlockParams {
    pub seconds: f64,
    pub fps: f64,
    pub world: World,
    pub agents: usize,
    /// Preferred and maximum speed, m/s.
    pub speed_mps: f64,
    pub max_speed_mps: f64,
    /// Neighbourhood radii (m) and weights of the three boid rules and the goal.
    pub separation_m: f64,
    pub alignment_m: f64,
    pub cohesion_m: f64,
    pub w_separation: f64,
    pub w_alignment: f64,
    pub w_cohesion: f64,
    pub w_goal: f64,
    /// Hard minimum distance between two agents, m.
    pub min_dist_m: f64,
}

impl Default for FlockParams {
    fn default() -> Self {
        Self {
            seconds: 120.0,
            fps: 25.0,
            world: World::default(),
            agents: 12,
            speed_mps: 1.25,
            max_speed_mps: 1.6,
            separation_m: 0.8,
            alignment_m: 2.5,
            cohesion_m: 4.0,
            w_separation: 2.5,
            w_alignment: 1.0,
            w_cohesion: 0.6,
            w_goal: 1.2,
            min_dist_m: 0.45,
        }
    }
}

/// Generates the flock; all agents form one group of the scene.
pub fn generate(p: &FlockParams, seed: u64) -> Scene {
    let mut rng = Rng::new(seed);
    let w = &p.world;
    let frames = (p.seconds * p.fps).round().max(1.0) as usize;
    let dt = 1.0 / p.fps;
    let n = p.agents.max(1);
    let mut pos: Vec<Vec2> = (0..n)
        .map(|_| Vec2::new(rng.range(0.5, 3.5), rng.range(0.6, w.width_m - 0.6)))
        .collect();
    separate(pos.iter_mut(), p.min_dist_m);
    let mut vel: Vec<Vec2> = vec![Vec2::new(p.speed_mps, 0.0); n];
    let mut tracks: Vec<Vec<Vec2>> = vec![Vec::with_capacity(frames); n];
    let mut goal_x = w.length_m - 1.0;
    for _ in 0..frames {
        let centre = pos.iter().copied().sum::<Vec2>() / n as f64;
        if (goal_x - centre.x).abs() < 2.0 {
            goal_x = if goal_x > w.length_m / 2.0 {
                1.0
            } else {
                w.length_m - 1.0
            };
        }
        let mut acc = vec![Vec2::ZERO; n];
        for i in 0..n {
            let (mut sep, mut ali, mut coh) = (Vec2::ZERO, Vec2::ZERO, Vec2::ZERO);
            let (mut na, mut nc) = (0.0, 0.0);
            for j in 0..n {
                if i == j {
                    continue;
                }
                let d = pos[i] - pos[j];
                let dist = d.length().max(1e-6);
                if dist < p.separation_m {
                    sep += d / dist * (p.separation_m - dist) / p.separation_m;
                }
                if dist < p.alignment_m {
                    ali += vel[j];
                    na += 1.0;
                }
                if dist < p.cohesion_m {
                    coh += pos[j];
                    nc += 1.0;
                }
            }
            let mut a = sep * p.w_separation;
            if na > 0.0 {
                a += (ali / na - vel[i]) * p.w_alignment;
            }
            if nc > 0.0 {
                a += (coh / nc - pos[i]) * p.w_cohesion;
            }
            // The whole flock also keeps together around its centre.
            a += (centre - pos[i]) * 0.15;
            let goal = Vec2::new(goal_x, pos[i].y.clamp(0.8, w.width_m - 0.8));
            let desired = (goal - pos[i]).try_normalize().unwrap_or(Vec2::X) * p.speed_mps;
            a += (desired - vel[i]) * p.w_goal;
            // Walls.
            a.y += 3.0 * ((0.3 - pos[i].y) / 0.15).exp()
                - 3.0 * ((0.3 - (w.width_m - pos[i].y)) / 0.15).exp();
            acc[i] = a;
        }
        for i in 0..n {
            vel[i] += acc[i] * dt;
            if vel[i].length() > p.max_speed_mps {
                vel[i] = vel[i].normalize() * p.max_speed_mps;
            }
            pos[i] += vel[i] * dt;
            pos[i].y = pos[i].y.clamp(0.25, w.width_m - 0.25);
        }
        separate(pos.iter_mut(), p.min_dist_m);
        for i in 0..n {
            tracks[i].push(quantise(pos[i]));
        }
    }
    let mut scene = Scene::new("flock", p.fps);
    scene.people = tracks
        .into_iter()
        .enumerate()
        .map(|(i, positions)| Track {
            id: format!("f{:03}", i + 1),
            start_frame: 0,
            tags: vec![0; positions.len()],
            positions,
            gaze_deg: None,
        })
        .collect();
    scene.groups = vec![scene.people.iter().map(|t| t.id.clone()).collect()];
    scene.pois = w.pois();
    scene.canonicalize();
    scene
}
