//! The built-in annotated store-front scene: people walking both ways along a sidewalk in
//! front of a shop window, alone or in groups of 2-4 side by side, tagged by the behaviour
//! model of [`BehaviourParams`].

use crowdfit_traj::{Scene, Track, Vec2};

use crate::Rng;
pub use crate::annotate::{BehaviourParams, Rule, side};
use crate::steer::{Forces, Walker, step};
use crate::world::{World, quantise};

/// Parameters of the store-front scene.
#[derive(Debug, Clone, PartialEq)]
pub struct StorefrontParams {
    pub seconds: f64,
    pub fps: f64,
    pub world: World,
    /// People arriving per second (both ends together).
    pub arrivals_per_s: f64,
    /// At most this many people at once; arrivals beyond it wait.
    pub max_people: usize,
    /// Share of arriving parties that are groups of 2-4.
    pub group_share: f64,
    /// Walking speed: mean and standard deviation, m/s.
    pub speed_mean_mps: f64,
    pub speed_sd_mps: f64,
    /// Lateral spacing of group members walking abreast, m.
    pub abreast_m: f64,
    pub behaviour: BehaviourParams,
}

impl Default for StorefrontParams {
    fn default() -> Self {
        Self {
            seconds: 300.0,
            fps: 25.0,
            world: World::default(),
            arrivals_per_s: 0.24,
            max_people: 18,
            group_share: 0.45,
            speed_mean_mps: 1.3,
            speed_sd_mps: 0.12,
            abreast_m: 0.75,
            behaviour: BehaviourParams::default(),
        }
    }
}

/// A generated scene with the target of every tag (track or POI id), per track and frame.
#[derive(Debug, Clone)]
pub struct Generated {
    pub scene: Scene,
    pub targets: Vec<Vec<Option<String>>>,
}

/// Group sizes 2, 3, 4 with these weights.
const GROUP_SIZES: [(usize, f64); 3] = [(2, 0.6), (3, 0.3), (4, 0.1)];

/// Generates the store-front scene.
pub fn generate(p: &StorefrontParams, seed: u64) -> Generated {
    let mut rng = Rng::new(seed);
    let (tracks, parties, frames) = walk(p, &mut rng);
    finish(
        tracks,
        parties,
        p.fps,
        &p.world,
        frames,
        &mut rng,
        |scene, rng| crate::annotate::annotate(scene, &p.behaviour, rng),
    )
}

/// The walking part of the scene: tracks (from before frame 0, for a warm start), the
/// parties as track indices, and the number of frames.
pub(crate) fn walk(p: &StorefrontParams, rng: &mut Rng) -> (Vec<Track>, Vec<Vec<usize>>, i64) {
    let w = &p.world;
    let frames = (p.seconds * p.fps).round() as i64;
    let dt = 1.0 / p.fps;
    let forces = Forces::default();
    let mean_party = (1.0 - p.group_share)
        + p.group_share * GROUP_SIZES.iter().map(|&(s, q)| s as f64 * q).sum::<f64>();
    let party_rate = p.arrivals_per_s / mean_party;

    let mut walkers: Vec<Walker> = Vec::new();
    let mut ids: Vec<usize> = Vec::new(); // track index per walker
    let mut tracks: Vec<Track> = Vec::new();
    let mut parties: Vec<Vec<usize>> = Vec::new(); // track indices per party
    let mut next_arrival = rng.exponential(1.0 / party_rate) * p.fps * 0.3;
    // Warm start: the sidewalk is not empty at frame 0.
    let warm = (w.length_m / p.speed_mean_mps * p.fps) as i64;
    for f in -warm..frames {
        // Arrivals.
        while (f + warm) as f64 >= next_arrival {
            next_arrival += rng.exponential(1.0 / party_rate) * p.fps;
            let size = if rng.chance(p.group_share) {
                let mut u = rng.f64();
                GROUP_SIZES
                    .iter()
                    .find(|&&(_, q)| {
                        u -= q;
                        u < 0.0
                    })
                    .map_or(2, |&(s, _)| s)
            } else {
                1
            };
            if walkers.len() + size > p.max_people {
                continue;
            }
            let dir = if rng.chance(0.5) { 1.0 } else { -1.0 };
            let half = 0.5 * (size as f64 - 1.0) * p.abreast_m;
            let lane = rng.range(0.5 + half, w.width_m - 0.4 - half);
            let x0 = if dir > 0.0 { -1.0 } else { w.length_m + 1.0 };
            let v0 = (p.speed_mean_mps + p.speed_sd_mps * rng.normal()).clamp(0.9, 1.7);
            let party = parties.len();
            let mut members = Vec::new();
            for m in 0..size {
                let y = lane - half + m as f64 * p.abreast_m;
                let pos = Vec2::new(x0 - dir * 0.1 * m as f64, y);
                // Do not spawn inside someone.
                if walkers.iter().any(|o| (o.pos - pos).length() < 0.6) {
                    continue;
                }
                walkers.push(Walker {
                    pos,
                    vel: Vec2::new(dir * v0, 0.0),
                    dir,
                    lane_y: y,
                    v0,
                    party,
                });
                ids.push(tracks.len());
                members.push(tracks.len());
                tracks.push(Track {
                    id: format!("p{:04}", tracks.len() + 1),
                    start_frame: f,
                    positions: Vec::new(),
                    tags: Vec::new(),
                    gaze_deg: None,
                });
            }
            parties.push(members);
        }
        let mut party_x = vec![0.0; parties.len()];
        let mut party_n = vec![0.0; parties.len()];
        for wk in &walkers {
            party_x[wk.party] += wk.pos.x;
            party_n[wk.party] += 1.0;
        }
        for (x, n) in party_x.iter_mut().zip(&party_n) {
            if *n > 0.0 {
                *x /= n;
            }
        }
        step(&mut walkers, &party_x, w, &forces, dt);
        // Record and retire.
        let mut k = 0;
        while k < walkers.len() {
            let wk = &walkers[k];
            let t = &mut tracks[ids[k]];
            if wk.pos.x < -1.5 || wk.pos.x > w.length_m + 1.5 {
                walkers.swap_remove(k);
                ids.swap_remove(k);
                continue;
            }
            t.positions.push(quantise(wk.pos));
            k += 1;
        }
    }
    (tracks, parties, frames)
}

/// The target of every tag, per track and frame.
type Targets = Vec<Vec<Option<String>>>;

/// Clips tracks to frames `[0, frames)`, builds the scene and annotates it.
pub(crate) fn finish(
    tracks: Vec<Track>,
    parties: Vec<Vec<usize>>,
    fps: f64,
    world: &World,
    frames: i64,
    rng: &mut Rng,
    annotate: impl FnOnce(&mut Scene, &mut Rng) -> Targets,
) -> Generated {
    let mut scene = Scene::new("storefront", fps);
    let mut keep = vec![None; tracks.len()];
    for (ti, mut t) in tracks.into_iter().enumerate() {
        let lo = (-t.start_frame).max(0) as usize;
        let hi = ((frames - t.start_frame).max(0) as usize).min(t.positions.len());
        if hi <= lo + 1 {
            continue;
        }
        t.positions = t.positions[lo..hi].to_vec();
        t.start_frame = t.start_frame.max(0);
        t.tags = vec![0; t.positions.len()];
        keep[ti] = Some(t.id.clone());
        scene.people.push(t);
    }
    scene.groups = parties
        .iter()
        .map(|m| {
            m.iter()
                .filter_map(|&ti| keep[ti].clone())
                .collect::<Vec<_>>()
        })
        .filter(|g| g.len() >= 2)
        .collect();
    scene.pois = world.pois();
    scene.canonicalize();
    let targets = annotate(&mut scene, rng);
    // Only renumbers actions: the tracks are already in canonical order.
    scene.canonicalize();
    Generated { scene, targets }
}
