//! The annotated CSV interchange format: `frame,id,kind,x,y,action`.
//!
//! See `docs/formats.md`. `id` is a string, `kind` is `person` or `poi` (a POI has one
//! row; its frame is ignored), `x,y` are metres, `action` an action name with the empty
//! string meaning `none`. An optional `group` column names the group a person walks in
//! (the same name on every row of that person, empty for none). Other extra columns are
//! ignored on read. Rows may come in any order.

use std::collections::BTreeMap;
use std::collections::btree_map::Entry;
use std::path::{Path, PathBuf};

use crate::resample::{Obs, Resampling, tracks_from_obs};
use crate::{ActionSet, Error, ImportReport, Poi, Scene, Vec2};

const EXPECTED_HEADER: &str = "frame,id,kind,x,y,action";
const COLUMNS: [&str; 6] = ["frame", "id", "kind", "x", "y", "action"];

/// Options of the CSV reader.
#[derive(Debug, Clone, Copy)]
pub struct CsvOptions {
    /// Frames per second of the file (the format does not store it).
    pub fps: f64,
    /// A missing stretch of at most this many frames inside a track is filled by linear
    /// interpolation (tags from the row before); a longer one splits the track, the later
    /// piece getting id `ID~2`, `ID~3`, ...
    pub max_gap_frames: i64,
}

impl Default for CsvOptions {
    fn default() -> Self {
        Self {
            fps: 25.0,
            max_gap_frames: 25,
        }
    }
}

/// Reads an annotated CSV file, streaming: the text is never held whole, only the rows
/// (memory follows the rows read).
pub fn read_csv(path: &Path, opts: CsvOptions) -> Result<(Scene, ImportReport), Error> {
    let file = std::fs::File::open(path).map_err(|source| Error::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let input = crate::limits::LineLimit::new(std::io::BufReader::with_capacity(1 << 16, file));
    read_csv_from(path, input, opts)
}

struct PersonRow {
    frame: i64,
    pos: Vec2,
    tag: u16,
    line: u64,
}

/// The reader both passes over a file use: a header, ragged rows allowed, fields trimmed.
fn reader<R: std::io::Read>(input: R) -> csv::Reader<R> {
    csv::ReaderBuilder::new()
        .has_headers(true)
        .flexible(true)
        .trim(csv::Trim::All)
        .from_reader(input)
}

/// Reads annotated CSV text; `path` names the source in errors and the scene.
pub fn read_csv_str(
    path: &Path,
    text: &str,
    opts: CsvOptions,
) -> Result<(Scene, ImportReport), Error> {
    crate::limits::check_lines(path, text.as_bytes())?;
    read_csv_from(path, text.as_bytes(), opts)
}

/// Reads annotated CSV by phase, as the writer writes it: the header, the rows (each a
/// person's sample or a POI), then the scene from the people's samples.
fn read_csv_from<R: std::io::Read>(
    path: &Path,
    input: R,
    opts: CsvOptions,
) -> Result<(Scene, ImportReport), Error> {
    let mut rdr = reader(input);
    let cols = read_header(path, &mut rdr)?;
    let mut rows = Rows::default();
    let mut record = csv::StringRecord::new();
    loop {
        let more = rdr.read_record(&mut record).map_err(|e| {
            let line = e.position().map_or(0, |pos| pos.line());
            csv_err(path, line, &e)
        })?;
        if !more {
            break;
        }
        rows.read(path, &cols, &record)?;
    }
    if rows.report.rows == 0 {
        return Err(Error::Empty {
            path: path.to_path_buf(),
            expected: "at least one row after the header".to_owned(),
        });
    }
    rows.into_scene(path, opts)
}

/// Where the columns are: the six of [`COLUMNS`] and the optional `group`.
struct Columns {
    col: [usize; 6],
    /// Fields a row needs at least.
    width: usize,
    group: Option<usize>,
}

/// The header's columns, or an error naming the one missing.
fn read_header<R: std::io::Read>(path: &Path, rdr: &mut csv::Reader<R>) -> Result<Columns, Error> {
    let headers = rdr.headers().map_err(|e| csv_err(path, 1, &e))?.clone();
    if headers.iter().all(str::is_empty) {
        return Err(Error::Empty {
            path: path.to_path_buf(),
            expected: format!("a header `{EXPECTED_HEADER}` and rows"),
        });
    }
    let mut col = [0usize; 6];
    for (k, name) in COLUMNS.iter().enumerate() {
        col[k] = headers
            .iter()
            .position(|h| h == *name)
            .ok_or_else(|| Error::MissingColumn {
                path: path.to_path_buf(),
                line: 1,
                column: (*name).to_owned(),
                expected: EXPECTED_HEADER.to_owned(),
                found: headers.iter().collect::<Vec<_>>().join(","),
            })?;
    }
    Ok(Columns {
        col,
        width: col.iter().max().map_or(0, |m| m + 1),
        group: headers.iter().position(|h| h == "group"),
    })
}

/// What the rows said so far.
#[derive(Default)]
struct Rows {
    actions: ActionSet,
    people: BTreeMap<String, Vec<PersonRow>>,
    pois: BTreeMap<String, (Vec2, u64)>,
    /// Per person, the group it named and on which line.
    group_of: BTreeMap<String, (String, u64)>,
    report: ImportReport,
}

impl Rows {
    /// Reads one record: a blank line, a person's sample or a POI.
    fn read(
        &mut self,
        path: &Path,
        cols: &Columns,
        record: &csv::StringRecord,
    ) -> Result<(), Error> {
        let line = record.position().map_or(0, |pos| pos.line());
        if record.len() == 1 && record.get(0) == Some("") {
            return Ok(()); // blank line
        }
        if record.len() < cols.width {
            return Err(Error::Malformed {
                path: path.to_path_buf(),
                line,
                message: format!(
                    "expected at least {} fields ({EXPECTED_HEADER}), found {}",
                    cols.width,
                    record.len()
                ),
            });
        }
        self.report.rows += 1;
        let field = |k: usize| record.get(cols.col[k]).unwrap_or("");
        let id = field(1);
        crate::limits::check_id(path, line, "id", id)?;
        if id.is_empty() {
            return Err(bad(path, line, "id", "a non-empty id", id));
        }
        let x = finite(path, line, "x", field(3))?;
        let y = finite(path, line, "y", field(4))?;
        match field(2) {
            "person" => {
                let group = cols.group.and_then(|c| record.get(c)).unwrap_or("");
                self.person(path, line, id, field(0), Vec2::new(x, y), field(5), group)
            }
            "poi" => self.poi(path, line, id, Vec2::new(x, y)),
            other => Err(Error::UnknownKind {
                path: path.to_path_buf(),
                line,
                found: other.to_owned(),
            }),
        }
    }

    /// A person's sample at `frame`, doing `action`, in `group` (empty: none).
    #[allow(clippy::too_many_arguments)]
    fn person(
        &mut self,
        path: &Path,
        line: u64,
        id: &str,
        frame: &str,
        pos: Vec2,
        action: &str,
        group: &str,
    ) -> Result<(), Error> {
        if let Some((_, first_line)) = self.pois.get(id) {
            return Err(kind_changed(path, line, id, "person", "POI", *first_line));
        }
        let frame: i64 = frame
            .parse()
            .ok()
            .filter(|f: &i64| f.unsigned_abs() <= crate::resample::MAX_FRAME as u64)
            .ok_or_else(|| {
                bad(
                    path,
                    line,
                    "frame",
                    "an integer frame number within ±2^53",
                    frame,
                )
            })?;
        let tag = self.actions.intern(action);
        match self.group_of.entry(id.to_owned()) {
            Entry::Vacant(v) => {
                v.insert((group.to_owned(), line));
            }
            Entry::Occupied(o) => {
                if o.get().0 != group {
                    return Err(Error::Malformed {
                        path: path.to_path_buf(),
                        line,
                        message: format!(
                            "person {id} is in group {:?} here but in {:?} on line {}: a person walks in one group",
                            group,
                            o.get().0,
                            o.get().1
                        ),
                    });
                }
            }
        }
        self.people
            .entry(id.to_owned())
            .or_default()
            .push(PersonRow {
                frame,
                pos,
                tag,
                line,
            });
        Ok(())
    }

    /// A POI at `pos` (the same on every line that names it).
    fn poi(&mut self, path: &Path, line: u64, id: &str, pos: Vec2) -> Result<(), Error> {
        if let Some(rows) = self.people.get(id) {
            let first_line = rows.first().map_or(0, |r| r.line);
            return Err(kind_changed(path, line, id, "POI", "person", first_line));
        }
        match self.pois.entry(id.to_owned()) {
            Entry::Vacant(v) => {
                v.insert((pos, line));
            }
            Entry::Occupied(o) => {
                if o.get().0 != pos {
                    return Err(Error::PoiMoved {
                        path: path.to_path_buf(),
                        line,
                        id: id.to_owned(),
                        first_line: o.get().1,
                    });
                }
            }
        }
        Ok(())
    }

    /// The scene: each person's samples in frame order (a frame twice is an error) made
    /// tracks, the POIs, and the groups the group column names.
    fn into_scene(self, path: &Path, opts: CsvOptions) -> Result<(Scene, ImportReport), Error> {
        let Rows {
            actions,
            people,
            pois,
            group_of,
            mut report,
        } = self;
        let mut scene = Scene::new(&stem(path), opts.fps);
        scene.actions = actions;
        let how = Resampling {
            nominal_step: 1.0,
            max_gap: opts.max_gap_frames as f64 + 1.0,
            smooth: false,
        };
        for (id, mut rows) in people {
            rows.sort_by_key(|r| (r.frame, r.line));
            for w in rows.windows(2) {
                if w[0].frame == w[1].frame {
                    return Err(Error::DuplicateRow {
                        path: path.to_path_buf(),
                        line: w[1].line,
                        id,
                        frame: w[1].frame,
                        first_line: w[0].line,
                    });
                }
            }
            let obs: Vec<Obs> = rows
                .iter()
                .map(|r| Obs {
                    t: r.frame as f64,
                    pos: r.pos,
                    tag: r.tag,
                    gaze_deg: None,
                })
                .collect();
            let tracks =
                tracks_from_obs(&id, &obs, how, &mut report).map_err(|message| Error::Invalid {
                    path: path.to_path_buf(),
                    message,
                })?;
            scene.people.extend(tracks);
        }
        scene.pois = pois
            .into_iter()
            .map(|(id, (pos, _))| Poi { id, pos })
            .collect();
        // The group column, by the tracks (and pieces) of each named group's members.
        let group_of: std::collections::HashMap<String, String> =
            group_of.into_iter().map(|(id, (g, _))| (id, g)).collect();
        scene.groups = crate::groups::groups_from_names(&scene, &group_of);
        scene.canonicalize();
        Ok((scene, report))
    }
}

/// Writes a scene as annotated CSV; with `targets` (per track, per frame) a `target`
/// column is added. Rows come in canonical order: POIs, then by frame and track order.
pub fn write_csv_string(
    scene: &Scene,
    targets: Option<&[Vec<Option<String>>]>,
) -> Result<String, Error> {
    let enc = |e: &dyn std::fmt::Display| Error::Encode {
        message: e.to_string(),
    };
    let mut w = csv::WriterBuilder::new()
        .terminator(csv::Terminator::Any(b'\n'))
        .from_writer(Vec::new());
    let mut header: Vec<&str> = COLUMNS.to_vec();
    if targets.is_some() {
        header.push("target");
    }
    // Groups as a column, named g1, g2, … in the scene's (canonical) group order.
    let groups = scene.group_index();
    let group_names: Vec<String> = (1..=scene.groups.len()).map(|g| format!("g{g}")).collect();
    let with_groups = !scene.groups.is_empty();
    if with_groups {
        header.push("group");
    }
    w.write_record(&header).map_err(|e| enc(&e))?;
    let first = scene.frame_range().0.to_string();
    for poi in &scene.pois {
        let mut row = vec![
            first.clone(),
            poi.id.clone(),
            "poi".to_owned(),
            poi.pos.x.to_string(),
            poi.pos.y.to_string(),
            String::new(),
        ];
        if targets.is_some() {
            row.push(String::new());
        }
        if with_groups {
            row.push(String::new());
        }
        w.write_record(&row).map_err(|e| enc(&e))?;
    }
    let mut order: Vec<(i64, usize, usize)> = Vec::new();
    for (ti, t) in scene.people.iter().enumerate() {
        for i in 0..t.len() {
            order.push((t.start_frame + i as i64, ti, i));
        }
    }
    order.sort_unstable();
    for (frame, ti, i) in order {
        let t = &scene.people[ti];
        let tag = t.tags[i];
        let action = if tag == crate::NONE {
            ""
        } else {
            scene.actions.name(tag)
        };
        let frame_s = frame.to_string();
        let x = t.positions[i].x.to_string();
        let y = t.positions[i].y.to_string();
        let mut row: Vec<&str> = vec![&frame_s, &t.id, "person", &x, &y, action];
        if let Some(tg) = targets {
            row.push(
                tg.get(ti)
                    .and_then(|v| v.get(i))
                    .and_then(|o| o.as_deref())
                    .unwrap_or(""),
            );
        }
        if with_groups {
            row.push(
                groups
                    .get(t.id.as_str())
                    .map_or("", |&g| group_names[g].as_str()),
            );
        }
        w.write_record(&row).map_err(|e| enc(&e))?;
    }
    let bytes = w.into_inner().map_err(|e| enc(&e))?;
    String::from_utf8(bytes).map_err(|e| enc(&e))
}

/// Writes a scene as annotated CSV to `path`, atomically.
pub fn write_csv(
    path: &Path,
    scene: &Scene,
    targets: Option<&[Vec<Option<String>>]>,
) -> Result<(), Error> {
    let text = write_csv_string(scene, targets).map_err(|e| match e {
        Error::Encode { message } => Error::Invalid {
            path: path.to_path_buf(),
            message: format!("could not write CSV: {message}"),
        },
        other => other,
    })?;
    crowdfit_artifact::write_atomic(path, text.as_bytes())?;
    Ok(())
}

pub(crate) fn stem(path: &Path) -> String {
    path.file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "scene".to_owned())
}

fn finite(path: &Path, line: u64, column: &str, s: &str) -> Result<f64, Error> {
    match s.parse::<f64>() {
        Ok(v) if v.is_finite() => Ok(v),
        Ok(_) => Err(bad(path, line, column, "a finite number", s)),
        Err(_) => Err(bad(path, line, column, "a number", s)),
    }
}

pub(crate) fn bad(path: &Path, line: u64, column: &str, expected: &str, found: &str) -> Error {
    Error::BadValue {
        path: PathBuf::from(path),
        line,
        column: column.to_owned(),
        expected: expected.to_owned(),
        found: found.to_owned(),
    }
}

fn kind_changed(
    path: &Path,
    line: u64,
    id: &str,
    now: &'static str,
    before: &'static str,
    first_line: u64,
) -> Error {
    Error::KindChanged {
        path: path.to_path_buf(),
        line,
        id: id.to_owned(),
        now,
        before,
        first_line,
    }
}

fn csv_err(path: &Path, line: u64, e: &csv::Error) -> Error {
    Error::Malformed {
        path: path.to_path_buf(),
        line,
        message: e.to_string(),
    }
}

/// The optional `target` column of annotated CSV text: per track of `scene` (read from the
/// same text) and frame, the id its action is directed at. `None` when the file has no
/// `target` column. A piece `ID~k` of a split track takes the rows of `ID`; frames the
/// reader interpolated have no target.
pub fn read_targets_str(
    path: &Path,
    text: &str,
    scene: &Scene,
) -> Result<Option<Vec<Vec<Option<String>>>>, Error> {
    let mut rdr = reader(text.as_bytes());
    let headers = rdr.headers().map_err(|e| csv_err(path, 1, &e))?.clone();
    let find = |n: &str| headers.iter().position(|h| h == n);
    let (Some(ct), Some(cf), Some(ci)) = (find("target"), find("frame"), find("id")) else {
        return Ok(None);
    };
    let mut named: BTreeMap<(String, i64), String> = BTreeMap::new();
    for rec in rdr.records() {
        let rec = rec.map_err(|e| {
            let line = e.position().map_or(0, |pos| pos.line());
            csv_err(path, line, &e)
        })?;
        let (Some(t), Some(f), Some(i)) = (rec.get(ct), rec.get(cf), rec.get(ci)) else {
            continue;
        };
        if t.is_empty() {
            continue;
        }
        if let Ok(f) = f.parse::<i64>() {
            named.insert((i.to_owned(), f), t.to_owned());
        }
    }
    Ok(Some(
        scene
            .people
            .iter()
            .map(|tr| {
                let base = tr.id.split_once('~').map_or(tr.id.as_str(), |(b, _)| b);
                (0..tr.len() as i64)
                    .map(|k| named.get(&(base.to_owned(), tr.start_frame + k)).cloned())
                    .collect()
            })
            .collect(),
    ))
}
