//! A uniform-grid neighbour index over points, rebuilt per frame. Used to find the people
//! inside a subject's region of influence without looking at everyone.

use std::collections::HashMap;

use crate::Vec2;

/// Points bucketed by square cells of side `cell_m`.
#[derive(Debug, Clone)]
pub struct Grid {
    cell_m: f64,
    cells: HashMap<(i64, i64), Vec<u32>>,
}

impl Grid {
    /// An index of `points`, item `i` being `points[i]`.
    pub fn new(cell_m: f64, points: impl IntoIterator<Item = Vec2>) -> Self {
        let mut g = Self {
            cell_m: cell_m.max(1e-6),
            cells: HashMap::new(),
        };
        for (i, p) in points.into_iter().enumerate() {
            g.cells.entry(g.key(p)).or_default().push(i as u32);
        }
        g
    }

    fn key(&self, p: Vec2) -> (i64, i64) {
        (
            (p.x / self.cell_m).floor() as i64,
            (p.y / self.cell_m).floor() as i64,
        )
    }

    /// Calls `f` with every item whose cell meets the disc of `radius` around `c`, in
    /// increasing item order (so results never depend on hashing).
    pub fn near(&self, c: Vec2, radius: f64, out: &mut Vec<u32>) {
        out.clear();
        let lo = self.key(c - Vec2::splat(radius));
        let hi = self.key(c + Vec2::splat(radius));
        for x in lo.0..=hi.0 {
            for y in lo.1..=hi.1 {
                if let Some(v) = self.cells.get(&(x, y)) {
                    out.extend_from_slice(v);
                }
            }
        }
        out.sort_unstable();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_all_within_radius_sorted() {
        let pts: Vec<Vec2> = (0..100)
            .map(|i| Vec2::new((i % 10) as f64, (i / 10) as f64))
            .collect();
        let g = Grid::new(1.5, pts.iter().copied());
        let mut out = Vec::new();
        g.near(Vec2::new(4.2, 4.7), 2.0, &mut out);
        let brute: Vec<u32> = (0..100u32)
            .filter(|&i| (pts[i as usize] - Vec2::new(4.2, 4.7)).length() <= 2.0)
            .collect();
        assert!(brute.iter().all(|i| out.contains(i)));
        assert!(out.windows(2).all(|w| w[0] < w[1]));
    }
}
