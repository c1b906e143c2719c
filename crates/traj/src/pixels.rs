//! From image pixels to metres on the ground: a homography in the ETH/UCY convention, the
//! foot point of a box, and the scene made from boxes (the pixel formats, `mot.rs` and
//! `cvat.rs`, read boxes and hand them here).
//!
//! The convention (ETH's and UCY's `H.txt`): `H` maps a pixel, as the column vector
//! `[row, col, 1]` (row down from the image's top, column right from its left), to the
//! ground: `[X, Y, W] = H · [row, col, 1]`, metres `(X/W, Y/W)`. Row first: with
//! [`PixelOrder::ColRow`] the vector is `[col, row, 1]` instead (OpenCV's `x, y`).

use std::collections::BTreeMap;
use std::path::Path;

use crate::points::{Sample, Samples, scene_from_samples};
use crate::{ActionSet, Error, ImportReport, Scene, Vec2};

/// Which pixel coordinate comes first in the vector a homography multiplies.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
pub enum PixelOrder {
    /// `[row, col, 1]`: ETH's and UCY's `H.txt`.
    #[default]
    RowCol,
    /// `[col, row, 1]`: `x, y` as OpenCV's `findHomography` takes them.
    ColRow,
}

impl PixelOrder {
    /// Both, the default first.
    pub const ALL: [PixelOrder; 2] = [PixelOrder::RowCol, PixelOrder::ColRow];

    /// Its name (`--pixel-order`, Python's `pixel_order=`).
    pub fn name(self) -> &'static str {
        match self {
            Self::RowCol => "row-col",
            Self::ColRow => "col-row",
        }
    }

    /// What it is, in a line.
    pub fn about(self) -> &'static str {
        match self {
            Self::RowCol => "`[row, col, 1]`: ETH's and UCY's H.txt",
            Self::ColRow => "`[col, row, 1]`: OpenCV's x, y",
        }
    }
}

impl std::str::FromStr for PixelOrder {
    type Err = String;

    /// A [`PixelOrder::name`].
    fn from_str(s: &str) -> Result<Self, String> {
        Self::ALL
            .into_iter()
            .find(|o| o.name() == s)
            .ok_or_else(|| {
                format!(
                    "unknown pixel order `{s}`; expected row-col (ETH, UCY) or col-row (OpenCV)"
                )
            })
    }
}

/// An image-to-ground homography, row-major.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Homography {
    pub m: [[f64; 3]; 3],
    pub order: PixelOrder,
}

impl Homography {
    /// The homography of nine numbers (row-major), refused when it is not invertible.
    pub fn new(values: [f64; 9], order: PixelOrder) -> Result<Self, String> {
        if values.iter().any(|v| !v.is_finite()) {
            return Err("a homography's nine numbers must be finite".to_owned());
        }
        let m = [
            [values[0], values[1], values[2]],
            [values[3], values[4], values[5]],
            [values[6], values[7], values[8]],
        ];
        let det = m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
            - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
            + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
        let scale = values.iter().fold(0.0f64, |a, v| a.max(v.abs()));
        if !(det.abs() > 1e-12 * scale.powi(3)) {
            return Err(format!(
                "the homography is not invertible (determinant {det:e}): it cannot map the \
                 image to the ground"
            ));
        }
        Ok(Self { m, order })
    }

    /// Its nine numbers, row-major.
    pub fn values(&self) -> [f64; 9] {
        let m = &self.m;
        [
            m[0][0], m[0][1], m[0][2], m[1][0], m[1][1], m[1][2], m[2][0], m[2][1], m[2][2],
        ]
    }

    /// The ground point under pixel (`col`, `row`), metres; `None` where the pixel maps to
    /// infinity (on or above the horizon).
    pub fn ground(&self, col: f64, row: f64) -> Option<Vec2> {
        let (a, b) = match self.order {
            PixelOrder::RowCol => (row, col),
            PixelOrder::ColRow => (col, row),
        };
        let m = &self.m;
        let x = m[0][0] * a + m[0][1] * b + m[0][2];
        let y = m[1][0] * a + m[1][1] * b + m[1][2];
        let w = m[2][0] * a + m[2][1] * b + m[2][2];
        if w.abs() < 1e-12 {
            return None;
        }
        let p = Vec2::new(x / w, y / w);
        p.is_finite().then_some(p)
    }
}

/// Reads a homography file: nine numbers, row-major, separated by spaces, tabs, commas
/// or line breaks (the `H.txt` beside ETH and UCY).
pub fn read_homography(path: &Path, order: PixelOrder) -> Result<Homography, Error> {
    let text = std::fs::read_to_string(path).map_err(|source| Error::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let bad = |message: String| Error::Invalid {
        path: path.to_path_buf(),
        message,
    };
    let mut values = Vec::new();
    for (k, tok) in text
        .split(|c: char| c.is_whitespace() || c == ',')
        .filter(|t| !t.is_empty())
        .enumerate()
    {
        let v: f64 = tok.parse().map_err(|_| {
            bad(format!(
                "number {} of the homography is `{tok}`, not a number",
                k + 1
            ))
        })?;
        values.push(v);
    }
    let values: [f64; 9] = values.as_slice().try_into().map_err(|_| {
        bad(format!(
            "a homography is 9 numbers (3 rows of 3), found {}",
            values.len()
        ))
    })?;
    Homography::new(values, order).map_err(bad)
}

/// A box in pixels: left, top, right, bottom (`x1 ≤ x2`, `y1 ≤ y2`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PixelBox {
    pub left: f64,
    pub top: f64,
    pub right: f64,
    pub bottom: f64,
}

impl PixelBox {
    /// The foot point: the bottom centre, as (col, row).
    pub fn foot(&self) -> (f64, f64) {
        (0.5 * (self.left + self.right), self.bottom)
    }
}

/// How pixels reach the ground: an image-to-ground homography, or a full camera model
/// (which also gives each box a height).
#[derive(Debug, Clone, PartialEq)]
pub enum Ground {
    Homography(Homography),
    Camera(crate::camera::Camera),
}

impl From<Homography> for Ground {
    fn from(h: Homography) -> Self {
        Self::Homography(h)
    }
}

impl From<crate::camera::Camera> for Ground {
    fn from(c: crate::camera::Camera) -> Self {
        Self::Camera(c)
    }
}

impl Ground {
    /// The ground point under pixel (`col`, `row`), metres; `None` on or above the horizon.
    pub fn ground(&self, col: f64, row: f64) -> Option<Vec2> {
        match self {
            Self::Homography(h) => h.ground(col, row),
            Self::Camera(c) => c.ground(col, row),
        }
    }

    /// The height the box implies for a person standing on its foot point, metres (a
    /// camera model only: a homography knows no vertical).
    pub fn height(&self, b: &PixelBox) -> Option<f64> {
        match self {
            Self::Homography(_) => None,
            Self::Camera(c) => c.height(b.foot().0, b.bottom, b.top),
        }
    }
}

/// The heights people have: a box implying another one says the camera model (or the
/// box) is wrong.
pub const HUMAN_HEIGHT_M: (f64, f64) = (1.3, 2.2);

/// How pixel tracks become a scene.
#[derive(Debug, Clone, Copy)]
pub struct PixelOptions {
    /// The video's frame rate (the formats carry none).
    pub source_fps: f64,
    /// The scene's frame rate.
    pub fps: f64,
    /// Longer gaps between boxes split a track, seconds; fragments of one person that
    /// the tool split are joined across at most this gap.
    pub max_gap_s: f64,
    /// The width of the centred moving average over each track's foot points, seconds
    /// (0: no smoothing).
    pub smooth_s: f64,
    /// Whether fragments of one person are joined ([`PixelReport::joined`]).
    pub join: bool,
}

impl PixelOptions {
    /// The default smoothing: a box's foot jitters by a few pixels from frame to frame,
    /// which is centimetres on the ground and a walking speed that flickers.
    pub const SMOOTH_S: f64 = 0.4;
}

/// One box of a person at a video frame, with its action and where it was read.
#[derive(Debug, Clone, Copy)]
pub(crate) struct FrameBox {
    pub frame: i64,
    pub bbox: PixelBox,
    pub tag: u16,
    pub line: u64,
}

/// What a pixel reader leaves out, and why, for the import report.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Dropped {
    /// Boxes whose foot is on or above the horizon (the homography maps it to infinity,
    /// or the camera's ray meets the ground behind it).
    pub beyond_horizon: u64,
    /// Boxes the file marks as not to be used (MOT's `conf` 0).
    pub marked: u64,
    /// Boxes of something other than a person (MOT's class, KPF's type, a CVAT label
    /// the action map skips).
    pub not_person: u64,
}

impl std::fmt::Display for Dropped {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "boxes dropped: {} marked not to use, {} not a person, {} with the foot beyond the horizon",
            self.marked, self.not_person, self.beyond_horizon
        )
    }
}

/// What a pixel import did beyond the [`ImportReport`]: boxes dropped, fragments joined,
/// and with a camera model the heights the boxes imply.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct PixelReport {
    pub dropped: Dropped,
    /// Fragments joined to the one before them: (the person's id, the fragment's id).
    pub joined: Vec<(String, String)>,
    /// Every box's implied height, metres (a camera model only), sorted.
    pub heights: Vec<f64>,
    /// Box frames that two activities claimed at once (KPF): the one read first kept them.
    pub overlapping: u64,
}

impl PixelReport {
    /// Its lines: drops, joins, and the heights with a warning when they are not human.
    pub fn lines(&self) -> Vec<String> {
        let mut out = vec![self.dropped.to_string()];
        let mut joins = format!("fragments joined: {}", self.joined.len());
        if !self.joined.is_empty() {
            let shown: Vec<String> = self
                .joined
                .iter()
                .take(5)
                .map(|(p, f)| format!("{f} into {p}"))
                .collect();
            joins.push_str(&format!(
                " ({}{})",
                shown.join(", "),
                if self.joined.len() > 5 { ", …" } else { "" }
            ));
        }
        out.push(joins);
        if self.overlapping > 0 {
            out.push(format!(
                "{} box frames in two activities at once: the activity read first kept them",
                self.overlapping
            ));
        }
        if let Some(&median) = self.heights.get(self.heights.len() / 2) {
            let (lo, hi) = HUMAN_HEIGHT_M;
            let outside = self
                .heights
                .iter()
                .filter(|h| !(lo..=hi).contains(*h))
                .count();
            out.push(format!(
                "box heights: median {median:.2} m; {outside} of {} outside {lo}–{hi} m",
                self.heights.len()
            ));
            if !(lo..=hi).contains(&median) || outside * 10 > self.heights.len() {
                out.push(format!(
                    "warning: the boxes imply people {median:.2} m tall (median), {:.0}% of them \
                     outside the {lo}–{hi} m people are: is the camera model right (its \
                     units metres, the ground z = 0)?",
                    100.0 * outside as f64 / self.heights.len() as f64
                ));
            }
        }
        out
    }
}

/// One ground sample of a fragment, at a video frame.
#[derive(Debug, Clone, Copy)]
struct Foot {
    frame: i64,
    pos: Vec2,
    tag: u16,
    line: u64,
}

/// The centred moving average of `feet` (sorted by frame) over `half` frames each side,
/// the window shrunk near a track's ends and gaps so that it stays centred.
fn smooth(feet: &mut [Foot], half: i64, max_gap: i64) {
    if half < 1 || feet.len() < 3 {
        return;
    }
    // Runs without a gap longer than `max_gap`: smoothing does not reach across one.
    let mut start = 0;
    for i in 1..=feet.len() {
        if i < feet.len() && feet[i].frame - feet[i - 1].frame <= max_gap {
            continue;
        }
        let run: Vec<Foot> = feet[start..i].to_vec();
        let (f0, f1) = (run[0].frame, run[run.len() - 1].frame);
        for (k, s) in run.iter().enumerate() {
            let w = half.min(s.frame - f0).min(f1 - s.frame);
            if w == 0 {
                continue;
            }
            let (mut sum, mut n) = (Vec2::ZERO, 0.0);
            let mut j = k;
            while j > 0 && run[j - 1].frame >= s.frame - w {
                j -= 1;
            }
            while j < run.len() && run[j].frame <= s.frame + w {
                sum += run[j].pos;
                n += 1.0;
                j += 1;
            }
            feet[start + k].pos = sum / n;
        }
        start = i;
    }
}

/// The farthest a fragment may start from where the one before it was heading, metres:
/// `JOIN_RADIUS_M.0 + JOIN_RADIUS_M.1 · gap` (the gap in seconds).
pub const JOIN_RADIUS_M: (f64, f64) = (0.3, 0.5);

/// The most a person's velocity may change across a join, m/s (each end's velocity over
/// its half second nearest the gap).
pub const JOIN_SPEED_CHANGE_MPS: f64 = 1.0;

/// A fragment's velocity over its half second at one end (`last`: the end, else the
/// start), m/s; `None` for a single sample.
fn end_velocity(f: &[Foot], source_fps: f64, last: bool) -> Option<Vec2> {
    let span = (0.5 * source_fps).round().max(1.0) as i64;
    let (a, b) = if last {
        let b = f[f.len() - 1];
        let a = f
            .iter()
            .rev()
            .find(|s| b.frame - s.frame >= span)
            .unwrap_or(&f[0]);
        (*a, b)
    } else {
        let a = f[0];
        let b = f
            .iter()
            .find(|s| s.frame - a.frame >= span)
            .unwrap_or(&f[f.len() - 1]);
        (a, *b)
    };
    (b.frame != a.frame).then(|| (b.pos - a.pos) * source_fps / (b.frame - a.frame) as f64)
}

/// Joins fragments of one person that the tool split: a fragment that starts at most
/// `max_gap` frames after another ends, within [`JOIN_RADIUS_M`] of where the earlier one
/// was heading and at a velocity within [`JOIN_SPEED_CHANGE_MPS`] of its, nearest first,
/// each end used once. Fragments that overlap in time, and co-actors (`apart`), are never
/// joined, nor the chains they belong to.
fn join_fragments(
    frags: BTreeMap<String, Vec<Foot>>,
    max_gap: i64,
    source_fps: f64,
    apart: &[(String, String)],
    joined: &mut Vec<(String, String)>,
) -> BTreeMap<String, Vec<Foot>> {
    let ids: Vec<&String> = frags.keys().collect();
    let index: BTreeMap<&String, usize> = ids.iter().enumerate().map(|(i, id)| (*id, i)).collect();
    let feet: Vec<&Vec<Foot>> = frags.values().collect();
    let mut candidates: Vec<(f64, usize, usize)> = Vec::new();
    let mut by_start: Vec<usize> = (0..ids.len()).collect();
    by_start.sort_by_key(|&i| (feet[i][0].frame, i));
    for a in 0..ids.len() {
        let fa = feet[a];
        let (end, last) = (fa[fa.len() - 1].frame, fa[fa.len() - 1].pos);
        let va = end_velocity(fa, source_fps, true);
        let v = va.unwrap_or(Vec2::ZERO);
        let from = by_start.partition_point(|&i| feet[i][0].frame <= end);
        for &b in &by_start[from..] {
            let start = feet[b][0].frame;
            if start - end > max_gap {
                break;
            }
            let dt = (start - end) as f64 / source_fps;
            let d = (feet[b][0].pos - (last + v * dt)).length();
            let turned = match (va, end_velocity(feet[b], source_fps, false)) {
                (Some(va), Some(vb)) => (vb - va).length() > JOIN_SPEED_CHANGE_MPS,
                _ => false,
            };
            if d <= JOIN_RADIUS_M.0 + JOIN_RADIUS_M.1 * dt && !turned {
                candidates.push((d, a, b));
            }
        }
    }
    candidates.sort_by(|x, y| x.0.total_cmp(&y.0).then((x.1, x.2).cmp(&(y.1, y.2))));
    // chain[i]: the chain fragment i is in (its first fragment); members per chain.
    let mut chain: Vec<usize> = (0..ids.len()).collect();
    let mut members: Vec<Vec<usize>> = (0..ids.len()).map(|i| vec![i]).collect();
    let (mut has_next, mut has_prev) = (vec![false; ids.len()], vec![false; ids.len()]);
    let apart: std::collections::BTreeSet<(usize, usize)> = apart
        .iter()
        .filter_map(|(x, y)| Some((*index.get(x)?, *index.get(y)?)))
        .flat_map(|(x, y)| [(x, y), (y, x)])
        .collect();
    for (_, a, b) in candidates {
        let (ca, cb) = (chain[a], chain[b]);
        if has_next[a] || has_prev[b] || ca == cb {
            continue;
        }
        let kept_apart = members[ca]
            .iter()
            .any(|&x| members[cb].iter().any(|&y| apart.contains(&(x, y))));
        // `a` ends its chain and `b` starts its own, after `a` ends: the two never overlap.
        if kept_apart {
            continue;
        }
        has_next[a] = true;
        has_prev[b] = true;
        let moved = std::mem::take(&mut members[cb]);
        for &m in &moved {
            chain[m] = ca;
        }
        members[ca].extend(moved);
        joined.push((ids[ca].clone(), ids[b].clone()));
    }
    let mut out = BTreeMap::new();
    for (c, m) in members.iter().enumerate() {
        if m.is_empty() {
            continue;
        }
        let mut all: Vec<Foot> = m.iter().flat_map(|&i| feet[i].iter().copied()).collect();
        all.sort_by_key(|f| f.frame);
        out.insert(ids[c].clone(), all);
    }
    out
}

/// What a pixel reader read: each person's boxes (by id, video frames), the tags they
/// name, and the pairs of ids that are two people (a KPF activity's co-actors).
#[derive(Debug, Default)]
pub(crate) struct Boxes {
    pub actions: ActionSet,
    pub by_id: BTreeMap<String, Vec<FrameBox>>,
    pub apart: Vec<(String, String)>,
}

/// The scene of `read`'s boxes on the ground under `g`: feet smoothed, fragments joined
/// (never two kept apart), then resampled at `o.fps`.
pub(crate) fn scene_from_boxes(
    path: &Path,
    read: Boxes,
    g: &Ground,
    o: PixelOptions,
    report: &mut ImportReport,
    pixels: &mut PixelReport,
) -> Result<Scene, Error> {
    let Boxes {
        actions,
        by_id: boxes,
        apart,
    } = read;
    let max_gap = (o.max_gap_s * o.source_fps + 1e-9).floor() as i64;
    let half = (0.5 * o.smooth_s * o.source_fps).round() as i64;
    let (mut boxes_in, mut boxes_behind) = (0u64, 0u64);
    let mut frags: BTreeMap<String, Vec<Foot>> = BTreeMap::new();
    for (id, mut bs) in boxes {
        bs.sort_by_key(|b| (b.frame, b.line));
        let mut out = Vec::with_capacity(bs.len());
        for b in bs {
            boxes_in += 1;
            let (col, row) = b.bbox.foot();
            let Some(pos) = g.ground(col, row) else {
                pixels.dropped.beyond_horizon += 1;
                boxes_behind += 1;
                continue;
            };
            // A box of no height (a point, as some trackers write) implies none.
            if b.bbox.bottom - b.bbox.top >= 1.0
                && let Some(h) = g.height(&b.bbox)
            {
                pixels.heights.push(h);
            }
            out.push(Foot {
                frame: b.frame,
                pos,
                tag: b.tag,
                line: b.line,
            });
        }
        smooth(&mut out, half, max_gap);
        if !out.is_empty() {
            frags.insert(id, out);
        }
    }
    pixels.heights.sort_by(f64::total_cmp);
    if frags.is_empty() {
        if let Ground::Camera(_) = g
            && boxes_behind == boxes_in
            && boxes_in > 0
        {
            return Err(Error::Invalid {
                path: path.to_path_buf(),
                message: format!(
                    "the camera model puts the ground behind the camera: not one of the {boxes_in} \
                     boxes' foot points looks at the ground z = 0 in front of it (is t the \
                     translation −R·C, not the centre C, and the world's z up?)"
                ),
            });
        }
        return Err(Error::Empty {
            path: path.to_path_buf(),
            expected: "boxes whose foot points map onto the ground".to_owned(),
        });
    }
    if o.join {
        frags = join_fragments(frags, max_gap, o.source_fps, &apart, &mut pixels.joined);
    }
    let samples: Samples = frags
        .into_iter()
        .map(|(id, feet)| {
            let s = feet
                .into_iter()
                .map(|f| Sample {
                    t: f.frame as f64 / o.source_fps,
                    pos: f.pos,
                    line: f.line,
                    tag: f.tag,
                })
                .collect();
            (id, s)
        })
        .collect();
    let mut scene = Scene::new(&crate::csv_io::stem(path), o.fps);
    scene.actions = actions;
    scene_from_samples(
        path,
        scene,
        samples,
        1.0 / o.source_fps,
        o.max_gap_s,
        report,
    )
}

/// The readers' tests' camera: metres = (0.01·row, 0.01·col), and a video at `fps`.
#[cfg(test)]
pub(crate) fn test_camera(fps: f64) -> (Ground, PixelOptions) {
    let h = Homography::new(
        [0.01, 0.0, 0.0, 0.0, 0.01, 0.0, 0.0, 0.0, 1.0],
        PixelOrder::RowCol,
    )
    .unwrap();
    let o = PixelOptions {
        source_fps: fps,
        fps,
        max_gap_s: 0.5,
        smooth_s: 0.0,
        join: false,
    };
    (h.into(), o)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn feet(id_frames: &[(i64, f64, f64)]) -> Vec<Foot> {
        id_frames
            .iter()
            .map(|&(frame, x, y)| Foot {
                frame,
                pos: Vec2::new(x, y),
                tag: 0,
                line: frame as u64,
            })
            .collect()
    }

    #[test]
    fn smoothing_averages_jitter_keeps_a_straight_walk_and_the_ends() {
        // A straight walk at 0.04 m a frame with ±0.05 m of jitter across it.
        let raw: Vec<(i64, f64, f64)> = (0..40)
            .map(|f| (f, 0.04 * f as f64, if f % 2 == 0 { 0.05 } else { -0.05 }))
            .collect();
        let mut f = feet(&raw);
        smooth(&mut f, 5, 10);
        // The ends stay; inside, the jitter is gone to within 1/11 of it and x is kept.
        assert_eq!(f[0].pos, Vec2::new(0.0, 0.05));
        assert_eq!(f[39].pos, raw[39].1 * Vec2::X + raw[39].2 * Vec2::Y);
        for s in &f[5..35] {
            assert!((s.pos.x - 0.04 * s.frame as f64).abs() < 1e-9, "{s:?}");
            assert!(s.pos.y.abs() <= 0.05 / 11.0 + 1e-12, "{s:?}");
        }
        // No smoothing across a gap longer than the limit: each run keeps its ends.
        let mut f = feet(&[
            (0, 0.0, 0.0),
            (1, 1.0, 0.0),
            (2, 2.0, 0.0),
            (50, 9.0, 0.0),
            (51, 9.5, 0.0),
        ]);
        smooth(&mut f, 5, 10);
        assert_eq!(f[2].pos.x, 2.0);
        assert_eq!(f[3].pos.x, 9.0);
    }

    #[test]
    fn fragments_are_joined_where_the_walk_goes_on_but_never_co_actors() {
        // Person a walks +x at 1 m/s (25 fps) and is lost at frame 24; b picks up at frame
        // 35 where a was heading; c starts at the same time 3 m away.
        let walk = |f0: i64, f1: i64, x0: f64, y: f64| -> Vec<(i64, f64, f64)> {
            (f0..=f1)
                .map(|f| (f, x0 + (f - f0) as f64 / 25.0, y))
                .collect()
        };
        let frags = |apart: &[(String, String)]| {
            let mut m = BTreeMap::new();
            m.insert("a".to_owned(), feet(&walk(0, 24, 0.0, 0.0)));
            m.insert("b".to_owned(), feet(&walk(35, 60, 1.4, 0.05)));
            m.insert("c".to_owned(), feet(&walk(35, 60, 1.4, 3.0)));
            let mut joined = Vec::new();
            let out = join_fragments(m, 25, 25.0, apart, &mut joined);
            (out, joined)
        };
        let (out, joined) = frags(&[]);
        assert_eq!(joined, vec![("a".to_owned(), "b".to_owned())]);
        assert_eq!(out.keys().collect::<Vec<_>>(), ["a", "c"]);
        assert_eq!(out["a"].len(), 25 + 26);
        // Co-actors of one activity are two people.
        let (out, joined) = frags(&[("a".to_owned(), "b".to_owned())]);
        assert!(joined.is_empty());
        assert_eq!(out.len(), 3);
        // One who starts where a was heading but walks back the way a came is another.
        let mut m = BTreeMap::new();
        m.insert("a".to_owned(), feet(&walk(0, 24, 0.0, 0.0)));
        let back: Vec<(i64, f64, f64)> = (35..=60)
            .map(|f| (f, 1.4 - (f - 35) as f64 / 25.0, 0.0))
            .collect();
        m.insert("b".to_owned(), feet(&back));
        let mut joined = Vec::new();
        assert_eq!(join_fragments(m, 25, 25.0, &[], &mut joined).len(), 2);
        // Past the gap limit nothing is joined.
        let mut m = BTreeMap::new();
        m.insert("a".to_owned(), feet(&walk(0, 24, 0.0, 0.0)));
        m.insert("b".to_owned(), feet(&walk(60, 70, 2.4, 0.0)));
        let mut joined = Vec::new();
        assert_eq!(join_fragments(m, 25, 25.0, &[], &mut joined).len(), 2);
    }

    #[test]
    fn the_eth_convention_is_row_first_and_a_singular_matrix_is_refused() {
        // Metres = (0.02·row, 0.03·col + 1).
        let h = Homography::new(
            [0.02, 0.0, 0.0, 0.0, 0.03, 1.0, 0.0, 0.0, 1.0],
            PixelOrder::RowCol,
        )
        .unwrap();
        assert_eq!(h.ground(100.0, 50.0), Some(Vec2::new(1.0, 4.0)));
        let h = Homography {
            order: PixelOrder::ColRow,
            ..h
        };
        assert_eq!(h.ground(100.0, 50.0), Some(Vec2::new(2.0, 2.5)));
        let e = Homography::new(
            [1.0, 2.0, 3.0, 2.0, 4.0, 6.0, 0.0, 0.0, 1.0],
            PixelOrder::RowCol,
        )
        .unwrap_err();
        assert!(e.contains("not invertible"), "{e}");
        // The horizon: W = 0.
        let h = Homography::new(
            [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.01, 0.0, -1.0],
            PixelOrder::RowCol,
        )
        .unwrap();
        assert_eq!(h.ground(5.0, 100.0), None);
        assert_eq!(
            PixelBox {
                left: 10.0,
                top: 20.0,
                right: 30.0,
                bottom: 80.0
            }
            .foot(),
            (20.0, 80.0)
        );
    }
}
