//! A crowd walking by ORCA (optimal reciprocal collision avoidance, van den Berg, Guy, Lin
//! and Manocha 2011) through the `dodgy_2d` crate, the implementation Bevy games use: the
//! same world, turnover and flags as [`crate::rules`], with velocity obstacles in place of
//! social forces. Pedestrians cross the sidewalk in both directions; whoever leaves is
//! replaced by a newcomer, so the count stays at `agents`.
//!
//! [`OrcaCrowd`] steps live (the bench steps it frame by frame beside the fitter, as a game
//! would); [`generate`] records it as a scene.

use std::borrow::Cow;
use std::collections::HashMap;

use crowdfit_traj::{Grid, NEIGHBOUR_CELL_M, Scene, Track, Vec2};
use dodgy_2d::{Agent, AvoidanceOptions, Obstacle};
use rayon::prelude::*;

use crate::Rng;
use crate::world::{MAX_SPAWN_MISSES, MAX_V0_MPS, World, quantise, spawn_crosser, untagged_scene};

/// The most newcomers of a frame the neighbour search scans on top of the grid of those
/// there before; with more (the first frame) it indexes everyone again.
const NEWCOMERS_SCANNED: usize = 64;

/// A walker avoiding others may speed up to this times its preferred speed.
const MAX_SPEED_FACTOR: f64 = 1.3;

/// Parameters of the ORCA crowd.
#[derive(Debug, Clone, PartialEq)]
pub struct OrcaParams {
    pub seconds: f64,
    pub fps: f64,
    pub world: World,
    pub agents: usize,
    pub speed_mean_mps: f64,
    pub speed_sd_mps: f64,
    /// Body radius, m (two bodies keep their centres `2 × radius` apart).
    pub radius_m: f64,
    /// Neighbours within this distance are avoided, m.
    pub neighbour_m: f64,
    /// At most this many nearest neighbours are avoided (RVO2's `maxNeighbors`).
    pub max_neighbours: usize,
    /// How far ahead collisions with people are foreseen, s.
    pub time_horizon_s: f64,
    /// How far ahead collisions with the walls are foreseen, s.
    pub wall_time_horizon_s: f64,
}

/// The defaults of the ORCA agent are Menge's for pedestrians (its `BaseAgent` and ORCA
/// agent: radius 0.19 m, neighbours within 5 m, at most 10 of them, time horizons 2.5 s
/// for people and 0.15 s for walls); speeds and the world are those of [`crate::rules`].
impl Default for OrcaParams {
    fn default() -> Self {
        // The same crossing crowd as the rules': its length, rate, world, count and speeds.
        let r = crate::rules::RulesParams::default();
        Self {
            seconds: r.seconds,
            fps: r.fps,
            world: r.world,
            agents: r.agents,
            speed_mean_mps: r.speed_mean_mps,
            speed_sd_mps: r.speed_sd_mps,
            radius_m: 0.19,
            neighbour_m: 5.0,
            max_neighbours: 10,
            time_horizon_s: 2.5,
            wall_time_horizon_s: 0.15,
        }
    }
}

/// One pedestrian of the crowd.
#[derive(Debug, Clone)]
struct Walker {
    /// Its number, from 1 in order of arrival.
    number: u64,
    pos: Vec2,
    vel: Vec2,
    /// Walking direction along x: +1 east, -1 west.
    dir: f64,
    lane_y: f64,
    v0: f64,
    /// What the host scales its preferred speed by (1: as it would walk; set by
    /// [`OrcaCrowd::set_speed_factor`], for a behaviour that slows it).
    factor: f64,
}

/// A worker's reused lists: cells' items, nearest (distance, index), their agents, the
/// walls within reach.
type Buffers<'a> = (
    Vec<u32>,
    Vec<(f64, u32)>,
    Vec<Cow<'a, Agent>>,
    Vec<Cow<'a, Obstacle>>,
);

/// An ORCA crowd stepped frame by frame.
#[derive(Debug)]
pub struct OrcaCrowd {
    p: OrcaParams,
    rng: Rng,
    walkers: Vec<Walker>,
    arrived: u64,
    frame: i64,
    walls: [Obstacle; 2],
}

impl OrcaCrowd {
    /// A crowd of `p.agents` spread over the sidewalk, before its first frame.
    pub fn new(p: &OrcaParams, seed: u64) -> Self {
        let w = &p.world;
        let (l, y1) = (w.length_m as f32 + 5.0, w.width_m as f32);
        let v = |x: f32, y: f32| dodgy_2d::Vec2::new(x, y);
        // Open obstacles are solid on their left: the kerb (y < 0) and the shop front
        // (y > width).
        let walls = [
            Obstacle::Open {
                vertices: vec![v(l, 0.0), v(-5.0, 0.0)],
            },
            Obstacle::Open {
                vertices: vec![v(-5.0, y1), v(l, y1)],
            },
        ];
        Self {
            p: p.clone(),
            rng: Rng::new(seed),
            walkers: Vec::new(),
            arrived: 0,
            frame: -1,
            walls,
        }
    }

    /// Everyone on the sidewalk after the last step: (number, position), in arrival order
    /// of those still there.
    pub fn people(&self) -> impl ExactSizeIterator<Item = (u64, Vec2)> + '_ {
        self.walkers.iter().map(|w| (w.number, w.pos))
    }

    /// Scales walker `number`'s preferred speed by `factor` (clamped to [0, 2]; not
    /// finite: 1) from the next step on, until set again: how a behaviour layer closes
    /// the loop on walking (`crowdfit simulate orca --behaviour`). Nobody of that number:
    /// nothing.
    pub fn set_speed_factor(&mut self, number: u64, factor: f64) {
        let f = if factor.is_finite() {
            factor.clamp(0.0, 2.0)
        } else {
            1.0
        };
        if let Ok(k) = self.walkers.binary_search_by_key(&number, |w| w.number) {
            self.walkers[k].factor = f;
        }
    }

    /// How many are on the sidewalk.
    pub fn len(&self) -> usize {
        self.walkers.len()
    }

    /// True when nobody is on the sidewalk.
    pub fn is_empty(&self) -> bool {
        self.walkers.is_empty()
    }

    /// One frame: newcomers fill the count, every pedestrian takes the ORCA velocity
    /// closest to its preferred one (computed in parallel, each from the frame before, so
    /// the result does not depend on the thread count), moves, and those past either end
    /// leave.
    pub fn step(&mut self) {
        self.frame += 1;
        // One neighbour grid a frame: of those already here, for the newcomers' spawn
        // check and then the neighbour search, which scans a frame's few newcomers on top.
        let here = Grid::new(NEIGHBOUR_CELL_M, self.walkers.iter().map(|w| w.pos));
        let old = self.walkers.len();
        self.fill(&here);
        // (On the first frame everyone is new: the grid is built again, of everyone.)
        let (grid, covered) = if self.walkers.len() - old > NEWCOMERS_SCANNED {
            let all = Grid::new(NEIGHBOUR_CELL_M, self.walkers.iter().map(|w| w.pos));
            (all, self.walkers.len())
        } else {
            (here, old)
        };
        let dt = 1.0 / self.p.fps;
        let vel = self.velocities(dt, &grid, covered);
        let w = &self.p.world;
        let r = self.p.radius_m;
        for (wk, v) in self.walkers.iter_mut().zip(vel) {
            wk.vel = v;
            wk.pos += v * dt;
            wk.pos.y = wk.pos.y.clamp(r, (w.width_m - r).max(r));
        }
        let len = w.length_m;
        self.walkers
            .retain(|wk| wk.pos.x >= -1.5 && wk.pos.x <= len + 1.5);
    }

    /// Spawns newcomers (as [`crate::rules`] does: anywhere on the first frame, at either
    /// end later, none closer than 0.8 m to another; on the first frame, until
    /// [`MAX_SPAWN_MISSES`] tries in a row find no room, so a world too small for the
    /// count holds as many as fit).
    /// `here` indexes the walkers there before (a hash map of everyone rebuilt each frame
    /// cost a quarter of the step at 100,000 agents); newcomers of this frame (all of them
    /// on the first) are kept in cells of CLEAR_M.
    fn fill(&mut self, here: &Grid) {
        const CLEAR_M: f64 = 0.8;
        if self.walkers.len() >= self.p.agents {
            return;
        }
        let mut near = Vec::new();
        let cell = |p: Vec2| {
            (
                (p.x / CLEAR_M).floor() as i64,
                (p.y / CLEAR_M).floor() as i64,
            )
        };
        let mut cells: HashMap<(i64, i64), Vec<Vec2>> = HashMap::new();
        let first = self.frame == 0;
        let mut misses = 0;
        while self.walkers.len() < self.p.agents {
            let wk = self.spawn(first);
            here.near(wk.pos, CLEAR_M, &mut near);
            let (cx, cy) = cell(wk.pos);
            let crowded = near
                .iter()
                .any(|&j| (self.walkers[j as usize].pos - wk.pos).length() < CLEAR_M)
                || (cx - 1..=cx + 1).any(|x| {
                    (cy - 1..=cy + 1).any(|y| {
                        cells
                            .get(&(x, y))
                            .is_some_and(|ps| ps.iter().any(|&o| (o - wk.pos).length() < CLEAR_M))
                    })
                });
            if crowded {
                misses += 1;
                if first && misses < MAX_SPAWN_MISSES {
                    continue;
                }
                break;
            }
            misses = 0;
            cells.entry((cx, cy)).or_default().push(wk.pos);
            self.arrived += 1;
            self.walkers.push(Walker {
                number: self.arrived,
                ..wk
            });
        }
    }

    fn spawn(&mut self, anywhere: bool) -> Walker {
        let p = &self.p;
        let c = spawn_crosser(
            &mut self.rng,
            &p.world,
            p.speed_mean_mps,
            p.speed_sd_mps,
            anywhere,
        );
        Walker {
            number: 0,
            pos: c.pos,
            vel: Vec2::new(c.dir * c.v0, 0.0),
            dir: c.dir,
            lane_y: c.lane_y,
            v0: c.v0,
            factor: 1.0,
        }
    }

    /// Every walker's new velocity. `grid` indexes the walkers before `covered`; those
    /// after it (this frame's newcomers) are scanned.
    fn velocities(&self, dt: f64, grid: &Grid, covered: usize) -> Vec<Vec2> {
        let p = &self.p;
        let f32v = |v: Vec2| dodgy_2d::Vec2::new(v.x as f32, v.y as f32);
        let agents: Vec<Agent> = self
            .walkers
            .iter()
            .map(|w| Agent {
                position: f32v(w.pos),
                velocity: f32v(w.vel),
                radius: p.radius_m as f32,
                avoidance_responsibility: 1.0,
            })
            .collect();
        let options = AvoidanceOptions {
            obstacle_margin: p.radius_m as f32,
            time_horizon: p.time_horizon_s as f32,
            obstacle_time_horizon: p.wall_time_horizon_s as f32,
        };
        let width = p.world.width_m;
        // A wall is avoided when it is within reach in its time horizon (as RVO2 picks
        // obstacle neighbours), at the fastest walker's top speed.
        let wall_reach = p.wall_time_horizon_s * MAX_SPEED_FACTOR * MAX_V0_MPS + p.radius_m;
        (0..self.walkers.len())
            .into_par_iter()
            .map_init(
                || (Vec::new(), Vec::new(), Vec::new(), Vec::new()),
                |(near, nearest, neighbours, walls): &mut Buffers<'_>, i| {
                    let w = &self.walkers[i];
                    grid.near(w.pos, p.neighbour_m, near);
                    // In increasing index, as the grid gives its own.
                    near.extend(covered as u32..self.walkers.len() as u32);
                    nearest.clear();
                    for &j in near.iter() {
                        let d = (self.walkers[j as usize].pos - w.pos).length();
                        // (Someone at the very same point gives no direction to avoid.)
                        if j as usize != i && d <= p.neighbour_m && d > 1e-6 {
                            nearest.push((d, j));
                        }
                    }
                    if nearest.len() > p.max_neighbours {
                        nearest.select_nth_unstable_by(p.max_neighbours, |a, b| {
                            a.0.total_cmp(&b.0).then(a.1.cmp(&b.1))
                        });
                        nearest.truncate(p.max_neighbours);
                    }
                    neighbours.clear();
                    neighbours.extend(
                        nearest
                            .iter()
                            .map(|&(_, j)| Cow::Borrowed(&agents[j as usize])),
                    );
                    walls.clear();
                    walls.extend(
                        self.walls
                            .iter()
                            .zip([w.pos.y, width - w.pos.y])
                            .filter(|&(_, gap)| gap < wall_reach)
                            .map(|(o, _)| Cow::Borrowed(o)),
                    );
                    // (× 1.0 unless a behaviour slows the walker: the same bits then.)
                    let v0 = w.v0 * w.factor;
                    let mut pref = Vec2::new(w.dir * v0, 0.5 * (w.lane_y - w.pos.y));
                    if pref.length() > v0 {
                        pref = pref.normalize_or_zero() * v0;
                    }
                    let v = agents[i].compute_avoiding_velocity(
                        neighbours,
                        walls,
                        f32v(pref),
                        (MAX_SPEED_FACTOR * v0) as f32,
                        dt as f32,
                        &options,
                    );
                    let v = Vec2::new(f64::from(v.x), f64::from(v.y));
                    if v.is_finite() { v } else { Vec2::ZERO }
                },
            )
            .collect()
    }
}

/// Generates the crowd as a scene: tracks `o0001`, `o0002`, … in order of arrival, with
/// the world's POIs. Nobody is in a group.
pub fn generate(p: &OrcaParams, seed: u64) -> Scene {
    generate_with(p, seed, |_, _| {})
}

/// The track id of walker `number` in the scene [`generate`] writes (`o0001`, ...).
pub fn walker_id(number: u64) -> String {
    format!("o{number:04}")
}

/// The walker number of a track id [`walker_id`] made.
pub fn walker_number(id: &str) -> Option<u64> {
    id.strip_prefix('o')?.parse().ok()
}

/// [`generate`], calling `after_step(frame, crowd)` after every frame's step: a host
/// reads where everyone is and may change how they walk next
/// ([`OrcaCrowd::set_speed_factor`]).
pub fn generate_with(
    p: &OrcaParams,
    seed: u64,
    mut after_step: impl FnMut(i64, &mut OrcaCrowd),
) -> Scene {
    let frames = (p.seconds * p.fps).round().max(1.0) as i64;
    let mut crowd = OrcaCrowd::new(p, seed);
    let mut tracks: Vec<Track> = Vec::new();
    for f in 0..frames {
        crowd.step();
        after_step(f, &mut crowd);
        for (n, pos) in crowd.people() {
            let k = (n - 1) as usize;
            if k == tracks.len() {
                tracks.push(Track {
                    id: walker_id(n),
                    start_frame: f,
                    positions: Vec::new(),
                    tags: Vec::new(),
                    gaze_deg: None,
                });
            }
            tracks[k].positions.push(quantise(pos));
        }
    }
    untagged_scene("orca", p.fps, tracks, &p.world)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn small(agents: usize, seconds: f64) -> OrcaParams {
        OrcaParams {
            seconds,
            agents,
            ..OrcaParams::default()
        }
    }

    #[test]
    fn the_crowd_turns_over_and_keeps_its_count() {
        let s = generate(&small(20, 60.0), 3);
        assert!(s.people.len() > 40, "{} people", s.people.len());
        let (f0, f1) = s.frame_range();
        for f in (f0..f1).step_by(100) {
            let here = s.people.iter().filter(|t| t.index_of(f).is_some()).count();
            assert!((15..=20).contains(&here), "{here} at frame {f}");
        }
        assert_eq!(s.pois.len(), 4);
    }

    /// Pairs present together, and those whose centres are under 0.3 m apart (bodies of
    /// 0.19 m radius, 0.38 m apart when touching, walking through each other).
    fn overlaps(s: &Scene) -> (u64, u64) {
        let (f0, f1) = s.frame_range();
        let (mut pairs, mut close) = (0, 0);
        for f in f0..f1 {
            let here: Vec<Vec2> = s
                .people
                .iter()
                .filter_map(|t| t.index_of(f).map(|k| t.positions[k]))
                .collect();
            for a in 0..here.len() {
                for b in a + 1..here.len() {
                    pairs += 1;
                    close += u64::from((here[a] - here[b]).length() < 0.3);
                }
            }
        }
        (pairs, close)
    }

    #[test]
    fn orca_keeps_people_apart_and_walking() {
        let p = small(30, 40.0);
        let s = generate(&p, 5);
        let (pairs, close) = overlaps(&s);
        assert!((close as f64) < 1e-3 * pairs as f64, "{close} of {pairs}");
        // Without avoidance (no neighbours considered) people walk through each other.
        let blind = generate(
            &OrcaParams {
                max_neighbours: 0,
                ..p
            },
            5,
        );
        let (pairs_b, close_b) = overlaps(&blind);
        assert!(
            close_b > 10 * close.max(1),
            "{close_b} of {pairs_b} against {close}"
        );
        // Walkers keep moving: the median speed is near the preferred 1.3 m/s.
        let mut speeds: Vec<f64> = s.frame_speeds().collect();
        speeds.sort_by(f64::total_cmp);
        let median = speeds[speeds.len() / 2];
        assert!((0.9..1.6).contains(&median), "median speed {median}");
    }

    /// A roomy world (12 m² a person, as the bench's large area) takes the whole count on
    /// the first frame; a world too small holds as many as fit.
    #[test]
    fn the_first_frame_fills_a_roomy_world_and_stops_in_a_small_one() {
        let roomy = |agents: usize| {
            let side = (agents as f64 * 12.0).sqrt();
            OrcaParams {
                agents,
                world: World {
                    length_m: side * 2.0,
                    width_m: side / 2.0,
                    window_x_m: vec![],
                    ..World::default()
                },
                ..OrcaParams::default()
            }
        };
        let mut c = OrcaCrowd::new(&roomy(20_000), 1);
        c.step();
        assert_eq!(c.len(), 20_000);
        let small = OrcaParams {
            agents: 5_000,
            world: World {
                length_m: 10.0,
                ..World::default()
            },
            ..OrcaParams::default()
        };
        let mut c = OrcaCrowd::new(&small, 1);
        c.step();
        assert!((20..200).contains(&c.len()), "{}", c.len());
    }

    #[test]
    fn the_same_seed_gives_the_same_crowd_at_any_thread_count() {
        let p = small(40, 20.0);
        let one = rayon::ThreadPoolBuilder::new()
            .num_threads(1)
            .build()
            .unwrap()
            .install(|| generate(&p, 9));
        let four = rayon::ThreadPoolBuilder::new()
            .num_threads(4)
            .build()
            .unwrap()
            .install(|| generate(&p, 9));
        assert_eq!(one, four);
        assert_ne!(generate(&p, 10), one);
    }
}
