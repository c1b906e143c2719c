//! Social-force stepping (Helbing & Molnár 1995) shared by the generators, plus the
//! overlap projection that keeps everyone at least `min_dist_m` apart.

use crowdfit_traj::{Grid, Vec2};

use crate::world::World;

/// One walking agent of a generator.
#[derive(Debug, Clone)]
pub(crate) struct Walker {
    pub pos: Vec2,
    pub vel: Vec2,
    /// Walking direction along x: +1 east, -1 west.
    pub dir: f64,
    /// Preferred lane (y) and speed.
    pub lane_y: f64,
    pub v0: f64,
    /// Index of the walker's party (alone or group) in the generator's list.
    pub party: usize,
}

/// Parameters of the social-force model.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Forces {
    /// Relaxation time toward the desired velocity, s.
    pub tau_s: f64,
    /// Repulsion strength (m/s²) and range (m) between people.
    pub a: f64,
    pub b: f64,
    /// Body radius, m.
    pub radius_m: f64,
    /// Anisotropy: weight of people behind (1 = isotropic).
    pub lambda: f64,
    /// Wall repulsion strength and range.
    pub wall_a: f64,
    pub wall_b: f64,
    /// Hard minimum distance between two people's centres, m.
    pub min_dist_m: f64,
    /// Gain pulling a group member level with its party's centre, 1/s.
    pub group_gain: f64,
    /// Speeds are capped at this factor of the preferred speed.
    pub max_speed_factor: f64,
}

impl Default for Forces {
    fn default() -> Self {
        Self {
            tau_s: 0.5,
            a: 2.0,
            b: 0.3,
            radius_m: 0.25,
            lambda: 0.35,
            wall_a: 3.0,
            wall_b: 0.15,
            min_dist_m: 0.45,
            group_gain: 0.8,
            max_speed_factor: 1.3,
        }
    }
}

/// Advances every walker by `dt`. `party_x` gives the mean x of each party (to keep
/// groups abreast).
pub(crate) fn step(walkers: &mut [Walker], party_x: &[f64], world: &World, f: &Forces, dt: f64) {
    let grid = Grid::new(
        crowdfit_traj::NEIGHBOUR_CELL_M,
        walkers.iter().map(|w| w.pos),
    );
    let mut near = Vec::new();
    let mut acc = vec![Vec2::ZERO; walkers.len()];
    for (i, w) in walkers.iter().enumerate() {
        let mut desired = Vec2::new(w.dir * w.v0, 0.0);
        // Pull level with the party (group members walk side by side).
        desired.x += f.group_gain * (party_x[w.party] - w.pos.x);
        // Drift back to the preferred lane.
        desired.y += 0.5 * (w.lane_y - w.pos.y);
        let mut a = (desired - w.vel) / f.tau_s;
        grid.near(w.pos, 2.0, &mut near);
        for &j in &near {
            let j = j as usize;
            if j == i {
                continue;
            }
            let d = w.pos - walkers[j].pos;
            let dist = d.length().max(1e-6);
            let n = d / dist;
            let e = w.vel.try_normalize().unwrap_or(Vec2::new(w.dir, 0.0));
            let cos = -n.dot(e);
            let aniso = f.lambda + (1.0 - f.lambda) * 0.5 * (1.0 + cos);
            // Party members repel less (they walk close on purpose).
            let scale = if walkers[j].party == w.party {
                0.3
            } else {
                1.0
            };
            a += n * (scale * f.a * ((2.0 * f.radius_m - dist) / f.b).exp() * aniso);
        }
        a.y += f.wall_a * ((f.radius_m - w.pos.y) / f.wall_b).exp();
        a.y -= f.wall_a * ((f.radius_m - (world.width_m - w.pos.y)) / f.wall_b).exp();
        acc[i] = a;
    }
    for (w, a) in walkers.iter_mut().zip(acc) {
        w.vel += a * dt;
        let cap = f.max_speed_factor * w.v0;
        if w.vel.length() > cap {
            w.vel = w.vel.normalize() * cap;
        }
        w.pos += w.vel * dt;
        w.pos.y = w.pos.y.clamp(f.radius_m, world.width_m - f.radius_m);
    }
    separate(walkers.iter_mut().map(|w| &mut w.pos), f.min_dist_m);
}

/// Pushes apart every pair closer than `min_dist` (a few Gauss-Seidel sweeps in a fixed
/// order, so the result is deterministic).
pub fn separate<'a>(points: impl Iterator<Item = &'a mut Vec2>, min_dist: f64) {
    let mut pts: Vec<&mut Vec2> = points.collect();
    for _ in 0..4 {
        let grid = Grid::new(min_dist * 2.0, pts.iter().map(|p| **p));
        let mut near = Vec::new();
        let mut moved = false;
        for i in 0..pts.len() {
            grid.near(*pts[i], min_dist, &mut near);
            for &j in &near {
                let j = j as usize;
                if j <= i {
                    continue;
                }
                let d = *pts[i] - *pts[j];
                let dist = d.length();
                if dist < min_dist {
                    let n = if dist > 1e-9 {
                        d / dist
                    } else {
                        Vec2::new(1.0, 0.0)
                    };
                    let push = n * (0.5 * (min_dist - dist) + 1e-4);
                    *pts[i] += push;
                    *pts[j] -= push;
                    moved = true;
                }
            }
        }
        if !moved {
            break;
        }
    }
}
