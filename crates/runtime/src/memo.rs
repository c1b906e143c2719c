//! The kernel evidence at the price of a table (`docs/runtime.md`, "The evidence
//! table"): a configuration is quantised into a key, and the edge scores of the key's
//! canonical configuration, computed once by the exact query, stand for those of every
//! configuration with that key.
//!
//! Positions at t are quantised in log-polar cells around the subject (the similarity's
//! tolerance r_min grows with the distance to the subject, so the cells do too), each
//! trajectory's motion by its displacement over the history. The canonical configuration
//! puts every trajectory at its cells' centres, moving in a straight line, so a key's
//! scores depend on the key alone: never on which agent, frame or thread met it first.
//! That keeps fits the same at any thread count and after a restore, whatever the table
//! holds.

use std::collections::HashMap;
use std::sync::Mutex;

use crowdfit_extract::{Config, StimKind};

/// How finely a configuration is quantised.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Quant {
    /// Angle cells at t, radians.
    pub angle_rad: f64,
    /// Ratio of consecutive distance cells at t.
    pub dist_ratio: f64,
    /// Distances below this are one cell, metres.
    pub near_m: f64,
    /// Cells of a trajectory's displacement over the history, metres.
    pub motion_m: f64,
}

impl Quant {
    /// The table's resolution: sectors of 30°, rings growing by half from 0.3 m, and
    /// motion in cells of 0.35 m over the history (about 0.7 m/s). Chosen on matrix rows
    /// against the exact query, for the densest (students003), where coarser cells lost
    /// TV beyond 2 standard errors (`docs/results.md`, "The evidence table").
    pub const DEFAULT: Quant = Quant {
        angle_rad: std::f64::consts::PI / 6.0,
        dist_ratio: 1.5,
        near_m: 0.3,
        motion_m: 0.35,
    };
}

/// The cell of `v` in cells of `size` centred on 0, 2·size, …
fn cell(v: f64, size: f64) -> i32 {
    (v / size).round().clamp(-1e6, 1e6) as i32
}

/// The sector of angle `a` in [0, 2π) in sectors of `size` starting at 0.
fn sector(a: f64, size: f64) -> i32 {
    (a / size).floor().clamp(0.0, 1e6) as i32
}

/// The key of `cfg` from `node`, with `valid` the out-edges to score (a bit each),
/// `tags` whether the similarity compares tags (then each trajectory's tag at t counts).
pub(crate) fn key_of(
    q: &Quant,
    node: u16,
    valid: u64,
    tags: bool,
    cfg: &Config,
    out: &mut Vec<i32>,
) {
    out.clear();
    out.push(i32::from(node));
    out.push(valid as i32);
    out.push((valid >> 32) as i32);
    let n = usize::from(cfg.n);
    let first = |i: usize| cfg.pos[i * n];
    let last = |i: usize| cfg.pos[i * n + n - 1];
    // The subject: at the origin at t; its motion.
    let s0 = first(0);
    let sl = last(0);
    out.push(cell(sl[0] - s0[0], q.motion_m));
    out.push(cell(sl[1] - s0[1], q.motion_m));
    if tags {
        out.push(i32::from(cfg.tags[n - 1]));
    }
    let start = out.len();
    let mut stims: Vec<[i32; 6]> = Vec::with_capacity(cfg.stimuli());
    for s in 0..cfg.stimuli() {
        let i = s + 1;
        let p = last(i);
        let d = (p[0] * p[0] + p[1] * p[1]).sqrt();
        let ring = if d < q.near_m {
            0
        } else {
            1 + ((d / q.near_m).ln() / q.dist_ratio.ln()).floor() as i32
        };
        let sector = if d < q.near_m {
            0
        } else {
            sector(p[0].atan2(p[1]) + std::f64::consts::PI, q.angle_rad)
        };
        let o = first(i);
        let kind = cfg.kinds[s] as i32;
        // A person's motion relative to the subject's (a companion walking alongside
        // is still, whatever the pace).
        let (mx, my) = if cfg.kinds[s] == StimKind::Poi {
            (0, 0)
        } else {
            (
                cell(p[0] - o[0] - (sl[0] - s0[0]), q.motion_m),
                cell(p[1] - o[1] - (sl[1] - s0[1]), q.motion_m),
            )
        };
        let tag = if tags {
            i32::from(cfg.tags[i * n + n - 1])
        } else {
            0
        };
        stims.push([kind, ring, sector, mx, my, tag]);
    }
    stims.sort_unstable();
    for s in &stims {
        out.extend_from_slice(s);
    }
    let _ = start;
}

/// The canonical configuration of a key made by [`key_of`] from a configuration of `n`
/// samples per trajectory.
pub(crate) fn canonical(q: &Quant, key: &[i32], n: usize, tags: bool, out: &mut Config) {
    out.n = n as u8;
    out.kinds.clear();
    out.pos.clear();
    out.tags.clear();
    let centre = |c: i32, size: f64| f64::from(c) * size;
    let line = |out: &mut Config, at: [f64; 2], motion: [f64; 2], tag: u16| {
        for k in 0..n {
            // Oldest first; the last at t.
            let back = if n > 1 {
                1.0 - k as f64 / (n - 1) as f64
            } else {
                0.0
            };
            out.pos
                .push([at[0] - motion[0] * back, at[1] - motion[1] * back]);
            out.tags.push(tag);
        }
    };
    let mut i = 3;
    let subject_motion = [centre(key[i], q.motion_m), centre(key[i + 1], q.motion_m)];
    i += 2;
    let subject_tag = if tags {
        i += 1;
        key[i - 1] as u16
    } else {
        0
    };
    line(out, [0.0, 0.0], subject_motion, subject_tag);
    for s in key[i..].chunks_exact(6) {
        let kind = StimKind::ALL
            .into_iter()
            .find(|k| *k as i32 == s[0])
            .unwrap_or(StimKind::Person);
        let (d, a) = if s[1] == 0 {
            (0.5 * q.near_m, 0.0)
        } else {
            (
                q.near_m * q.dist_ratio.powf(f64::from(s[1] - 1) + 0.5),
                (f64::from(s[2]) + 0.5) * q.angle_rad - std::f64::consts::PI,
            )
        };
        let at = [d * a.sin(), d * a.cos()];
        let motion = if kind == StimKind::Poi {
            [0.0, 0.0]
        } else {
            [
                subject_motion[0] + centre(s[3], q.motion_m),
                subject_motion[1] + centre(s[4], q.motion_m),
            ]
        };
        out.kinds.push(kind);
        line(out, at, motion, s[5] as u16);
    }
}

/// Entries per shard before the shard is emptied (the values are the key's own, so
/// emptying changes only what the next lookups cost).
const SHARD_ENTRIES: usize = 1 << 14;
const SHARDS: usize = 16;

/// One shard: quantised key → the edge scores of its canonical configuration.
type Shard = Mutex<HashMap<Box<[i32]>, Box<[f64]>>>;

/// The table: key → the edge scores of its canonical configuration, shared by every
/// fitter of a graph.
#[derive(Default)]
pub(crate) struct Table {
    shards: [Shard; SHARDS],
}

impl std::fmt::Debug for Table {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("Table")
    }
}

fn shard_of(key: &[i32]) -> usize {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &k in key {
        h = (h ^ k as u32 as u64).wrapping_mul(0x0000_0100_0000_01b3);
    }
    (h >> 59) as usize % SHARDS
}

impl Table {
    /// The scores of `key`, copied into `out`; false when the table does not hold it.
    pub fn get(&self, key: &[i32], out: &mut Vec<f64>) -> bool {
        let s = self.shards[shard_of(key)]
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner);
        match s.get(key) {
            Some(v) => {
                out.clear();
                out.extend_from_slice(v);
                true
            }
            None => false,
        }
    }

    /// Holds `scores` for `key`.
    pub fn put(&self, key: &[i32], scores: &[f64]) {
        let mut s = self.shards[shard_of(key)]
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner);
        if s.len() >= SHARD_ENTRIES {
            s.clear();
        }
        s.insert(key.into(), scores.into());
    }
}
