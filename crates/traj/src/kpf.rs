//! DIVA's KPF (KWIVER Packet Format), as MEVA and VIRAT ship their annotations: three
//! YAML files of one record a line beside each other,
//!
//! - `NAME.geom.yml`: `- { geom: { id1: TRACK, ts0: FRAME, g0: x1 y1 x2 y2, … } }`, a box
//!   in pixels per track and frame;
//! - `NAME.types.yml`: `- { types: { id1: TRACK, cset3: { person: 1.0 } } }`, what each
//!   track is (only people are read; without the file every track is);
//! - `NAME.activities.yml`: `- { act: { act2: { person_talks_to_person: 1.0 }, id2: ID,
//!   timespan: [{ tsr0: [A, B] }], actors: [{ id1: TRACK, timespan: [{ tsr0: [A, B] }] },
//!   …] } }`, each activity with its actors and their frame spans.
//!
//! The packets are KWIVER's (`arrows/kpf` documentation): `idN` an id in domain N, `ts0` a
//! frame number, `g0` a box in pixels, `tsr0` a frame range, `actN` an activity. Records
//! written bare (`{ id1: …, ts0: …, g0: … }`, the documentation's examples) are read as
//! well; `meta` records are skipped. An activity becomes its actors' tag over their spans:
//! by its name, or through the action map's `activity NAME TAG` lines. Co-actors of an
//! activity are two people, so their fragments are never joined.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

use crate::cvat::ActionMap;
use crate::pixels::{
    Boxes, FrameBox, Ground, PixelBox, PixelOptions, PixelReport, scene_from_boxes,
};
use crate::{ActionSet, Error, ImportReport, NONE, Scene};

/// The three files of a KPF annotation, found from any one of them by its name.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct KpfFiles {
    pub geom: PathBuf,
    /// `None` when absent: every track is a person.
    pub types: Option<PathBuf>,
    /// `None` when absent: no actions.
    pub activities: Option<PathBuf>,
}

const SUFFIXES: [&str; 3] = [".geom.yml", ".types.yml", ".activities.yml"];

/// Whether `path`'s name is a KPF file's (`*.geom.yml`, `*.types.yml`,
/// `*.activities.yml`).
pub fn is_kpf_name(path: &Path) -> bool {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().to_ascii_lowercase())
        .unwrap_or_default();
    SUFFIXES.iter().any(|s| name.ends_with(s))
}

/// Whether `text` looks like KPF geometry: a record with a box `g0` and a frame `ts0`.
pub fn looks_like_kpf(text: &str) -> bool {
    text.lines().take(200).any(|l| {
        let l = l.trim_start().trim_start_matches('-').trim_start();
        l.starts_with('{') && l.contains("g0:") && l.contains("ts0:")
    })
}

impl KpfFiles {
    /// The annotation `path` belongs to: its `geom` file must exist, the others may not.
    /// A file named otherwise is geometry alone.
    pub fn of(path: &Path) -> Result<Self, Error> {
        let name = path
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        let lower = name.to_ascii_lowercase();
        let Some(stem) = SUFFIXES
            .iter()
            .find(|s| lower.ends_with(*s))
            .map(|s| &name[..name.len() - s.len()])
        else {
            return Ok(Self {
                geom: path.to_path_buf(),
                types: None,
                activities: None,
            });
        };
        let sibling = |suffix: &str| path.with_file_name(format!("{stem}{suffix}"));
        let geom = sibling(".geom.yml");
        if !geom.is_file() {
            return Err(Error::Invalid {
                path: path.to_path_buf(),
                message: format!(
                    "a KPF annotation needs its geometry, {}, which is not there",
                    geom.display()
                ),
            });
        }
        let present = |p: PathBuf| p.is_file().then_some(p);
        Ok(Self {
            geom,
            types: present(sibling(".types.yml")),
            activities: present(sibling(".activities.yml")),
        })
    }

    /// The files in a fixed order (geometry, types, activities), those present.
    pub fn paths(&self) -> Vec<&Path> {
        std::iter::once(self.geom.as_path())
            .chain(self.types.as_deref())
            .chain(self.activities.as_deref())
            .collect()
    }
}

/// A value of KPF's YAML subset: flow mappings, flow sequences and scalars.
#[derive(Debug, Clone, PartialEq)]
enum Y {
    Map(Vec<(String, Y)>),
    Seq(Vec<Y>),
    Str(String),
}

impl Y {
    fn get(&self, key: &str) -> Option<&Y> {
        match self {
            Y::Map(m) => m.iter().find(|(k, _)| k == key).map(|(_, v)| v),
            _ => None,
        }
    }

    fn str(&self) -> Option<&str> {
        match self {
            Y::Str(s) => Some(s),
            _ => None,
        }
    }
}

/// One record of a file, with the line it starts on.
struct Record {
    line: u64,
    value: Y,
}

/// A reader of one file's records.
struct Parser<'a> {
    path: &'a Path,
    s: &'a [u8],
    i: usize,
    line: u64,
}

impl<'a> Parser<'a> {
    fn bad(&self, message: String) -> Error {
        Error::Malformed {
            path: self.path.to_path_buf(),
            line: self.line,
            message,
        }
    }

    fn peek(&self) -> Option<u8> {
        self.s.get(self.i).copied()
    }

    fn bump(&mut self) -> Option<u8> {
        let c = self.peek()?;
        self.i += 1;
        if c == b'\n' {
            self.line += 1;
        }
        Some(c)
    }

    /// Skips spaces, line breaks (inside a record) and comments.
    fn space(&mut self) {
        while let Some(c) = self.peek() {
            match c {
                b' ' | b'\t' | b'\r' | b'\n' => {
                    self.bump();
                }
                b'#' => {
                    while self.peek().is_some_and(|c| c != b'\n') {
                        self.bump();
                    }
                }
                _ => break,
            }
        }
    }

    fn expect(&mut self, c: u8) -> Result<(), Error> {
        self.space();
        if self.peek() == Some(c) {
            self.bump();
            Ok(())
        } else {
            let found = self.peek().map(|c| (c as char).to_string());
            Err(self.bad(format!(
                "expected `{}`, found {}",
                c as char,
                found.map_or("the end of the file".to_owned(), |f| format!("`{f}`"))
            )))
        }
    }

    /// The records of the file: `- { … }` or `{ … }`, `meta` ones skipped.
    fn records(mut self) -> Result<Vec<Record>, Error> {
        let mut out = Vec::new();
        loop {
            self.space();
            let Some(c) = self.peek() else {
                return Ok(out);
            };
            if c == b'-' {
                self.bump();
                self.space();
            }
            let line = self.line;
            if self.peek() != Some(b'{') {
                return Err(self.bad(
                    "expected a record `- { … }` (KPF is one YAML flow mapping a line)".to_owned(),
                ));
            }
            if self.is_meta() {
                self.skip_value()?;
                continue;
            }
            let value = self.value()?;
            out.push(Record { line, value });
        }
    }

    /// Whether the mapping starting here is a `meta` record (whose text may hold any
    /// characters: it is skipped, not parsed).
    fn is_meta(&self) -> bool {
        let rest = &self.s[self.i + 1..];
        let start = rest
            .iter()
            .position(|c| !c.is_ascii_whitespace())
            .unwrap_or(rest.len());
        rest[start..].starts_with(b"meta:")
    }

    /// Skips a bracketed value whole, by its brackets and quotes.
    fn skip_value(&mut self) -> Result<(), Error> {
        let start = self.line;
        let mut depth = 0usize;
        let mut quote: Option<u8> = None;
        while let Some(c) = self.bump() {
            match (quote, c) {
                (Some(q), c) if c == q => quote = None,
                (Some(_), b'\\') => {
                    self.bump();
                }
                (Some(_), _) => {}
                (None, b'"' | b'\'') => quote = Some(c),
                (None, b'{' | b'[') => depth += 1,
                (None, b'}' | b']') => {
                    depth -= 1;
                    if depth == 0 {
                        return Ok(());
                    }
                }
                _ => {}
            }
        }
        self.line = start;
        Err(self.bad("a record that is never closed (a `{` without its `}`)".to_owned()))
    }

    /// The items of a bracketed value opened here by `open` and closed by `close`, each
    /// read by `item`, commas between them skipped; the other closer, or the end of the
    /// file, is an error.
    fn items(
        &mut self,
        open: u8,
        close: u8,
        mut item: impl FnMut(&mut Self) -> Result<(), Error>,
    ) -> Result<(), Error> {
        self.bump();
        let other = if close == b'}' { b']' } else { b'}' };
        loop {
            self.space();
            match self.peek() {
                Some(c) if c == close => {
                    self.bump();
                    return Ok(());
                }
                Some(b',') => {
                    self.bump();
                }
                Some(c) if c == other => {
                    return Err(self.bad(format!(
                        "a `{}` closed by `{}`",
                        open as char, other as char
                    )));
                }
                None => {
                    return Err(self.bad(format!(
                        "a `{}` without its `{}`",
                        open as char, close as char
                    )));
                }
                _ => item(self)?,
            }
        }
    }

    fn value(&mut self) -> Result<Y, Error> {
        self.space();
        match self.peek() {
            Some(b'{') => {
                let mut m = Vec::new();
                self.items(b'{', b'}', |p| {
                    let key = p.scalar(b":")?;
                    if key.is_empty() {
                        return Err(p.bad("a mapping with an empty key".to_owned()));
                    }
                    p.expect(b':')?;
                    m.push((key, p.value()?));
                    Ok(())
                })?;
                Ok(Y::Map(m))
            }
            Some(b'[') => {
                let mut v = Vec::new();
                self.items(b'[', b']', |p| {
                    v.push(p.value()?);
                    Ok(())
                })?;
                Ok(Y::Seq(v))
            }
            _ => Ok(Y::Str(self.scalar(b",}]")?)),
        }
    }

    /// A scalar: quoted, or plain up to one of `stop` (or a line break), trimmed.
    fn scalar(&mut self, stop: &[u8]) -> Result<String, Error> {
        self.space();
        if let Some(q @ (b'"' | b'\'')) = self.peek() {
            self.bump();
            let mut out = Vec::new();
            loop {
                match self.bump() {
                    None => return Err(self.bad("a quoted string that is never closed".to_owned())),
                    Some(b'\\') if q == b'"' => {
                        if let Some(c) = self.bump() {
                            out.push(c);
                        }
                    }
                    Some(c) if c == q => break,
                    Some(c) => out.push(c),
                }
            }
            return String::from_utf8(out)
                .map_err(|_| self.bad("text that is not UTF-8".to_owned()));
        }
        let start = self.i;
        while let Some(c) = self.peek() {
            if stop.contains(&c) || c == b'\n' || c == b'{' || c == b'[' {
                break;
            }
            self.bump();
        }
        let text = std::str::from_utf8(&self.s[start..self.i])
            .map_err(|_| self.bad("text that is not UTF-8".to_owned()))?;
        Ok(text.trim().to_owned())
    }
}

fn parse(path: &Path, text: &str) -> Result<Vec<Record>, Error> {
    crate::limits::check_lines(path, text.as_bytes())?;
    Parser {
        path,
        s: text.as_bytes(),
        i: 0,
        line: 1,
    }
    .records()
}

/// The record's body: the inner mapping of `{ KIND: { … } }`, or a bare record itself
/// when it has `key` (the documentation's form).
fn body<'y>(r: &'y Record, kind: &str, key: &str) -> Option<&'y Y> {
    match &r.value {
        Y::Map(m) if m.len() == 1 && m[0].0 == kind => Some(&m[0].1),
        v if v.get(key).is_some() => Some(v),
        _ => None,
    }
}

/// The first key of a mapping starting with `prefix` and a domain number (`act2`, `tsr0`).
fn domain_key<'y>(v: &'y Y, prefix: &str) -> Option<(&'y str, &'y Y)> {
    let Y::Map(m) = v else { return None };
    m.iter()
        .find(|(k, _)| {
            k.strip_prefix(prefix)
                .is_some_and(|d| !d.is_empty() && d.bytes().all(|b| b.is_ascii_digit()))
        })
        .map(|(k, v)| (k.as_str(), v))
}

/// A mapping's name of highest confidence (`{ person: 1.0 }`), or a plain name.
fn best_name(v: &Y) -> Option<String> {
    match v {
        Y::Str(s) => Some(s.clone()),
        Y::Map(m) => m
            .iter()
            .map(|(k, v)| {
                (
                    k,
                    v.str().and_then(|s| s.parse::<f64>().ok()).unwrap_or(0.0),
                )
            })
            .fold(None::<(&String, f64)>, |best, (k, c)| match best {
                Some((_, b)) if b >= c => best,
                _ => Some((k, c)),
            })
            .map(|(k, _)| k.clone()),
        Y::Seq(_) => None,
    }
}

/// The frame ranges of a `timespan: [{ tsr0: [A, B] }, …]`.
fn spans(v: &Y) -> Option<Vec<(i64, i64)>> {
    let Y::Seq(items) = v else { return None };
    items
        .iter()
        .map(|t| {
            let Y::Seq(ab) = t.get("tsr0")? else {
                return None;
            };
            let n = |y: &Y| y.str()?.parse::<f64>().ok().filter(|v| v.fract() == 0.0);
            match ab.as_slice() {
                [a, b] => Some((n(a)? as i64, n(b)? as i64)),
                _ => None,
            }
        })
        .collect()
}

/// Reads a KPF annotation (its three files, found from any of them) onto the ground.
pub fn read_kpf(
    path: &Path,
    map: Option<&ActionMap>,
    g: &Ground,
    o: PixelOptions,
) -> Result<(Scene, ImportReport, PixelReport), Error> {
    let files = KpfFiles::of(path)?;
    let read = |p: &Path| {
        std::fs::read_to_string(p).map_err(|source| Error::Io {
            path: p.to_path_buf(),
            source,
        })
    };
    let geom = read(&files.geom)?;
    let types = files
        .types
        .as_deref()
        .map(|p| read(p).map(|t| (p, t)))
        .transpose()?;
    let acts = files
        .activities
        .as_deref()
        .map(|p| read(p).map(|t| (p, t)))
        .transpose()?;
    read_kpf_str(
        (&files.geom, &geom),
        types.as_ref().map(|(p, t)| (*p, t.as_str())),
        acts.as_ref().map(|(p, t)| (*p, t.as_str())),
        map,
        g,
        o,
    )
}

/// [`read_kpf`] from the files' texts, each with the path that names it in errors.
pub fn read_kpf_str(
    geom: (&Path, &str),
    types: Option<(&Path, &str)>,
    activities: Option<(&Path, &str)>,
    map: Option<&ActionMap>,
    g: &Ground,
    o: PixelOptions,
) -> Result<(Scene, ImportReport, PixelReport), Error> {
    let (gpath, gtext) = geom;
    let mut report = ImportReport::default();
    let mut pixels = PixelReport::default();
    // What each track is: people only, when the types say.
    let mut people: Option<BTreeSet<String>> = None;
    let mut typed = BTreeSet::new();
    if let Some((tpath, ttext)) = types {
        let mut set = BTreeSet::new();
        for r in parse(tpath, ttext)? {
            let Some(b) = body(&r, "types", "id1") else {
                continue;
            };
            let id = b
                .get("id1")
                .and_then(Y::str)
                .ok_or_else(|| Error::Malformed {
                    path: tpath.to_path_buf(),
                    line: r.line,
                    message: "a type record without `id1`, the track it names".to_owned(),
                })?;
            let kind = b
                .get("cset3")
                .or_else(|| b.get("obj_type"))
                .and_then(best_name)
                .unwrap_or_default();
            typed.insert(id.to_owned());
            if kind.eq_ignore_ascii_case("person") {
                set.insert(id.to_owned());
            }
        }
        people = Some(set);
    }
    let mut boxes: BTreeMap<String, Vec<(FrameBox, u64)>> = BTreeMap::new();
    for r in parse(gpath, gtext)? {
        let Some(b) = body(&r, "geom", "g0") else {
            continue;
        };
        let bad = |message: String| Error::Malformed {
            path: gpath.to_path_buf(),
            line: r.line,
            message,
        };
        let field = |k: &str| {
            b.get(k)
                .and_then(Y::str)
                .ok_or_else(|| bad(format!("a geometry record without `{k}`")))
        };
        let id = field("id1")?;
        let frame = field("ts0")?;
        let frame = frame
            .parse::<f64>()
            .ok()
            .filter(|f| f.fract() == 0.0 && f.abs() <= crate::resample::MAX_FRAME as f64)
            .ok_or_else(|| {
                bad(format!(
                    "`ts0` must be a whole frame number, found `{frame}`"
                ))
            })?;
        let g0 = field("g0")?;
        let v: Vec<f64> = g0
            .split_whitespace()
            .map(|t| t.parse::<f64>().ok().filter(|v| v.is_finite()))
            .collect::<Option<_>>()
            .filter(|v: &Vec<f64>| v.len() == 4)
            .ok_or_else(|| {
                bad(format!(
                    "`g0` must be four numbers `x1 y1 x2 y2`, found `{g0}`"
                ))
            })?;
        let bbox = PixelBox {
            left: v[0],
            top: v[1],
            right: v[2],
            bottom: v[3],
        };
        if bbox.right < bbox.left || bbox.bottom < bbox.top {
            return Err(bad(format!(
                "track {id}, frame {frame}: a box `{g0}` with x2 < x1 or y2 < y1"
            )));
        }
        report.rows += 1;
        if people.as_ref().is_some_and(|p| !p.contains(id)) {
            pixels.dropped.not_person += 1;
            continue;
        }
        boxes.entry(id.to_owned()).or_default().push((
            FrameBox {
                frame: frame as i64,
                bbox,
                tag: NONE,
                line: r.line,
            },
            0,
        ));
    }
    if report.rows == 0 {
        return Err(Error::Empty {
            path: gpath.to_path_buf(),
            expected: "KPF geometry records `- { geom: { id1: …, ts0: …, g0: x1 y1 x2 y2 } }`"
                .to_owned(),
        });
    }
    for (id, bs) in &mut boxes {
        bs.sort_by_key(|(b, _)| (b.frame, b.line));
        if let Some(w) = bs.windows(2).find(|w| w[0].0.frame == w[1].0.frame) {
            return Err(Error::DuplicateRow {
                path: gpath.to_path_buf(),
                line: w[1].0.line,
                id: id.clone(),
                frame: w[1].0.frame,
                first_line: w[0].0.line,
            });
        }
    }
    let mut actions = ActionSet::new();
    let mut apart = Vec::new();
    if let Some((apath, atext)) = activities {
        for r in parse(apath, atext)? {
            let Some(b) = body(&r, "act", "actors") else {
                continue;
            };
            let bad = |message: String| Error::Malformed {
                path: apath.to_path_buf(),
                line: r.line,
                message,
            };
            let (_, act) = domain_key(b, "act")
                .ok_or_else(|| bad("an activity without `actN`, its name".to_owned()))?;
            let name = best_name(act).ok_or_else(|| bad("an activity with no name".to_owned()))?;
            let tag = match map {
                Some(m) if !m.activities.is_empty() => {
                    m.activities.get(&name).cloned().ok_or_else(|| {
                        bad(format!(
                            "activity `{name}`, which the action map does not list (it lists {})",
                            m.activities.keys().cloned().collect::<Vec<_>>().join(", ")
                        ))
                    })?
                }
                _ => name.clone(),
            };
            let whole = b.get("timespan").and_then(spans);
            let Some(Y::Seq(actors)) = b.get("actors") else {
                return Err(bad(format!("activity `{name}` has no `actors` list")));
            };
            let mut ids = Vec::new();
            for a in actors {
                let id = a
                    .get("id1")
                    .and_then(Y::str)
                    .ok_or_else(|| bad(format!("an actor of `{name}` without `id1`")))?;
                ids.push(id.to_owned());
                let known = boxes.contains_key(id);
                let not_person =
                    typed.contains(id) && people.as_ref().is_some_and(|p| !p.contains(id));
                if !known && !not_person {
                    return Err(bad(format!(
                        "activity `{name}` names actor {id}, which has no geometry in {}",
                        gpath.display()
                    )));
                }
                if tag == "skip" || !known {
                    continue;
                }
                let span = a
                    .get("timespan")
                    .and_then(spans)
                    .or_else(|| whole.clone())
                    .ok_or_else(|| bad(format!("actor {id} of `{name}` has no `timespan`")))?;
                let t = if tag == "none" {
                    NONE
                } else {
                    actions.intern(&tag)
                };
                let Some(bs) = boxes.get_mut(id) else {
                    continue;
                };
                for (lo, hi) in span {
                    for (fb, set_at) in bs.iter_mut() {
                        if fb.frame < lo || fb.frame > hi {
                            continue;
                        }
                        // Two activities at once: the one read first keeps the frame.
                        if *set_at == 0 {
                            fb.tag = t;
                            *set_at = r.line;
                        } else if *set_at != r.line {
                            pixels.overlapping += 1;
                        }
                    }
                }
            }
            for (i, x) in ids.iter().enumerate() {
                for y in &ids[i + 1..] {
                    if x != y {
                        apart.push((x.clone(), y.clone()));
                    }
                }
            }
        }
    }
    let read = Boxes {
        actions,
        by_id: boxes
            .into_iter()
            .map(|(id, bs)| (id, bs.into_iter().map(|(b, _)| b).collect()))
            .collect(),
        apart,
    };
    let scene = scene_from_boxes(gpath, read, g, o, &mut report, &mut pixels)?;
    Ok((scene, report, pixels))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn h() -> Ground {
        crate::pixels::test_camera(10.0).0
    }

    fn o() -> PixelOptions {
        crate::pixels::test_camera(10.0).1
    }

    const GEOM: &str = "\
- { meta: \"min / max frame: 0 9, with: colons, commas { and braces }\" }
- { geom: { id0: 0, id1: 7, ts0: 0, g0: 100 50 120 100, src: truth } }
- { geom: { id0: 1, id1: 7, ts0: 1, g0: 102 50 122 102, src: truth, occlusion: heavy } }
- { geom: { id0: 1, id1: 7, ts0: 2, g0: 104 50 124 104, src: truth } }
- { geom: { id0: 1, id1: 7, ts0: 3, g0: 106 50 126 106, src: truth } }
- { geom: { id0: 1, id1: 7, ts0: 4, g0: 108 50 128 108, src: truth } }
- { geom: { id0: 1, id1: 7, ts0: 5, g0: 110 50 130 110, src: truth } }
- { geom: { id0: 2, id1: 8, ts0: 0, g0: 300 50 320 100, src: truth } }
- { geom: { id0: 3, id1: 8, ts0: 5, g0: 300 50 320 100, src: truth } }
{ id1: 9, id0: 4, ts0: 0, g0: 500 50 520 100 }
";
    const TYPES: &str = "\
- { types: { id1: 7, cset3: { person: 1.0 } } }
- { types: { id1: 8, cset3: { person: 0.9, vehicle: 0.1 } } }
- { types: { id1: 9, cset3: { vehicle: 1.0 } } }
";
    const ACTS: &str = "\
- { act: { act2: { person_talks_to_person: 1.0 }, id2: 0, src: truth,
    timespan: [{ tsr0: [0, 5] }],
    actors: [{ id1: 7, timespan: [{ tsr0: [2, 5] }] }, { id1: 8, timespan: [{ tsr0: [0, 5] }] }] } }
";

    fn read(
        acts: &str,
        map: Option<&ActionMap>,
    ) -> Result<(Scene, ImportReport, PixelReport), Error> {
        read_kpf_str(
            (Path::new("v.geom.yml"), GEOM),
            Some((Path::new("v.types.yml"), TYPES)),
            Some((Path::new("v.activities.yml"), acts)),
            map,
            &h(),
            o(),
        )
    }

    #[test]
    fn boxes_types_and_activities_become_people_with_tags() {
        let (s, report, px) = read(ACTS, None).unwrap();
        assert_eq!(report.rows, 9);
        // The vehicle's box is dropped; the two people stay.
        assert_eq!(px.dropped.not_person, 1);
        assert_eq!(s.people.len(), 2);
        let p7 = s.people.iter().find(|t| t.id == "7").unwrap();
        // Frames 0..=5 at 10 fps; the foot of the first box is (110, 100) → (1.0, 1.1) m.
        assert_eq!(p7.start_frame, 0);
        assert!((p7.positions[0] - crate::Vec2::new(1.0, 1.1)).length() < 1e-9);
        let talk = s.actions.id("person_talks_to_person").unwrap();
        let tags: Vec<u16> = p7.tags.clone();
        // Actor 7 talks from frame 2 on (its own span), not from the activity's start.
        assert_eq!(tags, vec![NONE, NONE, talk, talk, talk, talk]);
        let p8 = s.people.iter().find(|t| t.id == "8").unwrap();
        assert!(p8.tags.iter().all(|&t| t == talk));
    }

    #[test]
    fn an_action_map_renames_activities_and_refuses_unlisted_ones() {
        let map = ActionMap::parse(
            Path::new("m.txt"),
            "activity person_talks_to_person talk_left\n",
        )
        .unwrap();
        let (s, ..) = read(ACTS, Some(&map)).unwrap();
        assert!(s.actions.id("talk_left").is_some());
        let other = ACTS.replace("person_talks_to_person", "person_texts_on_phone");
        let e = read(&other, Some(&map)).unwrap_err().to_string();
        assert!(
            e.contains("v.activities.yml:1:") && e.contains("person_texts_on_phone"),
            "{e}"
        );
    }

    #[test]
    fn bad_kpf_is_an_error_naming_the_file_and_line() {
        // An actor with no geometry.
        let e = read(&ACTS.replace("id1: 8,", "id1: 42,"), None)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("v.activities.yml:1:") && e.contains("actor 42"),
            "{e}"
        );
        // A box with x2 < x1, on line 3.
        let geom = GEOM.replace("102 50 122 102", "122 50 102 102");
        let e = read_kpf_str(
            (Path::new("v.geom.yml"), &geom),
            None,
            None,
            None,
            &h(),
            o(),
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("v.geom.yml:3:") && e.contains("x2 < x1"), "{e}");
        // A record never closed.
        let e = read_kpf_str(
            (
                Path::new("v.geom.yml"),
                "- { geom: { id1: 1, ts0: 0, g0: 1 2 3 4 }\n",
            ),
            None,
            None,
            None,
            &h(),
            o(),
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("v.geom.yml:"), "{e}");
        // Brackets that do not match end the record with an error, not a loop.
        for bad in ["- { a: [ 1, } }\n", "- { a: ] }\n", "- { a: [ [ } ] }\n"] {
            let e = read_kpf_str((Path::new("v.geom.yml"), bad), None, None, None, &h(), o())
                .unwrap_err()
                .to_string();
            assert!(e.contains("v.geom.yml:1:"), "{bad}: {e}");
        }
        // A file of no geometry.
        let e = read_kpf_str(
            (Path::new("v.geom.yml"), "- { meta: x }\n"),
            None,
            None,
            None,
            &h(),
            o(),
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("empty") || e.contains("geometry"), "{e}");
    }

    #[test]
    fn the_three_files_are_found_from_any_of_them() {
        let dir = std::env::temp_dir().join(format!("crowdfit-kpf-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join("v.geom.yml"), GEOM).unwrap();
        std::fs::write(dir.join("v.activities.yml"), ACTS).unwrap();
        let f = KpfFiles::of(&dir.join("v.activities.yml")).unwrap();
        assert_eq!(f.geom, dir.join("v.geom.yml"));
        assert_eq!(f.types, None);
        assert_eq!(f.activities, Some(dir.join("v.activities.yml")));
        assert!(KpfFiles::of(&dir.join("w.types.yml")).is_err());
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
