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
