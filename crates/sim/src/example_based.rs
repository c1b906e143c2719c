//! An example-based crowd (after Lerner, Chrysanthou and Lischinski 2007, "Crowds by
//! Example"): each agent finds the stored example whose stimuli best match its own — with
//! the same configurations and similarity as the fitter — and moves as that example's
//! person moved next.

use std::num::NonZero;

use crate::{World, separate};
use crowdfit_cluster::{
    Kernel, Prepared, Query, Scoring, SimParams, Topology, descriptor, similarity,
};
use crowdfit_extract::{Config, ExtractParams, StimKind, Trajectory, build_config, extract};
use crowdfit_traj::{Grid, LocalFrame, NEIGHBOUR_CELL_M, NONE, Scene, Track, Vec2, unit_from_bits};
use kiddo::{ImmutableKdTree, SquaredEuclidean};
use rand_chacha::ChaCha8Rng;
use rand_core::{Rng, SeedableRng};

/// Parameters of the example-based crowd.
#[derive(Debug, Clone)]
pub struct ExampleCrowdParams {
    pub seconds: f64,
    pub fps: f64,
    pub world: World,
    /// People arriving per second and share of arriving parties that are pairs.
    pub arrivals_per_s: f64,
    pub group_share: f64,
    pub max_people: usize,
    /// Examples compared per agent and frame (nearest by descriptor).
    pub candidates: usize,
}

impl Default for ExampleCrowdParams {
    fn default() -> Self {
        Self {
            seconds: 120.0,
            fps: 25.0,
            world: World::default(),
            arrivals_per_s: 0.3,
            group_share: 0.45,
            max_people: 18,
            candidates: 16,
        }
    }
}

/// Why an example-based crowd cannot be made.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ExampleCrowdError {
    /// The source scenes have no track long enough to give an example.
    #[error("the source scenes give no examples (tracks shorter than {min_frames} frames?)")]
    NoExamples {
        /// Frames an example needs: history δ + horizon Δ + 1.
        min_frames: u32,
    },
    /// Extracting the examples failed.
    #[error(transparent)]
    Extract(#[from] crowdfit_extract::Error),
    /// The example index could not be built.
    #[error("building the example index: {0}")]
    Index(String),
}

struct Stored {
    config: Config,
    /// Displacement to the next frame, in the subject's local frame.
    step: Vec2,
}

struct Hist<'a>(&'a [Vec2]);

impl Trajectory for Hist<'_> {
    fn at(&self, back: u32) -> (Vec2, u16) {
        let i = self.0.len().saturating_sub(1 + back as usize);
        (self.0[i], NONE)
    }
}

struct Agent {
    track: usize,
    hist: Vec<Vec2>,
    heading: Option<Vec2>,
    dir: f64,
}

/// Simulates the crowd from the examples of `sources`.
pub fn generate(
    sources: &[&Scene],
    p: &ExampleCrowdParams,
    seed: u64,
) -> Result<Scene, ExampleCrowdError> {
    let xp = ExtractParams::default();
    let ex = extract(sources, &xp)?;
    let mut stored = Vec::new();
    for e in &ex.examples {
        let t = &sources[e.scene as usize].people[e.track as usize];
        let k = (e.frame - t.start_frame) as usize;
        let heads = xp
            .heading
            .track(&t.positions[..=k], sources[e.scene as usize].fps);
        let frame = LocalFrame::new(t.positions[k], heads[k]);
        let step = frame.local_from_world(t.positions[k + 1]);
        stored.push(Stored {
            config: e.config.clone(),
            step,
        });
    }
    if stored.is_empty() {
        return Err(ExampleCrowdError::NoExamples {
            min_frames: xp.history_frames + xp.delta_frames + 1,
        });
    }
    let points: Vec<[f64; 6]> = stored
        .iter()
        .enumerate()
        .map(|(i, s)| descriptor(&s.config, i as f64 * 1e-9))
        .collect();
    let tree: ImmutableKdTree<f64, 6> = ImmutableKdTree::new_from_slice(&points)
        .map_err(|e| ExampleCrowdError::Index(format!("{e:?}")))?;
    let simp = SimParams::defaults(xp.samples());
    let topo = Topology::from_edges(1, []);
    let sc = Scoring {
        sim: &simp,
        topology: &topo,
        kernel: Kernel::default(),
    };
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut u = move || unit_from_bits(rng.next_u64());
    let w = &p.world;
    let frames = (p.seconds * p.fps).round() as i64;
    let mut tracks: Vec<Track> = Vec::new();
    let mut groups: Vec<Vec<String>> = Vec::new();
    let mut agents: Vec<Agent> = Vec::new();
    let mut next = 0.0;
    let want = NonZero::new(p.candidates.max(1)).unwrap_or(NonZero::<usize>::MIN);
    let mut cfg = Config::default();
    let mut inc = Vec::new();
    let mut near = Vec::new();
    let mut pq = Prepared::default();
    let pois = w.pois();
    for f in 0..frames {
        while f as f64 >= next {
            next += -(1.0 - u()).ln() / p.arrivals_per_s * p.fps;
            let size = if u() < p.group_share { 2 } else { 1 };
            if agents.len() + size > p.max_people {
                continue;
            }
            let dir = if u() < 0.5 { 1.0 } else { -1.0 };
            let lane = 0.8 + u() * (w.width_m - 2.0);
            let x0 = if dir > 0.0 { -1.0 } else { w.length_m + 1.0 };
            let mut members = Vec::new();
            for m in 0..size {
                let pos = Vec2::new(x0, lane + 0.75 * m as f64);
                let hist: Vec<Vec2> = (0..=xp.history_frames as i64)
                    .rev()
                    .map(|b| pos - Vec2::new(dir * 1.3 * b as f64 / p.fps, 0.0))
                    .collect();
                let id = format!("e{:04}", tracks.len() + 1);
                members.push(id.clone());
                agents.push(Agent {
                    track: tracks.len(),
                    hist,
                    heading: Some(Vec2::new(dir, 0.0)),
                    dir,
                });
                tracks.push(Track {
                    id,
                    start_frame: f,
                    positions: Vec::new(),
                    tags: Vec::new(),
                    gaze_deg: None,
                });
            }
            if members.len() > 1 {
                groups.push(members);
            }
        }
        let now: Vec<Vec2> = agents
            .iter()
            .map(|a| *a.hist.last().unwrap_or(&Vec2::ZERO))
            .collect();
        let grid = Grid::new(NEIGHBOUR_CELL_M, now.iter().copied());
        let mut moves = Vec::with_capacity(agents.len());
        for (i, a) in agents.iter().enumerate() {
            let frame = LocalFrame::new(now[i], a.heading.unwrap_or(Vec2::new(a.dir, 0.0)));
            grid.near(now[i], xp.region.bound_m(), &mut near);
            let others = near
                .iter()
                .map(|&j| j as usize)
                .filter(|&j| j != i)
                .map(|j| (StimKind::Person, Hist(&agents[j].hist)));
            let poi_trajs: Vec<Vec<Vec2>> = pois.iter().map(|q| vec![q.pos]).collect();
            let ps = poi_trajs.iter().map(|v| (StimKind::Poi, Hist(v)));
            build_config(
                &xp,
                &frame,
                &Hist(&a.hist),
                others.chain(ps),
                &mut cfg,
                &mut inc,
            );
            let e = 1.0 / (cfg.stimuli() + 1) as f64;
            pq.reset(&simp, &cfg, &vec![e; cfg.stimuli() + 1]);
            let best = tree
                .query(&descriptor(&cfg, 0.0))
                .nearest_n::<SquaredEuclidean<f64>>(want)
                .execute()
                .into_iter()
                .map(|nn| nn.item as usize)
                .map(|k| (similarity(&sc, Query::new(&cfg, &pq), &stored[k].config), k))
                .max_by(|a, b| a.0.total_cmp(&b.0).then(b.1.cmp(&a.1)));
            let step = best.map_or(Vec2::new(0.0, 1.3 / p.fps), |(_, k)| stored[k].step);
            // Keep walking toward the far end: an example walking the other way is mirrored.
            let mut d = frame.world_from_local(step) - frame.origin;
            if d.x * a.dir < 0.0 {
                d.x = -d.x;
            }
            moves.push(d);
        }
        let mut next_pos: Vec<Vec2> = now.iter().zip(&moves).map(|(p0, d)| *p0 + *d).collect();
        for q in next_pos.iter_mut() {
            q.y = q.y.clamp(0.3, w.width_m - 0.3);
        }
        // No one inside another.
        separate(next_pos.iter_mut(), 0.45);
        let mut k = 0;
        while k < agents.len() {
            let a = &mut agents[k];
            let np = next_pos[k];
            a.hist.push(np);
            if a.hist.len() > xp.history_frames as usize + 1 {
                a.hist.remove(0);
            }
            a.heading = xp.heading.step(&a.hist, p.fps, a.heading);
            tracks[a.track].positions.push(Vec2::new(
                (np.x * 1e4).round() / 1e4,
                (np.y * 1e4).round() / 1e4,
            ));
            if np.x < -1.5 || np.x > w.length_m + 1.5 {
                agents.remove(k);
                next_pos.remove(k);
                continue;
            }
            k += 1;
        }
    }
    let mut scene = Scene::new("example-based", p.fps);
    scene.people = tracks
        .into_iter()
        .filter(|t| t.positions.len() >= 2)
        .map(|mut t| {
            t.tags = vec![NONE; t.positions.len()];
            t
        })
        .collect();
    let kept: std::collections::BTreeSet<&str> =
        scene.people.iter().map(|t| t.id.as_str()).collect();
    scene.groups = groups
        .into_iter()
        .map(|g| {
            g.into_iter()
                .filter(|id| kept.contains(id.as_str()))
                .collect::<Vec<_>>()
        })
        .filter(|g| g.len() >= 2)
        .collect();
    scene.pois = pois;
    scene.canonicalize();
    Ok(scene)
}
