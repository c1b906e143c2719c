//! The cell grid of the stimuli maps over the region's bounding rectangle.

use crowdfit_traj::Vec2;
use serde::{Deserialize, Serialize};

/// A regular grid over the rectangle `[-half_x, half_x] × [-half_y, half_y]` of the local
/// frame, row-major with row 0 at y = -half_y.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct CellGrid {
    pub cells_x: u32,
    pub cells_y: u32,
    pub half_x_m: f64,
    pub half_y_m: f64,
}

impl CellGrid {
    pub fn len(&self) -> usize {
        self.cells_x as usize * self.cells_y as usize
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Index of the cell holding local point `l`, if inside the rectangle.
    pub fn cell_of(&self, l: Vec2) -> Option<usize> {
        let u = (l.x + self.half_x_m) / (2.0 * self.half_x_m);
        let v = (l.y + self.half_y_m) / (2.0 * self.half_y_m);
        if !(0.0..=1.0).contains(&u) || !(0.0..=1.0).contains(&v) {
            return None;
        }
        let cx = ((u * self.cells_x as f64) as u32).min(self.cells_x - 1);
        let cy = ((v * self.cells_y as f64) as u32).min(self.cells_y - 1);
        Some(cy as usize * self.cells_x as usize + cx as usize)
    }

    /// Centre of cell `i`.
    pub fn centre(&self, i: usize) -> Vec2 {
        let cx = (i % self.cells_x as usize) as f64;
        let cy = (i / self.cells_x as usize) as f64;
        Vec2::new(
            -self.half_x_m + (cx + 0.5) * 2.0 * self.half_x_m / self.cells_x as f64,
            -self.half_y_m + (cy + 0.5) * 2.0 * self.half_y_m / self.cells_y as f64,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cell_round_trip() {
        let g = CellGrid {
            cells_x: 200,
            cells_y: 400,
            half_x_m: 1.75,
            half_y_m: 3.5,
        };
        let i = g.cell_of(Vec2::new(-0.8, 0.1)).unwrap();
        let c = g.centre(i);
        assert!((c.x + 0.8).abs() < 0.01 && (c.y - 0.1).abs() < 0.01);
        assert_eq!(g.cell_of(Vec2::new(1.75, 3.5)), Some(g.len() - 1));
        assert_eq!(g.cell_of(Vec2::new(1.8, 0.0)), None);
    }
}
