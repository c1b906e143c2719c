//! A static bounding-box tree over sampled trajectories, searched with an exact upper
//! bound of S(q, e).
//!
//! A point is one trajectory: n samples of (x, y), 2n coordinates, with its n tags. Every
//! node keeps the box of its points. For a query trajectory q with its per-sample r_min,
//! the distance from q(t) to the box's projection on sample t's two coordinates is a lower
//! bound of d_t for every point inside, and dP is non-decreasing in d, so
//! `1 − α Σ_t c_t dP_t(dmin_t)` bounds S(q, e) from above for the whole node (the tag term
//! only lowers S). Nodes whose bound is below the caller's level are skipped; in leaves the
//! exact S (tags included) decides. The search returns exactly the items with S ≥ level
//! (up to rounding of about 1e-15; callers lower their levels by a slack).

use serde::{Deserialize, Serialize};

use crate::similarity::{Query, Scoring, d_p_sq};

const LEAF: usize = 16;

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
struct Node {
    start: u32,
    end: u32,
    /// Children (0 = leaf; the root is node 0 and never a child).
    left: u32,
    right: u32,
}

/// The tree. Items are opaque u32 payloads given at build time.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct BoxTree {
    dims: u32,
    /// Points in tree order, `dims` coordinates each.
    points: Vec<f64>,
    /// Tags in tree order, `dims / 2` each.
    tags: Vec<u16>,
    items: Vec<u32>,
    nodes: Vec<Node>,
    /// Per node, its box: (lo, hi) for each of the 2n coordinates, in one flat array so
    /// that the search reads one node's box from one place.
    bounds: Vec<f64>,
}

impl BoxTree {
    /// Builds a tree over `points` (each `dims` long, with `dims / 2` tags) with payloads
    /// `items`.
    pub fn build(dims: usize, points: &[f64], tags: &[u16], items: &[u32]) -> Self {
        let n = items.len();
        let mut order: Vec<usize> = (0..n).collect();
        let mut tree = Self {
            dims: dims as u32,
            points: Vec::with_capacity(n * dims),
            tags: Vec::with_capacity(n * dims / 2),
            items: Vec::with_capacity(n),
            nodes: Vec::new(),
            bounds: Vec::new(),
        };
        if n == 0 {
            return tree;
        }
        tree.split(points, &mut order, 0, n, dims);
        // Each leaf's points side by side (structure of arrays): for leaf [start, end) of
        // m points, coordinate c of sample t of its k-th point is at
        // start·dims + (2t + c)·m + k, and its tag at start·n + t·m + k, so the search
        // scores a leaf's points together, one sample at a time, in vector lanes.
        let samples = dims / 2;
        tree.points.resize(n * dims, 0.0);
        tree.tags.resize(n * samples, 0);
        for node in &tree.nodes {
            if node.left != 0 {
                continue;
            }
            let (start, end) = (node.start as usize, node.end as usize);
            let m = end - start;
            for (k, &i) in order[start..end].iter().enumerate() {
                for d in 0..dims {
                    tree.points[start * dims + d * m + k] = points[i * dims + d];
                }
                for t in 0..samples {
                    tree.tags[start * samples + t * m + k] = tags[i * samples + t];
                }
            }
        }
        tree.items.extend(order.iter().map(|&i| items[i]));
        tree
    }

    fn split(
        &mut self,
        pts: &[f64],
        order: &mut [usize],
        start: usize,
        end: usize,
        dims: usize,
    ) -> u32 {
        let mut lo = vec![f64::INFINITY; dims];
        let mut hi = vec![f64::NEG_INFINITY; dims];
        for &i in &order[start..end] {
            for d in 0..dims {
                let v = pts[i * dims + d];
                lo[d] = lo[d].min(v);
                hi[d] = hi[d].max(v);
            }
        }
        let id = self.nodes.len() as u32;
        for d in 0..dims {
            self.bounds.push(lo[d]);
            self.bounds.push(hi[d]);
        }
        self.nodes.push(Node {
            start: start as u32,
            end: end as u32,
            left: 0,
            right: 0,
        });
        if end - start > LEAF {
            let axis = (0..dims)
                .max_by(|&a, &b| (hi[a] - lo[a]).total_cmp(&(hi[b] - lo[b])).then(b.cmp(&a)))
                .unwrap_or(0);
            order[start..end].sort_by(|&a, &b| {
                pts[a * dims + axis]
                    .total_cmp(&pts[b * dims + axis])
                    .then(a.cmp(&b))
            });
            let mid = start + (end - start) / 2;
            let l = self.split(pts, order, start, mid, dims);
            let r = self.split(pts, order, mid, end, dims);
            self.nodes[id as usize].left = l;
            self.nodes[id as usize].right = r;
        }
        id
    }

    /// Number of items.
    pub fn len(&self) -> usize {
        self.items.len()
    }

    pub fn is_empty(&self) -> bool {
        self.items.is_empty()
    }

    /// Calls `found(item, s)` for every item with s = S(q_traj, item) ≥ `level`, where
    /// `traj` is the query trajectory's index in `q` (0 = subject). `s` is bit-identical to
    /// [`crate::s_pair`] of the same pair; the pruning bounds are summed differently, so an
    /// item within rounding (about 1e-15) of the level may be missed.
    pub fn search(
        &self,
        sc: &Scoring<'_>,
        query: Query<'_>,
        traj: usize,
        level: f64,
        stack: &mut Vec<u32>,
        mut found: impl FnMut(u32, f64),
    ) {
        if self.nodes.is_empty() {
            return;
        }
        let (p, topo) = (sc.sim, sc.topology);
        let (q, pq) = (query.config, query.prepared);
        let qp = q.traj_pos(traj);
        let qt = q.traj_tags(traj);
        let n = qp.len();
        let base = traj * n;
        // S = Σ c_t − Σ c_t (α dP_t + β dB_t); the largest admissible loss (the second sum).
        let (alpha, beta) = (p.alpha, p.beta);
        let c = &p.c_t[..n];
        let c_sum: f64 = c.iter().sum();
        let budget = c_sum - level;
        let dims = self.dims as usize;
        // What every point needs of each query sample, side by side.
        let mut small = [Lane::default(); 16];
        let mut large = Vec::new();
        let lanes: &mut [Lane] = if n <= small.len() {
            &mut small[..n]
        } else {
            large.resize(n, Lane::default());
            &mut large
        };
        for (t, lane) in lanes.iter_mut().enumerate() {
            *lane = Lane {
                x: qp[t][0],
                y: qp[t][1],
                r_min: pq.r_min[base + t],
                inv_span: pq.inv_span[base + t],
                c: c[t],
                ac: alpha * c[t],
                tag: qt[t],
            };
        }
        let lanes = &*lanes;
        stack.clear();
        stack.push(0);
        while let Some(id) = stack.pop() {
            let node = &self.nodes[id as usize];
            let b = &self.bounds[id as usize * 2 * dims..(id as usize + 1) * 2 * dims];
            let mut loss = 0.0;
            for (lane, bx) in lanes.iter().zip(b.chunks_exact(4)) {
                let dx = gap(lane.x, bx[0], bx[1]);
                let dy = gap(lane.y, bx[2], bx[3]);
                loss += lane.ac * d_p_sq(dx * dx + dy * dy, lane.r_min, lane.inv_span);
            }
            if loss > budget {
                continue;
            }
            if node.left == 0 {
                let (start, end) = (node.start as usize, node.end as usize);
                let m = end - start;
                let pts = &self.points[start * dims..end * dims];
                let tgs = &self.tags[start * n..end * n];
                // S of every point of the leaf, summed per point exactly as `s_pair` sums
                // it (sample by sample, oldest first), so the value handed to `found` is
                // bit-identical to it; the points are the vector lanes. With β = 0 the tag
                // term is skipped: 1 − α dP − 0·dB is 1 − α dP, bit for bit. Every sample
                // is summed: a test to stop once the level is out of reach mispredicted
                // more than the samples it saved (measured on the query bench: 8% slower).
                let mut acc = [0.0f64; LEAF];
                let acc = &mut acc[..m];
                for (t, lane) in lanes.iter().enumerate() {
                    let xs = &pts[2 * t * m..(2 * t + 1) * m];
                    let ys = &pts[(2 * t + 1) * m..(2 * t + 2) * m];
                    if beta == 0.0 {
                        for ((s, &x), &y) in acc.iter_mut().zip(xs).zip(ys) {
                            let dx = lane.x - x;
                            let dy = lane.y - y;
                            let dp = d_p_sq(dx * dx + dy * dy, lane.r_min, lane.inv_span);
                            *s += lane.c * (1.0 - alpha * dp);
                        }
                    } else {
                        let ts = &tgs[t * m..(t + 1) * m];
                        for (((s, &x), &y), &tag) in acc.iter_mut().zip(xs).zip(ys).zip(ts) {
                            let dx = lane.x - x;
                            let dy = lane.y - y;
                            let dp = d_p_sq(dx * dx + dy * dy, lane.r_min, lane.inv_span);
                            let db = topo.db(lane.tag, tag);
                            *s += lane.c * (1.0 - alpha * dp - beta * db);
                        }
                    }
                }
                for (k, &s) in acc.iter().enumerate() {
                    if s >= level {
                        found(self.items[start + k], s);
                    }
                }
            } else {
                stack.push(node.right);
                stack.push(node.left);
            }
        }
    }
}

/// One query sample as the search reads it.
#[derive(Debug, Clone, Copy, Default)]
struct Lane {
    x: f64,
    y: f64,
    r_min: f64,
    inv_span: f64,
    c: f64,
    /// α c_t.
    ac: f64,
    tag: u16,
}

/// Distance from v to [lo, hi], without branches.
#[inline]
fn gap(v: f64, lo: f64, hi: f64) -> f64 {
    (lo - v).max(v - hi).max(0.0)
}
