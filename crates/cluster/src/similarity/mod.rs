//! The similarity Sim(Q, E) of `docs/method.md` (paper §5.2), the topological distance dB
//! and the prepared form of a query.

use crowdfit_extract::Config;
use serde::{Deserialize, Serialize};

use crate::kernel::Kernel;

/// Parameters of Sim(Q, E).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SimParams {
    /// α, the weight of the position term, in [0, 1]: 1 by default, the paper's
    /// [`SimParams::PAPER_ALPHA`] in its form. Set it with [`SimParams::with_alpha`].
    pub alpha: f64,
    /// β, the weight of the behaviour (tag) term: 1 − α. Stored beside α because the
    /// artifacts' layout holds it; [`SimParams::with_alpha`] keeps the two together.
    pub beta: f64,
    /// Time weights c_t, oldest sample first, summing to 1.
    pub c_t: Vec<f64>,
    /// r_min = min(k_min · |q(t) − q_s(t)|, r_min_cap · r_max).
    pub k_min: f64,
    pub r_max_m: f64,
    pub r_min_cap: f64,
}

impl SimParams {
    /// The paper's α (§5.2): a stimulus beyond r_max with the same tags scores 1/3.
    pub const PAPER_ALPHA: f64 = 2.0 / 3.0;

    /// These parameters with position weight `alpha` and tag weight 1 − `alpha`; an α
    /// outside [0, 1] (or NaN) is refused.
    pub fn with_alpha(mut self, alpha: f64) -> Result<Self, crate::Error> {
        if !(0.0..=1.0).contains(&alpha) {
            return Err(crate::Error::Params(format!(
                "alpha must be in [0, 1], found {alpha}"
            )));
        }
        self.alpha = alpha;
        self.beta = 1.0 - alpha;
        Ok(self)
    }

    /// Defaults for `n` samples: the position form, α = 1 and β = 0 (a stimulus beyond
    /// r_max scores 0, not the paper's 1/3, so the fast query's bounds exclude; chosen on
    /// the fidelity matrix, `docs/method.md`, "Similarity"); c_t rising linearly toward t
    /// (c_t ∝ t + 1, so the present counts most); k_min = 0.2 (a stimulus 3 m away may be
    /// 0.6 m off without penalty); r_max = 1 m; r_min capped at half of r_max.
    pub fn defaults(n: usize) -> Self {
        Self {
            alpha: 1.0,
            beta: 0.0,
            ..Self::paper(n)
        }
    }

    /// The paper's form (§5.2): α = [`SimParams::PAPER_ALPHA`], β = 1/3, with the other defaults of
    /// [`SimParams::defaults`].
    pub fn paper(n: usize) -> Self {
        let total = (n * (n + 1) / 2) as f64;
        Self {
            alpha: Self::PAPER_ALPHA,
            beta: 1.0 / 3.0,
            c_t: (0..n).map(|k| (k + 1) as f64 / total).collect(),
            k_min: 0.2,
            r_max_m: 1.0,
            r_min_cap: 0.5,
        }
    }
}

/// Topological distances between actions, normalised: `db[a][b]` in [0, 1].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Topology {
    pub n: usize,
    /// Hop counts (u8::MAX = unreachable), row-major n × n.
    pub hops: Vec<u8>,
    /// hops / max finite hops (unreachable: 1).
    pub db: Vec<f64>,
}

impl Topology {
    /// From the observed transitions (edges taken as undirected; self-edges ignored).
    pub fn from_edges(n: usize, edges: impl IntoIterator<Item = (u16, u16)>) -> Self {
        let mut adj = vec![Vec::new(); n];
        for (a, b) in edges {
            let (a, b) = (a as usize, b as usize);
            if a != b && a < n && b < n {
                adj[a].push(b);
                adj[b].push(a);
            }
        }
        let mut hops = vec![u8::MAX; n * n];
        for s in 0..n {
            hops[s * n + s] = 0;
            let mut frontier = vec![s];
            let mut d = 0u8;
            while !frontier.is_empty() && d < u8::MAX - 1 {
                d += 1;
                let mut next = Vec::new();
                for &u in &frontier {
                    for &v in &adj[u] {
                        if hops[s * n + v] == u8::MAX {
                            hops[s * n + v] = d;
                            next.push(v);
                        }
                    }
                }
                frontier = next;
            }
        }
        Self::from_hops(n, hops)
    }

    /// From a full hop matrix (u8::MAX = unreachable).
    pub fn from_hops(n: usize, hops: Vec<u8>) -> Self {
        let max = hops
            .iter()
            .copied()
            .filter(|&h| h != u8::MAX)
            .max()
            .unwrap_or(0)
            .max(1);
        let db = hops
            .iter()
            .map(|&h| {
                if h == u8::MAX {
                    1.0
                } else {
                    f64::from(h) / f64::from(max)
                }
            })
            .collect();
        Self { n, hops, db }
    }

    pub fn db(&self, a: u16, b: u16) -> f64 {
        let (a, b) = (a as usize, b as usize);
        if a < self.n && b < self.n {
            self.db[a * self.n + b]
        } else {
            1.0
        }
    }
}

/// What similarities and scores are computed with: the parameters of Sim, the actions'
/// topological distances and the kernel that turns a similarity into a share of a
/// cluster's weight.
#[derive(Debug, Clone, Copy)]
pub struct Scoring<'a> {
    pub sim: &'a SimParams,
    pub topology: &'a Topology,
    pub kernel: Kernel,
}

/// One side of Sim: a configuration with its prepared form (weights, r_min, 1/span).
#[derive(Debug, Clone, Copy)]
pub struct Query<'a> {
    pub config: &'a Config,
    pub prepared: &'a Prepared,
}

impl<'a> Query<'a> {
    pub fn new(config: &'a Config, prepared: &'a Prepared) -> Self {
        Self { config, prepared }
    }
}

/// A query made ready for one candidate action: its weights and per-sample r_min.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Prepared {
    /// w_p then w_i, summing to 1.
    pub w: Vec<f64>,
    /// Per trajectory (0 = subject) and sample: r_min.
    pub r_min: Vec<f64>,
    /// Per trajectory and sample: 1 / (r_max − r_min).
    pub inv_span: Vec<f64>,
}

impl Prepared {
    /// Prepares `q` with the given weights (w_p first).
    pub fn new(p: &SimParams, q: &Config, w: &[f64]) -> Self {
        let mut out = Self::default();
        out.reset(p, q, w);
        out
    }

    /// Reuses the buffers for another query or weights.
    pub fn reset(&mut self, p: &SimParams, q: &Config, w: &[f64]) {
        let n = q.n as usize;
        self.w.clear();
        self.w.extend_from_slice(w);
        self.r_min.clear();
        self.inv_span.clear();
        let subject = q.traj_pos(0);
        for i in 0..=q.stimuli() {
            let traj = q.traj_pos(i);
            for t in 0..n {
                let d = if i == 0 {
                    0.0
                } else {
                    dist(traj[t], subject[t])
                };
                let r_min = (p.k_min * d).min(p.r_min_cap * p.r_max_m);
                self.r_min.push(r_min);
                let span = p.r_max_m - r_min;
                self.inv_span.push(if span > 0.0 {
                    1.0 / span
                } else {
                    f64::INFINITY
                });
            }
        }
    }
}

#[inline]
fn dist(a: [f64; 2], b: [f64; 2]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt()
}

/// dP for distance `d` with the given r_min and 1/(r_max − r_min).
#[inline]
pub fn d_p(d: f64, r_min: f64, inv_span: f64, r_max: f64) -> f64 {
    if d < r_min {
        0.0
    } else if d <= r_max {
        let u = (d - r_min) * inv_span;
        u * u
    } else {
        1.0
    }
}

/// dP from a squared distance, without branches: u = (d − r_min)/(r_max − r_min) clamped
/// to [0, 1], squared — the same as [`d_p`] (0 inside r_min, 1 beyond r_max) up to the
/// last bit at the two borders. Data-dependent branches here cost more in mispredictions
/// than the square root they would save (measured on the query bench).
#[inline]
pub(crate) fn d_p_sq(d2: f64, r_min: f64, inv_span: f64) -> f64 {
    // f64::max and min return the number when the other side is NaN (0 × ∞ at r_min = r_max);
    // clamp would return the NaN.
    #[allow(clippy::manual_clamp)]
    let u = ((d2.sqrt() - r_min) * inv_span).max(0.0).min(1.0);
    u * u
}

/// S(q_i, e_j): trajectory `qi` of `q` against trajectory `ej` of `e`.
#[inline]
pub fn s_pair(sc: &Scoring<'_>, query: Query<'_>, qi: usize, e: &Config, ej: usize) -> f64 {
    let (p, topo) = (sc.sim, sc.topology);
    let (q, pq) = (query.config, query.prepared);
    let n = q.n as usize;
    let qp = &q.pos[qi * n..(qi + 1) * n];
    let qt = &q.tags[qi * n..(qi + 1) * n];
    let ep = &e.pos[ej * n..(ej + 1) * n];
    let et = &e.tags[ej * n..(ej + 1) * n];
    let rm = &pq.r_min[qi * n..(qi + 1) * n];
    let is = &pq.inv_span[qi * n..(qi + 1) * n];
    let c = &p.c_t[..n];
    let mut s = 0.0;
    if p.beta == 0.0 {
        // 1 − α dP − 0·dB is 1 − α dP, bit for bit: the tags need not be read.
        for t in 0..n {
            let dx = qp[t][0] - ep[t][0];
            let dy = qp[t][1] - ep[t][1];
            let dp = d_p_sq(dx * dx + dy * dy, rm[t], is[t]);
            s += c[t] * (1.0 - p.alpha * dp);
        }
        return s;
    }
    for t in 0..n {
        let dx = qp[t][0] - ep[t][0];
        let dy = qp[t][1] - ep[t][1];
        let dp = d_p_sq(dx * dx + dy * dy, rm[t], is[t]);
        let db = topo.db(qt[t], et[t]);
        s += c[t] * (1.0 - p.alpha * dp - p.beta * db);
    }
    s
}

/// Sim(Q, E) = w_p·S(q_p, e_p) + Σ_i w_i · max over E's stimuli of q_i's type of S(q_i, e_j);
/// a q_i with no stimulus of its type in E adds 0. People are never matched to POIs.
///
/// Written as the definition reads; [`sim_reaching`] is the fast form used by the query.
pub fn similarity(sc: &Scoring<'_>, q: Query<'_>, e: &Config) -> f64 {
    let mut total = q.prepared.w[0] * s_pair(sc, q, 0, e, 0);
    for i in 0..q.config.stimuli() {
        if let Some(b) = best_match(sc, q, i, e) {
            total += q.prepared.w[i + 1] * b;
        }
    }
    total
}

/// M_i: the best S of query stimulus `i` against E's stimuli of its type (`None` when E
/// has none of that type).
fn best_match(sc: &Scoring<'_>, q: Query<'_>, i: usize, e: &Config) -> Option<f64> {
    let kind = q.config.kinds[i];
    let mut best: Option<f64> = None;
    for j in 0..e.stimuli() {
        if e.kinds[j] == kind {
            let s = s_pair(sc, q, i + 1, e, j + 1);
            best = Some(best.map_or(s, |b: f64| b.max(s)));
        }
    }
    best
}

/// Sim(Q, E) if it is at least `floor`, else `None`; equal, bit for bit, to [`similarity`] when
/// returned (the same sums in the same order). Stops as soon as Sim cannot reach the
/// floor: the subject term, the stimuli matched so far and perfect matches for the rest
/// fall below it. That bound is summed in another order than Sim, so a Sim within
/// rounding (about 1e-15) of the floor may be dropped: callers that must keep those pass
/// a floor lowered by a slack.
///
/// (Measured on the query bench: stopping S pairs part-way or matching the stimuli
/// before the subject made this slower, so neither is done.)
pub fn sim_reaching(sc: &Scoring<'_>, q: Query<'_>, e: &Config, floor: f64) -> Option<f64> {
    sim_reaching_with(sc, q, e, floor, |_| None)
}

/// [`sim_reaching`] with the best matches of some query stimuli already known:
/// `known(i)`, when `Some`, must be exactly the max over E's stimuli of q_i's type of
/// `s_pair(q, i + 1, e, j + 1)` (the fast query's searches hand these over).
pub(crate) fn sim_reaching_with(
    sc: &Scoring<'_>,
    q: Query<'_>,
    e: &Config,
    floor: f64,
    known: impl Fn(usize) -> Option<f64>,
) -> Option<f64> {
    let pq = q.prepared;
    let mut total = pq.w[0] * s_pair(sc, q, 0, e, 0);
    let mut rest: f64 = pq.w[1..].iter().sum();
    for i in 0..q.config.stimuli() {
        if total + rest < floor {
            return None;
        }
        if let Some(b) = known(i).or_else(|| best_match(sc, q, i, e)) {
            total += pq.w[i + 1] * b;
        }
        rest -= pq.w[i + 1];
    }
    (total >= floor).then_some(total)
}

#[cfg(test)]
mod tests;

/// The similarity the score uses: Sim(Q, E), or, when E comes prepared (symmetric mode),
/// min(Sim(Q, E), Sim(E, Q)), so stimuli of E that Q lacks count too.
pub fn pair_sim(sc: &Scoring<'_>, q: Query<'_>, e: &Config, pe: Option<&Prepared>) -> f64 {
    let fwd = similarity(sc, q, e);
    match pe {
        Some(pe) => fwd.min(similarity(sc, Query::new(e, pe), q.config)),
        None => fwd,
    }
}
