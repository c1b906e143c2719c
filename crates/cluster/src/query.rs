//! Edge scores: the exhaustive reference and the fast, exact query.

use crowdfit_extract::{Config, StimKind};
use serde::{Deserialize, Serialize};

use crate::boxtree::BoxTree;
use crate::sim::{Prepared, SimParams, Topology, sim, sim_reaching};

/// κ(s) = clamp((s − floor) / (1 − floor), 0, 1): 0 at the similarity floor, 1 at Sim = 1.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Kernel {
    pub floor: f64,
}

impl Default for Kernel {
    fn default() -> Self {
        Self { floor: 0.8 }
    }
}

impl Kernel {
    #[inline]
    pub fn eval(&self, s: f64) -> f64 {
        ((s - self.floor) / (1.0 - self.floor)).clamp(0.0, 1.0)
    }
}

/// The similarity the score uses: Sim(Q, E), or, when E comes prepared (symmetric mode),
/// min(Sim(Q, E), Sim(E, Q)), so stimuli of E that Q lacks count too.
pub fn pair_sim(
    p: &SimParams,
    topo: &Topology,
    pq: &Prepared,
    q: &Config,
    e: &Config,
    pe: Option<&Prepared>,
) -> f64 {
    let fwd = sim(p, topo, pq, q, e);
    match pe {
        Some(pe) => fwd.min(sim(p, topo, pe, e, q)),
        None => fwd,
    }
}

/// The reference: Σ weight × κ(similarity) over every item, in order, with no index.
/// Items carry their prepared form in symmetric mode.
pub fn exhaustive_score<'a>(
    p: &SimParams,
    topo: &Topology,
    kernel: &Kernel,
    pq: &Prepared,
    q: &Config,
    items: impl IntoIterator<Item = (&'a Config, f64, Option<&'a Prepared>)>,
) -> f64 {
    let mut total = 0.0;
    for (e, w, pe) in items {
        total += w * kernel.eval(pair_sim(p, topo, pq, q, e, pe));
    }
    total
}

/// Reusable buffers of the fast query.
#[derive(Debug, Clone, Default)]
pub struct QueryScratch {
    stamp: Vec<u32>,
    count: Vec<u32>,
    generation: u32,
    candidates: Vec<u32>,
    stack: Vec<u32>,
    /// Similarities evaluated by the last query (for benchmarks and tests).
    pub evaluated: usize,
}

impl QueryScratch {
    fn begin(&mut self, reps: usize) {
        if self.stamp.len() < reps {
            self.stamp.resize(reps, 0);
            self.count.resize(reps, 0);
        }
        self.generation = self.generation.wrapping_add(1);
        if self.generation == 0 {
            self.stamp.iter_mut().for_each(|x| *x = 0);
            self.generation = 1;
        }
        self.candidates.clear();
    }
}

/// The fast query's index over one edge's representatives: a box tree over subject
/// trajectories and one per stimulus type over stimulus trajectories.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct EdgeIndex {
    subject: BoxTree,
    /// Subject trajectories of the representatives without external stimuli.
    alone: BoxTree,
    stimuli: [BoxTree; 2],
}

impl EdgeIndex {
    /// Indexes `reps`.
    pub fn build(reps: &[Config]) -> Self {
        let Some(n) = reps.first().map(|r| r.n as usize) else {
            return Self::default();
        };
        let dims = 2 * n;
        let (mut sp, mut st, mut si) = (Vec::new(), Vec::new(), Vec::new());
        let (mut ap, mut at, mut ai) = (Vec::new(), Vec::new(), Vec::new());
        let mut kp = [Vec::new(), Vec::new()];
        let mut kt = [Vec::new(), Vec::new()];
        let mut ki = [Vec::new(), Vec::new()];
        for (r, c) in reps.iter().enumerate() {
            sp.extend(c.traj_pos(0).iter().flatten());
            st.extend_from_slice(c.traj_tags(0));
            si.push(r as u32);
            if c.stimuli() == 0 {
                ap.extend(c.traj_pos(0).iter().flatten());
                at.extend_from_slice(c.traj_tags(0));
                ai.push(r as u32);
            }
            for (j, k) in c.kinds.iter().enumerate() {
                kp[k.index()].extend(c.traj_pos(j + 1).iter().flatten());
                kt[k.index()].extend_from_slice(c.traj_tags(j + 1));
                ki[k.index()].push(r as u32);
            }
        }
        Self {
            subject: BoxTree::build(dims, &sp, &st, &si),
            alone: BoxTree::build(dims, &ap, &at, &ai),
            stimuli: [
                BoxTree::build(dims, &kp[0], &kt[0], &ki[0]),
                BoxTree::build(dims, &kp[1], &kt[1], &ki[1]),
            ],
        }
    }

    /// Σ weight × κ(Sim(Q, rep)) over `reps`, equal (bit for bit) to
    /// [`exhaustive_score`] over the same representatives in order.
    ///
    /// Only representatives that can reach the kernel floor are scored. Since
    /// Sim ≤ 1 − w_i·(1 − M_i) for every query stimulus i (M_i its best S against the
    /// representative's stimuli of its type), Sim ≥ floor needs M_i ≥ β_i =
    /// 1 − (1 − floor)/w_i: each stimulus with β_i > 0 searches its type's tree at β_i and
    /// only representatives found by all of them are scored. When no stimulus weighs
    /// that much, one must still reach λ = (floor − w_p)/(1 − w_p) (pigeonhole) and the
    /// union of those searches is scored. With no stimuli, Sim = S(subject) and the
    /// subject tree is searched at the floor itself. In symmetric mode a candidate is first
    /// checked against Sim(E, Q) ≤ w_p(E) + Σ of E's stimuli whose type Q has. Scoring stops
    /// as soon as even perfect matches of the remaining stimuli could not reach the floor.
    #[allow(clippy::too_many_arguments)]
    pub fn score(
        &self,
        p: &SimParams,
        topo: &Topology,
        kernel: &Kernel,
        pq: &Prepared,
        q: &Config,
        reps: &[Config],
        weights: &[f64],
        prepared: &[Prepared],
        scratch: &mut QueryScratch,
    ) -> f64 {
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
                .search(p, topo, pq, q, 0, floor, &mut s.stack, |r| {
                    if stamp[r as usize] != generation {
                        stamp[r as usize] = generation;
                        cand.push(r);
                    }
                });
        } else {
            // Sim ≤ 1 − w_i·(1 − M_i) for every query stimulus i (all other terms ≤ their
            // weight), so reaching the floor needs M_i ≥ β_i = 1 − (1 − floor)/w_i: every
            // stimulus with β_i > 0 must find the representative in its type's tree.
            let searched: Vec<(usize, f64)> = (0..k)
                .map(|i| (i, 1.0 - (1.0 - floor) / pq.w[i + 1].max(1e-300)))
                .filter(|&(_, b)| b > 0.0)
                .collect();
            if searched.is_empty() {
                // No stimulus weighs enough alone: at least one must reach
                // λ = (floor − w_p)/(1 − w_p) (pigeonhole).
                let level = (floor - w_p) / (1.0 - w_p);
                if level <= 0.0 {
                    s.candidates.extend(0..reps.len() as u32);
                } else {
                    for i in 0..k {
                        let tree = &self.stimuli[q.kinds[i].index()];
                        let (stamp, cand) = (&mut s.stamp, &mut s.candidates);
                        tree.search(p, topo, pq, q, i + 1, level, &mut s.stack, |r| {
                            if stamp[r as usize] != generation {
                                stamp[r as usize] = generation;
                                cand.push(r);
                            }
                        });
                    }
                }
            } else {
                // Count, per representative, the searched stimuli that found it; keep
                // those found by all.
                let need = searched.len() as u32;
                for (pass, &(i, level)) in searched.iter().enumerate() {
                    let tree = &self.stimuli[q.kinds[i].index()];
                    let pass = pass as u32;
                    let (stamp, count, cand) = (&mut s.stamp, &mut s.count, &mut s.candidates);
                    tree.search(p, topo, pq, q, i + 1, level, &mut s.stack, |r| {
                        let r = r as usize;
                        if pass == 0 {
                            if stamp[r] != generation {
                                stamp[r] = generation;
                                count[r] = 1;
                                cand.push(r as u32);
                            }
                        } else if stamp[r] == generation && count[r] == pass {
                            count[r] = pass + 1;
                        }
                    });
                }
                let count = &s.count;
                s.candidates.retain(|&r| count[r as usize] == need);
            }
        }
        s.candidates.sort_unstable();
        let mut present = [false; 2];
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
            let Some(v) = sim_reaching(p, topo, pq, q, &reps[r], floor) else {
                continue;
            };
            let v = match prepared.get(r) {
                Some(pe) if v >= floor => match sim_reaching(p, topo, pe, &reps[r], q, floor) {
                    Some(back) => v.min(back),
                    None => continue,
                },
                _ => v,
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
