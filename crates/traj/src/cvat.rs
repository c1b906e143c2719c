//! CVAT's "CVAT for video 1.1" XML export: `<track id label>` elements of
//! `<box frame xtl ytl xbr ybr outside occluded keyframe>` in pixels, each box with its
//! `<attribute name>value</attribute>`s. Frames between two keyframes that the file leaves
//! out are interpolated linearly, as CVAT does, with the earlier keyframe's attributes; an
//! `outside` box ends the person's presence until the next box inside (the frames before
//! it are interpolated toward it, as current CVAT does). Actions come from
//! an attribute named `action` whose values are tag names, or through an [`ActionMap`]
//! (attribute values and label names to tags). The XML has no frame rate: the caller gives
//! the video's.

use std::collections::BTreeMap;
use std::path::Path;

use crate::pixels::{
    Boxes, FrameBox, Ground, PixelBox, PixelOptions, PixelReport, scene_from_boxes,
};
use crate::{ActionSet, Error, ImportReport, NONE, Scene};

/// How a CVAT export's attributes and labels become tags, from a small text file: one
/// rule a line, `#` comments.
///
/// ```text
/// attribute activity talking    talk_left   # boxes whose `activity` is `talking`
/// attribute activity on_phone   phone
/// attribute activity walking    none
/// label     phoning_person      phone       # every box of tracks labelled so
/// label     car                 skip        # tracks that are not people
/// activity  person_talks_to_person  talk    # KPF activities (kpf.rs)
/// activity  person_enters_vehicle   skip
/// ```
///
/// An attribute the map names must take only values it lists: another is an error. Without
/// a map, the attribute `action` gives the tag by its value (empty or `none`: no action).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ActionMap {
    /// (attribute, value) → tag.
    pub attributes: BTreeMap<(String, String), String>,
    /// label → tag, or `skip`.
    pub labels: BTreeMap<String, String>,
    /// KPF activity name → tag, `none` or `skip`; when the map lists any, every activity
    /// read must be listed.
    pub activities: BTreeMap<String, String>,
}

impl ActionMap {
    /// Reads a map file.
    pub fn read(path: &Path) -> Result<Self, Error> {
        let text = std::fs::read_to_string(path).map_err(|source| Error::Io {
            path: path.to_path_buf(),
            source,
        })?;
        Self::parse(path, &text)
    }

    /// A map from its text; `path` names it in errors.
    pub fn parse(path: &Path, text: &str) -> Result<Self, Error> {
        let mut map = ActionMap::default();
        for (k, raw) in text.lines().enumerate() {
            let line = raw.split('#').next().unwrap_or("").trim();
            if line.is_empty() {
                continue;
            }
            let f: Vec<&str> = line.split_whitespace().collect();
            match f.as_slice() {
                ["attribute", name, value, tag] => {
                    map.attributes
                        .insert(((*name).to_owned(), (*value).to_owned()), (*tag).to_owned());
                }
                ["label", name, tag] => {
                    map.labels.insert((*name).to_owned(), (*tag).to_owned());
                }
                ["activity", name, tag] => {
                    map.activities.insert((*name).to_owned(), (*tag).to_owned());
                }
                _ => {
                    return Err(Error::Malformed {
                        path: path.to_path_buf(),
                        line: k as u64 + 1,
                        message: format!(
                            "expected `attribute NAME VALUE TAG`, `label NAME TAG` or `activity NAME TAG`, found `{line}`"
                        ),
                    });
                }
            }
        }
        Ok(map)
    }

    /// Whether the map says anything about attribute `name`.
    fn maps_attribute(&self, name: &str) -> bool {
        self.attributes.keys().any(|(n, _)| n == name)
    }
}

/// Whether `text` looks like a CVAT XML export.
pub fn looks_like_cvat(text: &str) -> bool {
    let head: String = text.chars().take(4096).collect();
    head.contains("<annotations") && (head.contains("<version>") || head.contains("<track"))
}

/// One box as read, before interpolation.
#[derive(Debug, Clone)]
struct Read {
    frame: i64,
    bbox: PixelBox,
    outside: bool,
    keyframe: bool,
    tag: u16,
    line: u64,
}

/// Reads a "CVAT for video 1.1" export; `path` names it in errors and the scene.
pub fn read_cvat_str(
    path: &Path,
    text: &str,
    map: Option<&ActionMap>,
    g: &Ground,
    o: PixelOptions,
) -> Result<(Scene, ImportReport, PixelReport), Error> {
    let doc = roxmltree::Document::parse(text).map_err(|e| Error::Malformed {
        path: path.to_path_buf(),
        line: u64::from(e.pos().row),
        message: format!("not XML: {e}"),
    })?;
    let root = doc.root_element();
    if root.tag_name().name() != "annotations" {
        return Err(Error::Invalid {
            path: path.to_path_buf(),
            message: format!(
                "not a CVAT export: the root element is <{}>, not <annotations>",
                root.tag_name().name()
            ),
        });
    }
    let line_of = |n: roxmltree::Node<'_, '_>| u64::from(doc.text_pos_at(n.range().start).row);
    let bad = |line: u64, message: String| Error::Malformed {
        path: path.to_path_buf(),
        line,
        message,
    };
    let tracks: Vec<_> = root
        .children()
        .filter(|n| n.has_tag_name("track"))
        .collect();
    if tracks.is_empty() {
        let images = root.children().any(|n| n.has_tag_name("image"));
        return Err(Error::Invalid {
            path: path.to_path_buf(),
            message: if images {
                "a \"CVAT for images\" export (boxes per image, no tracks): export the task \
                 as \"CVAT for video 1.1\""
                    .to_owned()
            } else {
                "a CVAT export with no <track>".to_owned()
            },
        });
    }
    let mut actions = ActionSet::new();
    let mut report = ImportReport::default();
    let mut boxes: BTreeMap<String, Vec<FrameBox>> = BTreeMap::new();
    let mut pixels = PixelReport::default();
    for (k, track) in tracks.into_iter().enumerate() {
        let tline = line_of(track);
        // Exports of early CVAT releases (JAAD's) number no tracks: their order does.
        let number = k.to_string();
        let id = track.attribute("id").unwrap_or(&number);
        let label = track.attribute("label").unwrap_or("");
        let label_tag = map.and_then(|m| m.labels.get(label));
        if label_tag.is_some_and(|t| t == "skip") {
            pixels.dropped.not_person +=
                track.children().filter(|n| n.has_tag_name("box")).count() as u64;
            continue;
        }
        let mut read: Vec<Read> = Vec::new();
        for b in track.children().filter(|n| n.has_tag_name("box")) {
            let line = line_of(b);
            let num = |name: &str| -> Result<f64, Error> {
                let v = b
                    .attribute(name)
                    .ok_or_else(|| bad(line, format!("a <box> of track {id} without `{name}`")))?;
                v.parse::<f64>()
                    .ok()
                    .filter(|v| v.is_finite())
                    .ok_or_else(|| {
                        bad(
                            line,
                            format!("`{name}` of track {id} is `{v}`, not a number"),
                        )
                    })
            };
            let flag = |name: &str| b.attribute(name) == Some("1");
            let frame = num("frame")?;
            if frame.fract() != 0.0 || frame.abs() > crate::resample::MAX_FRAME as f64 {
                return Err(bad(
                    line,
                    format!("track {id}: frame `{frame}` is not a whole frame"),
                ));
            }
            let bbox = PixelBox {
                left: num("xtl")?,
                top: num("ytl")?,
                right: num("xbr")?,
                bottom: num("ybr")?,
            };
            if bbox.right < bbox.left || bbox.bottom < bbox.top {
                return Err(bad(
                    line,
                    format!(
                        "track {id}, frame {frame}: a box with xbr {} < xtl {} or ybr {} < ytl \
                         {} (x2 < x1)",
                        bbox.right, bbox.left, bbox.bottom, bbox.top
                    ),
                ));
            }
            let mut tag = match label_tag {
                Some(t) => actions.intern(t),
                None => NONE,
            };
            for a in b.children().filter(|n| n.has_tag_name("attribute")) {
                let name = a.attribute("name").unwrap_or("");
                let value = a.text().unwrap_or("").trim();
                match map {
                    Some(m) if m.maps_attribute(name) => {
                        let t = m
                            .attributes
                            .get(&(name.to_owned(), value.to_owned()))
                            .ok_or_else(|| {
                                let known: Vec<&str> = m
                                    .attributes
                                    .keys()
                                    .filter(|(n, _)| n == name)
                                    .map(|(_, v)| v.as_str())
                                    .collect();
                                bad(
                                    line_of(a),
                                    format!(
                                        "track {id}, frame {frame}: attribute `{name}` is \
                                         `{value}`, which the action map does not list \
                                         (it lists {})",
                                        known.join(", ")
                                    ),
                                )
                            })?;
                        if t != "none" {
                            tag = actions.intern(t);
                        }
                    }
                    None if name == "action" && !value.is_empty() && value != "none" => {
                        tag = actions.intern(value);
                    }
                    _ => {}
                }
            }
            report.rows += 1;
            read.push(Read {
                frame: frame as i64,
                bbox,
                outside: flag("outside"),
                keyframe: b.attribute("keyframe") != Some("0"),
                tag,
                line,
            });
        }
        read.sort_by_key(|r| (r.frame, r.line));
        if let Some(w) = read.windows(2).find(|w| w[0].frame == w[1].frame) {
            return Err(Error::DuplicateRow {
                path: path.to_path_buf(),
                line: w[1].line,
                id: id.to_owned(),
                frame: w[1].frame,
                first_line: w[0].line,
            });
        }
        // Keyframes further apart than a track may be long are an error, not frames to
        // fill in (a frame number typed wrong would ask for billions).
        if let Some(w) = read
            .windows(2)
            .find(|w| w[1].frame - w[0].frame > crate::resample::MAX_TRACK_FRAMES)
        {
            return Err(bad(
                w[1].line,
                format!(
                    "track {id}: keyframes at frames {} and {} are more than {} frames apart \
                     (46 hours at 25 fps): is a frame number wrong?",
                    w[0].frame,
                    w[1].frame,
                    crate::resample::MAX_TRACK_FRAMES
                ),
            ));
        }
        let out = interpolate(&read);
        if out.is_empty() {
            return Err(bad(
                tline,
                format!("track {id} has no frames with the person in view (no <box> inside)"),
            ));
        }
        boxes.insert(id.to_owned(), out);
    }
    let read = Boxes {
        actions,
        by_id: boxes,
        apart: Vec::new(),
    };
    let scene = scene_from_boxes(path, read, g, o, &mut report, &mut pixels)?;
    Ok((scene, report, pixels))
}

/// The boxes of one track at every frame it is in view: the ones read, and between two
/// keyframes the frames the file leaves out, linearly, with the earlier one's tag (up to a
/// keyframe marked outside too).
fn interpolate(read: &[Read]) -> Vec<FrameBox> {
    let mut out = Vec::new();
    for (k, r) in read.iter().enumerate() {
        if r.outside {
            continue;
        }
        out.push(FrameBox {
            frame: r.frame,
            bbox: r.bbox,
            tag: r.tag,
            line: r.line,
        });
        let Some(next) = read.get(k + 1) else {
            continue;
        };
        if !(r.keyframe && next.keyframe) {
            continue;
        }
        // Toward a keyframe the person leaves at too, as CVAT's own interpolation does
        // (`TrackManager.get_interpolated_shapes`; releases before 2.x held the shape).
        let span = (next.frame - r.frame) as f64;
        for f in r.frame + 1..next.frame {
            let u = (f - r.frame) as f64 / span;
            let lerp = |a: f64, b: f64| a + (b - a) * u;
            out.push(FrameBox {
                frame: f,
                bbox: PixelBox {
                    left: lerp(r.bbox.left, next.bbox.left),
                    top: lerp(r.bbox.top, next.bbox.top),
                    right: lerp(r.bbox.right, next.bbox.right),
                    bottom: lerp(r.bbox.bottom, next.bbox.bottom),
                },
                tag: r.tag,
                line: r.line,
            });
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Metres = (0.01·row, 0.01·col): a box's foot at (col, row) lands at (row, col)/100.
    fn h() -> Ground {
        crate::pixels::test_camera(10.0).0
    }

    fn o() -> PixelOptions {
        crate::pixels::test_camera(10.0).1
    }

    fn bx(frame: i64, x: f64, outside: bool, key: bool, action: &str) -> String {
        format!(
            r#"<box frame="{frame}" keyframe="{}" outside="{}" occluded="0" xtl="{x}" ytl="100" xbr="{}" ybr="300" z_order="0"><attribute name="action">{action}</attribute></box>"#,
            u8::from(key),
            u8::from(outside),
            x + 40.0
        )
    }

    fn doc(tracks: &[(&str, &str, Vec<String>)]) -> String {
        let mut s = String::from(
            "<?xml version=\"1.0\" encoding=\"utf-8\"?>\n<annotations><version>1.1</version>\
             <meta><task><name>t</name><mode>interpolation</mode></task></meta>\n",
        );
        for (id, label, boxes) in tracks {
            s.push_str(&format!(
                "<track id=\"{id}\" label=\"{label}\" source=\"manual\">\n"
            ));
            for b in boxes {
                s.push_str(b);
                s.push('\n');
            }
            s.push_str("</track>\n");
        }
        s.push_str("</annotations>\n");
        s
    }

    #[test]
    fn keyframes_are_interpolated_and_outside_ends_the_presence() {
        let text = doc(&[(
            "0",
            "person",
            vec![
                bx(0, 100.0, false, true, "none"),
                bx(10, 200.0, false, true, "phone"),
                bx(14, 200.0, true, true, "phone"),
                bx(30, 300.0, false, true, "none"),
                bx(31, 310.0, false, true, "none"),
            ],
        )]);
        let (s, report, _) = read_cvat_str(Path::new("t.xml"), &text, None, &h(), o()).unwrap();
        assert_eq!(report.rows, 5);
        // Frames 0..=13, then 30..=31 (split at the gap the outside box left).
        assert_eq!(s.people.len(), 2, "{:?}", s.people);
        let first = &s.people[0];
        assert_eq!((first.start_frame, first.len()), (0, 14));
        // Frame 5 is halfway between the keyframes: the foot at col 170, row 300.
        assert!((first.positions[5] - crate::Vec2::new(3.0, 1.7)).length() < 1e-9);
        let phone = s.actions.id("phone").unwrap();
        assert_eq!(first.tags[9], NONE);
        assert!(first.tags[10..].iter().all(|&t| t == phone));
        assert_eq!(s.people[1].start_frame, 30);
    }

    #[test]
    fn an_action_map_names_tags_and_refuses_values_it_does_not_list() {
        let map = ActionMap::parse(
            Path::new("map.txt"),
            "attribute action standing none  # a comment\nattribute action texting phone\nlabel car skip\n",
        )
        .unwrap();
        let text = doc(&[
            (
                "0",
                "person",
                vec![
                    bx(0, 0.0, false, true, "texting"),
                    bx(1, 0.0, false, true, "standing"),
                ],
            ),
            ("1", "car", vec![bx(0, 500.0, false, true, "standing")]),
        ]);
        let (s, _, _) = read_cvat_str(Path::new("t.xml"), &text, Some(&map), &h(), o()).unwrap();
        assert_eq!(s.people.len(), 1, "the car is skipped");
        assert_eq!(s.actions.name(s.people[0].tags[0]), "phone");
        assert_eq!(s.people[0].tags[1], NONE);
        let text = doc(&[("0", "person", vec![bx(0, 0.0, false, true, "dancing")])]);
        let e = read_cvat_str(Path::new("t.xml"), &text, Some(&map), &h(), o()).unwrap_err();
        let m = e.to_string();
        assert!(
            m.contains("`dancing`") && m.contains("does not list") && m.contains("t.xml:4"),
            "{m}"
        );
        let e = ActionMap::parse(Path::new("map.txt"), "attribute action\n").unwrap_err();
        assert!(e.to_string().contains("map.txt:1"), "{e}");
    }

    #[test]
    fn bad_boxes_and_empty_tracks_are_errors_naming_the_line() {
        let flipped = doc(&[(
            "7",
            "person",
            vec![r#"<box frame="3" keyframe="1" outside="0" xtl="50" ytl="10" xbr="40" ybr="90"></box>"#.to_owned()],
        )]);
        let m = read_cvat_str(Path::new("t.xml"), &flipped, None, &h(), o())
            .unwrap_err()
            .to_string();
        assert!(
            m.contains("t.xml:4") && m.contains("x2 < x1") && m.contains("track 7"),
            "{m}"
        );
        let empty = doc(&[("2", "person", vec![bx(0, 0.0, true, true, "none")])]);
        let m = read_cvat_str(Path::new("t.xml"), &empty, None, &h(), o())
            .unwrap_err()
            .to_string();
        assert!(m.contains("track 2 has no frames"), "{m}");
        let images =
            "<annotations><version>1.1</version><image id=\"0\" name=\"a.png\"/></annotations>";
        let m = read_cvat_str(Path::new("t.xml"), images, None, &h(), o())
            .unwrap_err()
            .to_string();
        assert!(m.contains("CVAT for video 1.1"), "{m}");
        let m = read_cvat_str(Path::new("t.xml"), "<annotations><track", None, &h(), o())
            .unwrap_err()
            .to_string();
        assert!(m.contains("not XML"), "{m}");
        assert!(looks_like_cvat(&flipped) && !looks_like_cvat("1,2,3,4,5,6"));
    }
}
