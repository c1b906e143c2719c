//! MOTChallenge text (`gt.txt`, `det.txt`, a tracker's output): one box a line,
//! `frame, id, bb_left, bb_top, bb_width, bb_height, conf, …` in pixels, frames from 1.
//! Ground truth's 7th column is a flag (0: not to be used) and its 8th, when there, the
//! class (1 pedestrian, 7 static person); a tracker writes a score and −1s. Boxes reach
//! the ground through a homography (`pixels.rs`); the format has no actions.

use std::collections::BTreeMap;
use std::path::Path;

use crate::pixels::{
    Boxes, FrameBox, Ground, PixelBox, PixelOptions, PixelReport, scene_from_boxes,
};
use crate::{Error, ImportReport, NONE, Scene};

/// Whether `text` looks like MOTChallenge: its first line of content is at least six
/// comma-separated numbers.
pub fn looks_like_mot(text: &str) -> bool {
    let Some(line) = text.lines().map(str::trim).find(|l| !l.is_empty()) else {
        return false;
    };
    let fields: Vec<&str> = line.split(',').map(str::trim).collect();
    fields.len() >= 6 && fields.iter().all(|f| f.parse::<f64>().is_ok())
}

/// Reads MOTChallenge text; `path` names it in errors and the scene.
pub fn read_mot_str(
    path: &Path,
    text: &str,
    g: &Ground,
    o: PixelOptions,
) -> Result<(Scene, ImportReport, PixelReport), Error> {
    crate::limits::check_lines(path, text.as_bytes())?;
    let mut report = ImportReport::default();
    let mut pixels = PixelReport::default();
    let mut boxes: BTreeMap<String, Vec<FrameBox>> = BTreeMap::new();
    for (k, raw) in text.lines().enumerate() {
        let line = k as u64 + 1;
        let raw = raw.trim();
        if raw.is_empty() {
            continue;
        }
        let bad = |message: String| Error::Malformed {
            path: path.to_path_buf(),
            line,
            message,
        };
        let fields: Vec<&str> = raw.split(',').map(str::trim).collect();
        if fields.len() < 6 {
            return Err(bad(format!(
                "expected at least 6 comma-separated fields (frame, id, bb_left, bb_top, \
                 bb_width, bb_height), found {}",
                fields.len()
            )));
        }
        let num = |i: usize, what: &str| -> Result<f64, Error> {
            fields[i]
                .parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| {
                    bad(format!(
                        "{what} must be a finite number, found `{}`",
                        fields[i]
                    ))
                })
        };
        let whole = |i: usize, what: &str| -> Result<i64, Error> {
            let v = num(i, what)?;
            if v.fract() != 0.0 || v.abs() > crate::resample::MAX_FRAME as f64 {
                return Err(bad(format!(
                    "{what} must be a whole number, found `{}`",
                    fields[i]
                )));
            }
            Ok(v as i64)
        };
        let frame = whole(0, "frame")?;
        let id = whole(1, "id")?;
        let (left, top, w, hgt) = (
            num(2, "bb_left")?,
            num(3, "bb_top")?,
            num(4, "bb_width")?,
            num(5, "bb_height")?,
        );
        if w < 0.0 || hgt < 0.0 {
            return Err(bad(format!(
                "a box of width {w} and height {hgt}: its right edge is left of its left one \
                 (x2 < x1) or its bottom above its top"
            )));
        }
        report.rows += 1;
        if fields.len() > 6 && num(6, "conf")? == 0.0 {
            pixels.dropped.marked += 1;
            continue;
        }
        if fields.len() > 7 {
            let class = num(7, "class")?;
            if !(class == -1.0 || class == 1.0 || class == 7.0) {
                pixels.dropped.not_person += 1;
                continue;
            }
        }
        boxes.entry(id.to_string()).or_default().push(FrameBox {
            frame,
            bbox: PixelBox {
                left,
                top,
                right: left + w,
                bottom: top + hgt,
            },
            tag: NONE,
            line,
        });
    }
    if report.rows == 0 {
        return Err(Error::Empty {
            path: path.to_path_buf(),
            expected: "MOTChallenge lines `frame, id, bb_left, bb_top, bb_width, bb_height, …`"
                .to_owned(),
        });
    }
    let read = Boxes {
        by_id: boxes,
        ..Boxes::default()
    };
    let scene = scene_from_boxes(path, read, g, o, &mut report, &mut pixels)?;
    Ok((scene, report, pixels))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn h() -> Ground {
        crate::pixels::test_camera(25.0).0
    }

    fn o() -> PixelOptions {
        crate::pixels::test_camera(25.0).1
    }

    #[test]
    fn ground_truth_flags_and_classes_drop_boxes_and_the_foot_is_the_bottom_centre() {
        // MOT16's gt.txt: frame, id, left, top, width, height, flag, class, visibility.
        let text = "1,1,100,50,40,150,1,1,1.0\n2,1,102,50,40,150,1,1,1.0\n\
                    1,2,300,60,30,120,0,1,0.5\n1,3,500,60,30,120,1,3,1.0\n\
                    3,1,104,50,40,150,1,1,1.0\n";
        assert!(looks_like_mot(text));
        let (s, report, dropped) = read_mot_str(Path::new("gt.txt"), text, &h(), o()).unwrap();
        assert_eq!(report.rows, 5);
        assert_eq!((dropped.dropped.marked, dropped.dropped.not_person), (1, 1));
        assert_eq!(s.people.len(), 1);
        // Foot: col 100 + 20, row 50 + 150.
        assert!((s.people[0].positions[0] - crate::Vec2::new(2.0, 1.2)).length() < 1e-9);
        assert_eq!(s.people[0].start_frame, 1);
        // A tracker's output: score and -1s.
        let (s, ..) = read_mot_str(
            Path::new("t.txt"),
            "1,5,10,10,5,20,0.9,-1,-1,-1\n",
            &h(),
            o(),
        )
        .unwrap();
        assert_eq!(s.people.len(), 1);
    }

    #[test]
    fn a_negative_width_or_a_short_line_is_an_error_naming_the_line() {
        let m = read_mot_str(
            Path::new("gt.txt"),
            "1,1,10,10,5,20,1\n2,1,10,10,-5,20,1\n",
            &h(),
            o(),
        )
        .unwrap_err()
        .to_string();
        assert!(m.contains("gt.txt:2") && m.contains("x2 < x1"), "{m}");
        let m = read_mot_str(Path::new("gt.txt"), "1,1,10\n", &h(), o())
            .unwrap_err()
            .to_string();
        assert!(m.contains("gt.txt:1") && m.contains("at least 6"), "{m}");
        let m = read_mot_str(Path::new("gt.txt"), "1.5,1,10,10,5,20\n", &h(), o())
            .unwrap_err()
            .to_string();
        assert!(m.contains("whole number"), "{m}");
        assert!(!looks_like_mot("frame,id,kind,x,y,action\n"));
    }
}
