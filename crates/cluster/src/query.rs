//! Edge scores: the exhaustive reference and the fast, exact query.

use crowdfit_extract::{Config, StimKind};
use serde::{Deserialize, Serialize};

use crate::boxtree::BoxTree;
use crate::similarity::{Prepared, Query, Scoring, pair_sim, sim_reaching, sim_reaching_with};

/// The reference: Σ weight × κ(similarity) over every item, in order, with no index.
/// Items carry their prepared form in symmetric mode.
pub fn exhaustive_score<'a>(
    sc: &Scoring<'_>,
    q: Query<'_>,
    items: impl IntoIterator<Item = (&'a Config, f64, Option<&'a Prepared>)>,
) -> f64 {
    let mut total = 0.0;
    for (e, w, pe) in items {
        total += w * sc.kernel.eval(pair_sim(sc, q, e, pe));
    }
    total
}

/// Lowest search level the fast query accepts for its intersection of searches before it
/// switches to their union (see [`EdgeIndex::score`]).
const MIN_INTERSECTION_LEVEL: f64 = 0.3;

/// How far below λ the union of searches searches (but not below λ/2): measured best for a
/// dense crowd's decisions, and as good as any from 0.1 on for the query bench's
/// (`examples/query_profile.rs`).
const UNION_LEVEL_DROP: f64 = 0.15;

/// The levels the fast query searches at (see [`EdgeIndex::score`]). All give the same
/// score; they differ in speed. `Auto` is the measured best; the others are for
/// measurement (`cargo run --release -p crowdfit_lab --example query_profile`).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub enum Levels {
    #[default]
    Auto,
    /// β_i for every stimulus (union only when no β_i is positive).
    Intersection,
    /// One level at or below λ for every stimulus (intersection only when λ ≤ 0).
    Union,
}

/// Reusable buffers of the fast query.
#[derive(Debug, Clone, Default)]
pub struct QueryScratch {
    stamp: Vec<u32>,
    count: Vec<u32>,
    generation: u32,
    candidates: Vec<u32>,
    /// Per representative: upper bound of Sim from the searches so far.
    bound: Vec<f64>,
    /// Per representative, the stamp of the search that last found it.
    pass_stamp: Vec<u32>,
    pass_gen: u32,
    touched: Vec<u32>,
    /// Per candidate: which query stimuli a search found it for (bit i) and, `k` per
    /// representative, those stimuli's best S, exact, so scoring need not recompute them.
    known_mask: Vec<u64>,
    known: Vec<f64>,
    level_buf: Vec<(usize, f64)>,
    stack: Vec<u32>,
    /// Similarities evaluated by the last query (for benchmarks and tests).
    pub evaluated: usize,
    /// Representatives the last query's searches returned, once per search that found
    /// them (for benchmarks).
    pub found: usize,
    /// Which levels the searches use; [`Levels::Auto`] unless measuring.
    pub levels: Levels,
    /// How far below λ a union of searches searches; `None` (the default) for the
    /// measured best. For measurement.
    pub union_drop: Option<f64>,
}

impl QueryScratch {
    fn begin(&mut self, reps: usize) {
        if self.stamp.len() < reps {
            self.stamp.resize(reps, 0);
            self.count.resize(reps, 0);
            self.bound.resize(reps, 0.0);
            self.known_mask.resize(reps, 0);
        }
        self.generation = self.generation.wrapping_add(1);
        if self.generation == 0 {
            self.stamp.iter_mut().for_each(|x| *x = 0);
            self.generation = 1;
        }
        self.candidates.clear();
        self.found = 0;
    }

    fn begin_pass(&mut self, reps: usize) {
        if self.pass_stamp.len() < reps {
            self.pass_stamp.resize(reps, 0);
        }
        self.pass_gen = self.pass_gen.wrapping_add(1);
        if self.pass_gen == 0 {
            self.pass_stamp.iter_mut().for_each(|x| *x = 0);
            self.pass_gen = 1;
        }
        self.touched.clear();
    }
}

/// The fast query's index over one edge's representatives: a box tree over subject
/// trajectories and one per stimulus type over stimulus trajectories.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct EdgeIndex {
    subject: BoxTree,
    stimuli: [BoxTree; StimKind::COUNT],
}

impl EdgeIndex {
    /// Indexes `reps`.
    pub fn build(reps: &[Config]) -> Self {
        let Some(n) = reps.first().map(|r| r.n as usize) else {
            return Self::default();
        };
        let dims = 2 * n;
        let (mut sp, mut st, mut si) = (Vec::new(), Vec::new(), Vec::new());
        let mut kp: [Vec<f64>; StimKind::COUNT] = Default::default();
        let mut kt: [Vec<u16>; StimKind::COUNT] = Default::default();
        let mut ki: [Vec<u32>; StimKind::COUNT] = Default::default();
        for (r, c) in reps.iter().enumerate() {
            sp.extend(c.traj_pos(0).iter().flatten());
            st.extend_from_slice(c.traj_tags(0));
            si.push(r as u32);
            for (j, k) in c.kinds.iter().enumerate() {
                kp[k.index()].extend(c.traj_pos(j + 1).iter().flatten());
                kt[k.index()].extend_from_slice(c.traj_tags(j + 1));
                ki[k.index()].push(r as u32);
            }
        }
        Self {
            subject: BoxTree::build(dims, &sp, &st, &si),
            stimuli: std::array::from_fn(|k| BoxTree::build(dims, &kp[k], &kt[k], &ki[k])),
        }
    }

    /// Σ weight × κ(Sim(Q, rep)) over the clusters' representatives, equal (bit for bit)
    /// to [`exhaustive_score`] over the same representatives in order (called through
    /// [`crate::Clusters::score`], which hands over its representatives, their weights and
    /// prepared forms).
    ///
    /// Only representatives that can reach the kernel floor are scored. With M_i the best
    /// S of query stimulus i against the representative's stimuli of its type,
    /// Sim = w_p·S_p + Σ_i w_i·M_i ≤ w_p + Σ_i w_i·M_i. Each searched stimulus finds, in its
    /// type's box tree, every representative with M_i at or above a level, together with
    /// M_i; a representative not found has M_i below the level. That gives every
    /// representative an upper bound of Sim, and only those whose bound reaches the floor
    /// are scored. The levels are either β_i = 1 − (1 − floor)/w_i for every stimulus where
    /// that is positive (a representative must then be found by all: intersection) or one
    /// level ℓ ≤ λ = (floor − w_p)/(1 − w_p) for all (found by at least one: union),
    /// whichever the bench measured faster (see the comment in the body). With no
    /// stimuli, Sim = S_p and the subject tree is searched at the floor.
    ///
    /// In symmetric mode a candidate is then checked against
    /// Sim(E, Q) ≤ w_p(E) + Σ of E's stimuli whose type Q has, and of the two directions
    /// the one whose side has more stimuli is computed first (the likelier to reject).
    /// Sim(Q, E) reuses the M_i the searches found. Both stop as soon as they cannot reach
    /// the floor ([`sim_reaching`]).
    pub(crate) fn score(
        &self,
        sc: &Scoring<'_>,
        query: Query<'_>,
        (reps, weights, prepared): (&[Config], &[f64], &[Prepared]),
        scratch: &mut QueryScratch,
    ) -> f64 {
        let (q, pq) = (query.config, query.prepared);
        let kernel = sc.kernel;
        let s = scratch;
        s.begin(reps.len());
        let k = q.stimuli();
        let w_p = pq.w[0];
        // Tiny slack so rounding can never drop a representative that reaches the floor.
        const SLACK: f64 = 1e-9;
        let floor = kernel.floor - SLACK;
        let generation = s.generation;
        if k == 0 {
            // Sim = S(subject), which must reach the floor.
            let (stamp, cand) = (&mut s.stamp, &mut s.candidates);
            self.subject
                .search(sc, query, 0, floor, &mut s.stack, |r, _| {
                    if stamp[r as usize] != generation {
                        stamp[r as usize] = generation;
                        cand.push(r);
                    }
                });
            s.found = s.candidates.len();
            // (No stimuli: nothing known; `known_mask` is not read.)
        } else {
            // Each representative's bound, from the searches at levels ℓ_i:
            //   U = w_p + Σ_i w_i·(M_i if found by search i, else ℓ_i, or 1 if unsearched).
            // Intersection (ℓ_i = β_i, the unsearched at 1) needs every search to find it;
            // union (one ℓ ≤ λ for all) needs one. Intersection prunes harder but its
            // levels fall fast with more stimuli (a search at a low level returns most of
            // the tree): measured faster while no level is below 0.3, union beyond; a
            // union's ℓ below λ searches more but bounds the stimuli not found tighter.
            let lambda = (floor - w_p) / (1.0 - w_p);
            // (i, level) per searched stimulus, in a reused buffer.
            let mut levels = std::mem::take(&mut s.level_buf);
            levels.clear();
            levels.extend(
                (0..k)
                    .map(|i| (i, 1.0 - (1.0 - floor) / pq.w[i + 1].max(1e-300)))
                    .filter(|&(_, b)| b > 0.0),
            );
            let low = match s.levels {
                Levels::Auto => {
                    levels.is_empty() || levels.iter().any(|&(_, b)| b < MIN_INTERSECTION_LEVEL)
                }
                Levels::Intersection => levels.is_empty(),
                Levels::Union => true,
            };
            let union = lambda > 0.0 && low;
            if union {
                levels.clear();
                // Any level up to λ keeps a representative found by none below the floor;
                // a lower one costs larger searches but bounds the unfound stimuli tighter.
                let drop = s.union_drop.unwrap_or(UNION_LEVEL_DROP);
                let level = (lambda - drop).max(lambda / 2.0);
                levels.extend((0..k).map(|i| (i, level)));
            }
            if levels.is_empty() {
                // λ ≤ 0 and no β_i > 0: nothing prunes, nothing is known.
                s.candidates.extend(0..reps.len() as u32);
                s.known_mask[..reps.len()].fill(0);
            } else {
                // The bound of a representative before any search found it.
                let base = if union {
                    w_p + levels.iter().map(|&(i, l)| pq.w[i + 1] * l).sum::<f64>()
                } else {
                    w_p + (0..k)
                        .filter(|i| !levels.iter().any(|&(j, _)| j == *i))
                        .map(|i| pq.w[i + 1])
                        .sum::<f64>()
                };
                let need = levels.len() as u32;
                // A search's best match per representative goes to known[r·k + i]; the
                // mask marks it usable for scoring (for at most 64 stimuli, its bits).
                let keep = k <= 64;
                if s.known.len() < reps.len() * k {
                    s.known.resize(reps.len() * k, 0.0);
                }
                for (pass, &(i, level)) in levels.iter().enumerate() {
                    let tree = &self.stimuli[q.kinds[i].index()];
                    s.begin_pass(reps.len());
                    let pass_gen = s.pass_gen;
                    let (ps, known, touched) = (&mut s.pass_stamp, &mut s.known, &mut s.touched);
                    tree.search(sc, query, i + 1, level, &mut s.stack, |r, v| {
                        let (r, slot) = (r as usize, r as usize * k + i);
                        if ps[r] != pass_gen {
                            ps[r] = pass_gen;
                            known[slot] = v;
                            touched.push(r as u32);
                        } else if v > known[slot] {
                            known[slot] = v;
                        }
                    });
                    s.found += s.touched.len();
                    let w = pq.w[i + 1];
                    let pass = pass as u32;
                    for &r in &s.touched {
                        let r = r as usize;
                        let best = s.known[r * k + i];
                        let gain = if union { w * (best - level) } else { w * best };
                        if s.stamp[r] != generation {
                            if !(union || pass == 0) {
                                continue;
                            }
                            s.stamp[r] = generation;
                            s.count[r] = 1;
                            s.bound[r] = base + gain;
                            s.known_mask[r] = 0;
                            s.candidates.push(r as u32);
                        } else if union || s.count[r] == pass {
                            s.count[r] += 1;
                            s.bound[r] += gain;
                        } else {
                            continue;
                        }
                        if keep {
                            s.known_mask[r] |= 1 << i;
                        }
                    }
                }
                let (count, bound) = (&s.count, &s.bound);
                s.candidates.retain(|&r| {
                    (union || count[r as usize] == need) && bound[r as usize] >= floor
                });
            }
            s.level_buf = levels;
        }
        s.candidates.sort_unstable();
        let mut present = [false; StimKind::COUNT];
        for k in &q.kinds {
            present[k.index()] = true;
        }
        let mut total = 0.0;
        let mut evaluated = 0;
        for &r in &s.candidates {
            let r = r as usize;
            if let Some(pe) = prepared.get(r) {
                // Sim(E, Q) ≤ w_p(E) + Σ of E's stimuli whose type Q has.
                let e = &reps[r];
                let reach = pe.w[0]
                    + e.kinds
                        .iter()
                        .enumerate()
                        .filter(|(_, k)| present[k.index()])
                        .map(|(j, _)| pe.w[j + 1])
                        .sum::<f64>();
                if reach < floor {
                    continue;
                }
            }
            evaluated += 1;
            // The side with more stimuli is the likelier to have some unmatched, so its
            // direction is computed first: mostly Sim(E, Q) in sparse crowds (the
            // representative's stimuli that the query lacks), Sim(Q, E) in dense ones.
            let e = &reps[r];
            // The searches' exact best matches of the query stimuli they found it for.
            let mask = if k > 0 { s.known_mask[r] } else { 0 };
            let known = |i: usize| ((mask >> i) & 1 == 1).then(|| s.known[r * k + i]);
            let fwd = || sim_reaching_with(sc, query, e, floor, known);
            let v = match prepared.get(r) {
                None => fwd(),
                Some(pe) => {
                    let back = || sim_reaching(sc, Query::new(e, pe), q, floor);
                    if k > e.stimuli() {
                        fwd().and_then(|f| back().map(|b| f.min(b)))
                    } else {
                        back().and_then(|b| fwd().map(|f| f.min(b)))
                    }
                }
            };
            let Some(v) = v else {
                continue;
            };
            total += weights[r] * kernel.eval(v);
        }
        s.evaluated = evaluated;
        total
    }

    /// Number of indexed stimulus trajectories of a type (for reports).
    pub fn stimuli_indexed(&self, kind: StimKind) -> usize {
        self.stimuli[kind.index()].len()
    }
}
