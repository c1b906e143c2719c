//! A uniform-grid neighbour index over points, rebuilt per frame. Used to find the people
//! inside a subject's region of influence without looking at everyone.

use crate::Vec2;

/// The cell side (metres) of the per-frame neighbour grids of people: about the distance
/// within which people interact, so a region-of-influence query reads a few cells.
pub const NEIGHBOUR_CELL_M: f64 = 2.0;

/// Points bucketed by square cells of side `cell_m`: (cell, item) pairs sorted by cell
/// column, row, then item, so that one column's run of rows is one contiguous slice found
/// by binary search (no hashing).
#[derive(Debug, Clone)]
pub struct Grid {
    cell_m: f64,
    entries: Vec<((i64, i64), u32)>,
}

impl Grid {
    /// An index of `points`, item `i` being `points[i]`.
    pub fn new(cell_m: f64, points: impl IntoIterator<Item = Vec2>) -> Self {
        let cell_m = cell_m.max(1e-6);
        let mut entries: Vec<((i64, i64), u32)> = points
            .into_iter()
            .enumerate()
            .map(|(i, p)| (key(cell_m, p), i as u32))
            .collect();
        entries.sort_unstable();
        Self { cell_m, entries }
    }

    /// Every item whose cell meets the square of half-side `radius` around `c` (so every
    /// item within `radius`), into `out` in increasing item order (results never depend
    /// on the order points were given in beyond their indices).
    pub fn near(&self, c: Vec2, radius: f64, out: &mut Vec<u32>) {
        out.clear();
        let lo = key(self.cell_m, c - Vec2::splat(radius));
        let hi = key(self.cell_m, c + Vec2::splat(radius));
        for x in lo.0..=hi.0 {
            let start = self.entries.partition_point(|&(k, _)| k < (x, lo.1));
            out.extend(
                self.entries[start..]
                    .iter()
                    .take_while(|&&(k, _)| k <= (x, hi.1))
                    .map(|&(_, i)| i),
            );
        }
        out.sort_unstable();
    }
}

fn key(cell_m: f64, p: Vec2) -> (i64, i64) {
    ((p.x / cell_m).floor() as i64, (p.y / cell_m).floor() as i64)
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
        // Nothing outside the cells meeting the square is returned.
        assert!(out.iter().all(|&i| {
            let d = pts[i as usize] - Vec2::new(4.2, 4.7);
            d.x.abs() <= 2.0 + 1.5 && d.y.abs() <= 2.0 + 1.5
        }));
        // Negative coordinates, a far query and an empty grid.
        let neg: Vec<Vec2> = pts.iter().map(|p| -*p).collect();
        let g = Grid::new(1.5, neg.iter().copied());
        g.near(Vec2::new(-4.2, -4.7), 2.0, &mut out);
        let brute: Vec<u32> = (0..100u32)
            .filter(|&i| (neg[i as usize] - Vec2::new(-4.2, -4.7)).length() <= 2.0)
            .collect();
        assert!(brute.iter().all(|i| out.contains(i)));
        g.near(Vec2::new(500.0, 500.0), 2.0, &mut out);
        assert!(out.is_empty());
        Grid::new(1.0, std::iter::empty()).near(Vec2::ZERO, 3.0, &mut out);
        assert!(out.is_empty());
    }
}
