//! The shared world of the generators: a sidewalk with window POIs.

use crowdfit_traj::{Poi, Vec2};

/// The shared world of the generators: a straight sidewalk along +x, from x = 0 to
/// `length_m`, between y = 0 (kerb) and y = `width_m` (shop front), with window POIs
/// (dummies behind the glass) at y = `width_m + window_offset_m`.
#[derive(Debug, Clone, PartialEq)]
pub struct World {
    pub length_m: f64,
    pub width_m: f64,
    pub window_offset_m: f64,
    /// x positions of the window POIs.
    pub window_x_m: Vec<f64>,
    /// x positions of stall POIs on the kerb side, at y = −`window_offset_m`.
    pub stall_x_m: Vec<f64>,
}

impl Default for World {
    fn default() -> Self {
        Self {
            length_m: 24.0,
            width_m: 4.0,
            window_offset_m: 0.0,
            window_x_m: vec![7.0, 10.0, 14.0, 17.0],
            stall_x_m: Vec::new(),
        }
    }
}

impl World {
    /// The window POIs, ids `window1`..`windowN`, then the stalls, `stall1`..`stallM`.
    pub fn pois(&self) -> Vec<Poi> {
        let windows = self.window_x_m.iter().enumerate().map(|(i, &x)| Poi {
            id: format!("window{}", i + 1),
            pos: Vec2::new(x, self.width_m + self.window_offset_m),
        });
        let stalls = self.stall_x_m.iter().enumerate().map(|(i, &x)| Poi {
            id: format!("stall{}", i + 1),
            pos: Vec2::new(x, -self.window_offset_m),
        });
        windows.chain(stalls).collect()
    }
}

/// Rounds a position to 0.1 mm, so CSV files stay short and exact.
pub(crate) fn quantise(p: Vec2) -> Vec2 {
    Vec2::new((p.x * 1e4).round() / 1e4, (p.y * 1e4).round() / 1e4)
}

/// The crossing crowds stop filling the first frame after this many newcomers in a row
/// found no room (a world too small for the count holds as many as fit).
pub(crate) const MAX_SPAWN_MISSES: u32 = 1000;

/// The range of a crossing pedestrian's preferred speed, m/s.
pub(crate) const MIN_V0_MPS: f64 = 0.9;
pub(crate) const MAX_V0_MPS: f64 = 1.8;

/// A pedestrian crossing the sidewalk, as the crossing crowds (`rules`, `orca`) spawn them.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Crosser {
    pub pos: Vec2,
    /// Walking direction along x: +1 east, -1 west.
    pub dir: f64,
    /// Preferred lane (y) and speed.
    pub lane_y: f64,
    pub v0: f64,
}

/// A newcomer: either direction, a lane away from the edges, a normal preferred speed
/// (clamped to 0.9–1.8 m/s); `anywhere` on the sidewalk (the first frame), else just
/// outside the end it enters from.
pub(crate) fn spawn_crosser(
    rng: &mut crate::Rng,
    w: &World,
    speed_mean_mps: f64,
    speed_sd_mps: f64,
    anywhere: bool,
) -> Crosser {
    let dir = if rng.chance(0.5) { 1.0 } else { -1.0 };
    let y = rng.range(0.5, w.width_m - 0.5);
    let x = if anywhere {
        rng.range(0.0, w.length_m)
    } else if dir > 0.0 {
        -1.0
    } else {
        w.length_m + 1.0
    };
    let v0 = (speed_mean_mps + speed_sd_mps * rng.normal()).clamp(MIN_V0_MPS, MAX_V0_MPS);
    Crosser {
        pos: Vec2::new(x, y),
        dir,
        lane_y: y,
        v0,
    }
}

/// An untagged crowd scene named `name` from recorded tracks: tracks shorter than two
/// frames dropped, every tag `none`, the world's POIs, canonical order.
pub(crate) fn untagged_scene(
    name: &str,
    fps: f64,
    tracks: Vec<crowdfit_traj::Track>,
    w: &World,
) -> crowdfit_traj::Scene {
    let mut scene = crowdfit_traj::Scene::new(name, fps);
    scene.people = tracks
        .into_iter()
        .filter(|t| t.positions.len() >= 2)
        .map(|mut t| {
            t.tags = vec![0; t.positions.len()];
            t
        })
        .collect();
    scene.pois = w.pois();
    scene.canonicalize();
    scene
}
