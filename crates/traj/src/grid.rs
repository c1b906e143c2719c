//! A uniform-grid neighbour index over points, rebuilt per frame. Used to find the people
//! inside a subject's region of influence without looking at everyone.

use crate::Vec2;

/// The cell side (metres) of the per-frame neighbour grids of people: about the distance
/// within which people interact, so a region-of-influence query reads a few cells.
pub const NEIGHBOUR_CELL_M: f64 = 2.0;

/// Points bucketed by square cells of side `cell_m`. When the points' cells fill their
/// bounding box well enough (at most 4 cells a point), the cells are a dense array of
/// item runs (column-major), so a column's run of rows is one slice found by index;
/// otherwise (points spread over a huge area) (cell, item) pairs sorted by column, row
/// and item, where the slice is found by binary search. Both find the same items.
#[derive(Debug, Clone)]
pub struct Grid {
    cell_m: f64,
    layout: Layout,
}

#[derive(Debug, Clone)]
enum Layout {
    Dense {
        /// The first cell's column and row, and the numbers of columns and rows.
        x0: i64,
        y0: i64,
        nx: i64,
        ny: i64,
        /// Cell c = column · ny + row holds `items[starts[c]..starts[c + 1]]`.
        starts: Vec<u32>,
        items: Vec<u32>,
    },
    Sorted(Vec<((i64, i64), u32)>),
}

impl Grid {
    /// An index of `points`, item `i` being `points[i]`.
    pub fn new(cell_m: f64, points: impl IntoIterator<Item = Vec2>) -> Self {
        let cell_m = cell_m.max(1e-6);
        let keys: Vec<(i64, i64)> = points.into_iter().map(|p| key(cell_m, p)).collect();
        let layout = Self::dense(&keys).unwrap_or_else(|| {
            let mut entries: Vec<((i64, i64), u32)> = keys
                .into_iter()
                .enumerate()
                .map(|(i, k)| (k, i as u32))
                .collect();
            entries.sort_unstable();
            Layout::Sorted(entries)
        });
        Self { cell_m, layout }
    }

    /// The dense layout (a counting sort by cell), when the cells' box is small enough.
    fn dense(keys: &[(i64, i64)]) -> Option<Layout> {
        let (mut lo, mut hi) = ((i64::MAX, i64::MAX), (i64::MIN, i64::MIN));
        for &(x, y) in keys {
            lo = (lo.0.min(x), lo.1.min(y));
            hi = (hi.0.max(x), hi.1.max(y));
        }
        if keys.is_empty() {
            return None;
        }
        let nx = hi.0.checked_sub(lo.0)?.checked_add(1)?;
        let ny = hi.1.checked_sub(lo.1)?.checked_add(1)?;
        let cells = nx.checked_mul(ny)?;
        if cells > 4 * keys.len() as i64 + 64 {
            return None;
        }
        let cell = |(x, y): (i64, i64)| ((x - lo.0) * ny + (y - lo.1)) as usize;
        let mut starts = vec![0u32; cells as usize + 1];
        for &k in keys {
            starts[cell(k) + 1] += 1;
        }
        for c in 1..starts.len() {
            starts[c] += starts[c - 1];
        }
        let mut fill = starts.clone();
        let mut items = vec![0u32; keys.len()];
        for (i, &k) in keys.iter().enumerate() {
            let c = cell(k);
            items[fill[c] as usize] = i as u32;
            fill[c] += 1;
        }
        Some(Layout::Dense {
            x0: lo.0,
            y0: lo.1,
            nx,
            ny,
            starts,
            items,
        })
    }

    /// Every item whose cell meets the square of half-side `radius` around `c` (so every
    /// item within `radius`), into `out` in increasing item order (results never depend
    /// on the order points were given in beyond their indices).
    pub fn near(&self, c: Vec2, radius: f64, out: &mut Vec<u32>) {
        out.clear();
        let lo = key(self.cell_m, c - Vec2::splat(radius));
        let hi = key(self.cell_m, c + Vec2::splat(radius));
        match &self.layout {
            Layout::Dense {
                x0,
                y0,
                nx,
                ny,
                starts,
                items,
            } => {
                let (xa, xb) = (lo.0.max(*x0), hi.0.min(x0 + nx - 1));
                let (ya, yb) = (lo.1.max(*y0), hi.1.min(y0 + ny - 1));
                if xa > xb || ya > yb {
                    return;
                }
                for x in xa..=xb {
                    let col = (x - x0) * ny;
                    let a = starts[(col + ya - y0) as usize] as usize;
                    let b = starts[(col + yb - y0) as usize + 1] as usize;
                    out.extend_from_slice(&items[a..b]);
                }
            }
            Layout::Sorted(entries) => {
                for x in lo.0..=hi.0 {
                    let start = entries.partition_point(|&(k, _)| k < (x, lo.1));
                    out.extend(
                        entries[start..]
                            .iter()
                            .take_while(|&&(k, _)| k <= (x, hi.1))
                            .map(|&(_, i)| i),
                    );
                }
            }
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

    /// The dense and the sorted layouts find the same items, on clustered points (dense)
    /// and on points with one far outlier (sorted).
    #[test]
    fn both_layouts_agree() {
        let mut pts: Vec<Vec2> = (0..500)
            .map(|i| {
                let t = i as f64 * 0.37;
                Vec2::new(20.0 * t.sin() + 0.1 * t, 8.0 * (1.3 * t).cos())
            })
            .collect();
        let dense = Grid::new(2.0, pts.iter().copied());
        assert!(matches!(dense.layout, Layout::Dense { .. }));
        pts.push(Vec2::new(1e7, -1e7));
        let sorted = Grid::new(2.0, pts.iter().copied());
        assert!(matches!(sorted.layout, Layout::Sorted(_)));
        let (mut a, mut b) = (Vec::new(), Vec::new());
        for k in 0..200 {
            let c = Vec2::new(k as f64 * 0.31 - 25.0, (k as f64 * 0.7).sin() * 10.0);
            for r in [0.5, 2.0, 5.0] {
                dense.near(c, r, &mut a);
                sorted.near(c, r, &mut b);
                assert_eq!(a, b, "at {c:?} within {r}");
                let brute: Vec<u32> = (0..500u32)
                    .filter(|&i| (pts[i as usize] - c).length() <= r)
                    .collect();
                assert!(brute.iter().all(|i| a.contains(i)));
            }
        }
    }
}
