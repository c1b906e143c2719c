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

/// How pixel tracks become a scene.
#[derive(Debug, Clone, Copy)]
pub struct PixelOptions {
    /// The video's frame rate (the formats carry none).
    pub source_fps: f64,
    /// The scene's frame rate.
    pub fps: f64,
    /// Longer gaps between boxes split a track, seconds.
    pub max_gap_s: f64,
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
    /// Boxes whose foot maps to infinity under the homography.
    pub beyond_horizon: u64,
    /// Boxes the file marks as not to be used (MOT's `conf` 0).
    pub marked: u64,
    /// Boxes of something other than a person (MOT's class, when it is given).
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

/// The scene of `boxes` (per person id, video frames) on the ground under `h`.
pub(crate) fn scene_from_boxes(
    path: &Path,
    actions: ActionSet,
    boxes: BTreeMap<String, Vec<FrameBox>>,
    h: &Homography,
    o: PixelOptions,
    report: &mut ImportReport,
    dropped: &mut Dropped,
) -> Result<Scene, Error> {
    let mut samples: Samples = BTreeMap::new();
    for (id, bs) in boxes {
        let mut out = Vec::with_capacity(bs.len());
        for b in bs {
            let (col, row) = b.bbox.foot();
            let Some(pos) = h.ground(col, row) else {
                dropped.beyond_horizon += 1;
                continue;
            };
            out.push(Sample {
                t: b.frame as f64 / o.source_fps,
                pos,
                line: b.line,
                tag: b.tag,
            });
        }
        if !out.is_empty() {
            samples.insert(id, out);
        }
    }
    if samples.is_empty() {
        return Err(Error::Empty {
            path: path.to_path_buf(),
            expected: "boxes whose foot points map onto the ground".to_owned(),
        });
    }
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
pub(crate) fn test_camera(fps: f64) -> (Homography, PixelOptions) {
    let h = Homography::new(
        [0.01, 0.0, 0.0, 0.0, 0.01, 0.0, 0.0, 0.0, 1.0],
        PixelOrder::RowCol,
    )
    .unwrap();
    let o = PixelOptions {
        source_fps: fps,
        fps,
        max_gap_s: 0.5,
    };
    (h, o)
}

#[cfg(test)]
mod tests {
    use super::*;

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
