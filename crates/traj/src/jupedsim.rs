//! JuPedSim's SQLite trajectory files (version 2, as `jupedsim.SqliteTrajectoryWriter`
//! writes them): `trajectory_data(frame, id, pos_x, pos_y, ori_x, ori_y)`, `metadata`
//! (`version`, `fps`, the bounds) and `geometry(hash, wkt)` with `frame_data(frame,
//! geometry_hash)`. crowdfit writes the same tables, which JuPedSim and PedPy read, and
//! adds `crowdfit_people(id, name)`, `crowdfit_groups(id, grp)`, `crowdfit_actions(frame, id, action, target)` and
//! `crowdfit_pois(name, x, y)`, which they ignore; reading a file crowdfit wrote gives its
//! names, actions and POIs back.

use std::collections::{BTreeMap, BTreeSet, HashMap};
use std::path::Path;

use rusqlite::{Connection, OpenFlags, params};

use crate::points::{Sample, Samples, scene_from_samples, usual_step};
use crate::{ActionSet, Error, ImportReport, NONE, Poi, Scene, Vec2};

/// Options of the SQLite reader.
#[derive(Debug, Clone, Copy)]
pub struct JupedsimOptions {
    /// Output frame rate.
    pub fps: f64,
    /// Longer gaps between samples split a track, seconds.
    pub max_gap_s: f64,
}

impl Default for JupedsimOptions {
    fn default() -> Self {
        Self {
            fps: 25.0,
            max_gap_s: 1.0,
        }
    }
}

/// The highest frame rate a file may state (a video camera's is below 1,000; 10^308 made
/// every frame the same and was reported as duplicate rows).
pub const MAX_FPS: f64 = 10_000.0;

fn sql_err(path: &Path, what: &str, e: &rusqlite::Error) -> Error {
    Error::Invalid {
        path: path.to_path_buf(),
        message: format!("{what}: {e}"),
    }
}

/// Reads a JuPedSim SQLite trajectory file, by phase as the writer is: open it, check its
/// tables and read the frame rate, read crowdfit's own tables (when crowdfit wrote it),
/// read the trajectory rows, and make the scene.
pub fn read_jupedsim(path: &Path, opts: JupedsimOptions) -> Result<(Scene, ImportReport), Error> {
    let db = open_read_only(path)?;
    let fps = read_header(&db)?;
    let own = read_own_tables(&db)?;
    let mut report = ImportReport::default();
    let samples = read_rows(&db, fps, &own, &mut report)?;
    let step = usual_step(&samples).unwrap_or(1.0 / fps);
    let mut scene = Scene::new(&crate::csv_io::stem(path), opts.fps);
    scene.actions = own.actions.clone();
    let mut scene = scene_from_samples(path, scene, samples, step, opts.max_gap_s, &mut report)?;
    let group_of: HashMap<String, String> = own
        .group_ids
        .iter()
        .map(|(id, g)| (own.name_of(*id), g.clone()))
        .collect();
    scene.pois = own.pois;
    scene.groups = crate::groups::groups_from_names(&scene, &group_of);
    scene.canonicalize();
    Ok((scene, report))
}

/// An SQLite file opened read-only, with its path for messages.
struct Db<'a> {
    conn: Connection,
    path: &'a Path,
}

impl Db<'_> {
    /// An error about the file.
    fn invalid(&self, message: impl Into<String>) -> Error {
        Error::Invalid {
            path: self.path.to_path_buf(),
            message: message.into(),
        }
    }

    /// Whether the file has a table `name` (a view does not count: a recursive one could
    /// spin for ever); a lock held by another process or a file that is not SQLite is
    /// named as such.
    fn has(&self, name: &str) -> Result<bool, Error> {
        self.conn
            .query_row(
                "SELECT count(*) FROM sqlite_master WHERE type = 'table' AND name = ?1",
                [name],
                |r| r.get::<_, i64>(0),
            )
            .map(|n| n > 0)
            .map_err(|e| match e.sqlite_error_code() {
                Some(rusqlite::ErrorCode::DatabaseBusy | rusqlite::ErrorCode::DatabaseLocked) => {
                    self.invalid(
                        "the database is locked by another process; try again when it has \
                         finished",
                    )
                }
                Some(rusqlite::ErrorCode::NotADatabase) => self.invalid("not an SQLite file"),
                _ => sql_err(self.path, "reading its tables", &e),
            })
    }

    /// Every row of `sql` (one of crowdfit's tables, `what`), as `row` reads it; none when
    /// the table is not there.
    fn rows_of<T>(
        &self,
        what: &str,
        sql: &str,
        row: impl FnMut(&rusqlite::Row<'_>) -> rusqlite::Result<T>,
    ) -> Result<Vec<T>, Error> {
        if !self.has(what).unwrap_or(false) {
            return Ok(Vec::new());
        }
        let mut st = self
            .conn
            .prepare(sql)
            .map_err(|e| sql_err(self.path, what, &e))?;
        let rows = st
            .query_map([], row)
            .map_err(|e| sql_err(self.path, what, &e))?;
        rows.map(|r| r.map_err(|e| sql_err(self.path, what, &e)))
            .collect()
    }
}

/// Opens `path` read-only, as a file error when it is not there; another process's lock
/// is waited on for a second.
fn open_read_only(path: &Path) -> Result<Db<'_>, Error> {
    std::fs::metadata(path).map_err(|source| Error::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let conn = Connection::open_with_flags(path, OpenFlags::SQLITE_OPEN_READ_ONLY)
        .map_err(|e| sql_err(path, "not an SQLite file", &e))?;
    conn.busy_timeout(std::time::Duration::from_secs(1))
        .map_err(|e| sql_err(path, "opening", &e))?;
    Ok(Db { conn, path })
}

/// Checks the file is a JuPedSim trajectory file and returns its frame rate.
fn read_header(db: &Db<'_>) -> Result<f64, Error> {
    if !db.has("trajectory_data")? {
        return Err(db.invalid("not a JuPedSim trajectory file: it has no `trajectory_data` table"));
    }
    if !db.has("metadata")? {
        return Err(db.invalid(
            "not a JuPedSim trajectory file: it has no `metadata` table (with the `fps`)",
        ));
    }
    // SQLite is dynamically typed: the value may be stored as text, integer or real.
    let value: rusqlite::types::Value = db
        .conn
        .query_row("SELECT value FROM metadata WHERE key = 'fps'", [], |r| {
            r.get(0)
        })
        .map_err(|e| match e {
            rusqlite::Error::QueryReturnedNoRows => {
                db.invalid("the `metadata` table has no `fps` row")
            }
            e => sql_err(db.path, "reading `fps` from the `metadata` table", &e),
        })?;
    let fps = match &value {
        rusqlite::types::Value::Integer(i) => Some(*i as f64),
        rusqlite::types::Value::Real(f) => Some(*f),
        rusqlite::types::Value::Text(t) => t.trim().parse().ok(),
        _ => None,
    };
    fps.filter(|f| *f > 0.0 && *f <= MAX_FPS).ok_or_else(|| {
        db.invalid(format!(
            "the `metadata` table's `fps` must be a number of frames per second in (0, \
             {MAX_FPS}], found {value:?}"
        ))
    })
}

/// What crowdfit's own tables say, when crowdfit wrote the file.
struct OwnTables {
    /// People's names by integer id.
    names: HashMap<i64, String>,
    /// Groups by integer id.
    group_ids: HashMap<i64, String>,
    /// Actions by (frame, id).
    acts: HashMap<(i64, i64), String>,
    /// The actions used, as an action set.
    actions: ActionSet,
    pois: Vec<Poi>,
}

impl OwnTables {
    /// The name of person `id` (its number when the file names none).
    fn name_of(&self, id: i64) -> String {
        self.names
            .get(&id)
            .cloned()
            .unwrap_or_else(|| id.to_string())
    }
}

fn read_own_tables(db: &Db<'_>) -> Result<OwnTables, Error> {
    let pair = |r: &rusqlite::Row<'_>| Ok((r.get::<_, i64>(0)?, r.get::<_, String>(1)?));
    let names: HashMap<i64, String> = db
        .rows_of(
            "crowdfit_people",
            "SELECT id, name FROM crowdfit_people",
            pair,
        )?
        .into_iter()
        .collect();
    let group_ids: HashMap<i64, String> = db
        .rows_of(
            "crowdfit_groups",
            "SELECT id, grp FROM crowdfit_groups",
            pair,
        )?
        .into_iter()
        .collect();
    let acts: HashMap<(i64, i64), String> = db
        .rows_of(
            "crowdfit_actions",
            "SELECT frame, id, action FROM crowdfit_actions",
            |r| {
                Ok((
                    (r.get::<_, i64>(0)?, r.get::<_, i64>(1)?),
                    r.get::<_, String>(2)?,
                ))
            },
        )?
        .into_iter()
        .collect();
    let mut pois: Vec<Poi> = Vec::new();
    let rows = db.rows_of(
        "crowdfit_pois",
        "SELECT name, x, y FROM crowdfit_pois ORDER BY name",
        |r| {
            Ok((
                r.get::<_, String>(0)?,
                r.get::<_, f64>(1)?,
                r.get::<_, f64>(2)?,
            ))
        },
    )?;
    for (id, x, y) in rows {
        if !(x.is_finite() && y.is_finite()) {
            return Err(db.invalid(format!(
                "`crowdfit_pois`: POI `{id}` is at ({x}, {y}); a position must be finite"
            )));
        }
        if pois.last().is_some_and(|p| p.id == id) {
            return Err(db.invalid(format!(
                "`crowdfit_pois`: POI `{id}` has several rows; a POI has one position"
            )));
        }
        pois.push(Poi {
            id,
            pos: Vec2::new(x, y),
        });
    }
    let used: BTreeSet<&str> = acts.values().map(String::as_str).collect();
    let actions = ActionSet::from_names(&used.into_iter().collect::<Vec<_>>());
    Ok(OwnTables {
        names,
        group_ids,
        acts,
        actions,
        pois,
    })
}

/// The `trajectory_data` rows as samples per person, each with its tag; counts the rows
/// into `report`.
fn read_rows(
    db: &Db<'_>,
    fps: f64,
    own: &OwnTables,
    report: &mut ImportReport,
) -> Result<Samples, Error> {
    let mut samples: Samples = BTreeMap::new();
    let mut st = db
        .conn
        .prepare("SELECT frame, id, pos_x, pos_y FROM trajectory_data ORDER BY id, frame")
        .map_err(|e| sql_err(db.path, "trajectory_data", &e))?;
    let rows = st
        .query_map([], |r| {
            Ok((
                r.get::<_, i64>(0)?,
                r.get::<_, i64>(1)?,
                r.get::<_, f64>(2)?,
                r.get::<_, f64>(3)?,
            ))
        })
        .map_err(|e| sql_err(db.path, "trajectory_data", &e))?;
    for r in rows {
        let (frame, id, x, y) = r.map_err(|e| sql_err(db.path, "reading trajectory_data", &e))?;
        report.rows += 1;
        if !(x.is_finite() && y.is_finite())
            || frame.unsigned_abs() > crate::resample::MAX_FRAME as u64
        {
            return Err(db.invalid(format!(
                "trajectory_data row {} (frame {frame}, id {id}): position ({x}, {y}) or \
                 frame out of range",
                report.rows
            )));
        }
        let tag = own
            .acts
            .get(&(frame, id))
            .and_then(|a| own.actions.id(a))
            .unwrap_or(NONE);
        samples.entry(own.name_of(id)).or_default().push(Sample {
            t: frame as f64 / fps,
            pos: Vec2::new(x, y),
            line: report.rows,
            tag,
        });
    }
    if report.rows == 0 {
        return Err(Error::Empty {
            path: db.path.to_path_buf(),
            expected: "rows in `trajectory_data`".to_owned(),
        });
    }
    Ok(samples)
}

/// Writes `scene` as a JuPedSim SQLite file at `path` (atomically: a temporary file
/// renamed over it). Person ids that are not all distinct integers are numbered 1, 2, …
/// with their names in `crowdfit_people`; actions and targets go to `crowdfit_actions`.
pub fn write_jupedsim(
    path: &Path,
    scene: &Scene,
    targets: Option<&[Vec<Option<String>>]>,
) -> Result<(), Error> {
    // A special file (a FIFO, a device) is not renamed over: the database is built in
    // the temp folder and its bytes written into it. A link to a file is followed.
    let (dest, special) = match crowdfit_artifact::destination(path) {
        crowdfit_artifact::Destination::File(p) => (p, false),
        crowdfit_artifact::Destination::Special(p) => (p, true),
    };
    let tmp = if special {
        std::env::temp_dir().join(crowdfit_artifact::temp_path(Path::new("crowdfit.sqlite")))
    } else {
        crowdfit_artifact::temp_path(&dest)
    };
    let path = dest.as_path();
    let _ = std::fs::remove_file(&tmp);
    let result = write_db(&tmp, scene, targets);
    if let Err(e) = result {
        let _ = std::fs::remove_file(&tmp);
        return Err(match e {
            WriteError::Sql(e) => sql_err(path, "writing", &e),
        });
    }
    if special {
        let written =
            std::fs::read(&tmp).and_then(|bytes| crowdfit_artifact::write_special(path, &bytes));
        let _ = std::fs::remove_file(&tmp);
        return written.map_err(|source| Error::Io {
            path: path.to_path_buf(),
            source,
        });
    }
    std::fs::rename(&tmp, path).map_err(|source| {
        let _ = std::fs::remove_file(&tmp);
        Error::Io {
            path: path.to_path_buf(),
            source,
        }
    })?;
    // A run killed mid-write left its temporary file and journal: remove those of dead
    // runs, as every other writer does.
    crowdfit_artifact::remove_stale_temps(path);
    Ok(())
}

enum WriteError {
    Sql(rusqlite::Error),
}

impl From<rusqlite::Error> for WriteError {
    fn from(e: rusqlite::Error) -> Self {
        Self::Sql(e)
    }
}

fn write_db(
    tmp: &Path,
    scene: &Scene,
    targets: Option<&[Vec<Option<String>>]>,
) -> Result<(), WriteError> {
    let mut db = Connection::open(tmp)?;
    let tx = db.transaction()?;
    tx.execute_batch(
        "CREATE TABLE trajectory_data (frame INTEGER NOT NULL, id INTEGER NOT NULL, \
           pos_x REAL NOT NULL, pos_y REAL NOT NULL, ori_x REAL NOT NULL, ori_y REAL NOT NULL);
         CREATE TABLE metadata(key TEXT NOT NULL UNIQUE PRIMARY KEY, value TEXT NOT NULL);
         CREATE TABLE geometry(hash INTEGER NOT NULL, wkt TEXT NOT NULL);
         CREATE UNIQUE INDEX geometry_hash ON geometry(hash);
         CREATE TABLE frame_data(frame INTEGER NOT NULL, geometry_hash INTEGER NOT NULL);
         CREATE TABLE crowdfit_people(id INTEGER NOT NULL PRIMARY KEY, name TEXT NOT NULL);
         CREATE TABLE crowdfit_actions(frame INTEGER NOT NULL, id INTEGER NOT NULL, \
           action TEXT NOT NULL, target TEXT);
         CREATE TABLE crowdfit_pois(name TEXT NOT NULL, x REAL NOT NULL, y REAL NOT NULL);
         CREATE TABLE crowdfit_groups(id INTEGER NOT NULL PRIMARY KEY, grp TEXT NOT NULL);",
    )?;
    let ids = crate::trajnet::numeric_ids(scene);
    // Bounds of everything, a metre around, as the walkable area's rectangle.
    let (mut x0, mut y0, mut x1, mut y1) = (f64::MAX, f64::MAX, f64::MIN, f64::MIN);
    let pts = scene
        .people
        .iter()
        .flat_map(|t| t.positions.iter().copied())
        .chain(scene.pois.iter().map(|p| p.pos));
    for p in pts {
        (x0, y0, x1, y1) = (x0.min(p.x), y0.min(p.y), x1.max(p.x), y1.max(p.y));
    }
    if x0 > x1 {
        (x0, y0, x1, y1) = (0.0, 0.0, 1.0, 1.0);
    }
    let (x0, y0, x1, y1) = (x0 - 1.0, y0 - 1.0, x1 + 1.0, y1 + 1.0);
    for (k, v) in [
        ("version", "2".to_owned()),
        ("fps", format!("{}", scene.fps)),
        ("xmin", format!("{x0}")),
        ("xmax", format!("{x1}")),
        ("ymin", format!("{y0}")),
        ("ymax", format!("{y1}")),
        ("crowdfit", env!("CARGO_PKG_VERSION").to_owned()),
    ] {
        tx.execute("INSERT INTO metadata VALUES (?1, ?2)", params![k, v])?;
    }
    let wkt = format!("POLYGON (({x0} {y0}, {x1} {y0}, {x1} {y1}, {x0} {y1}, {x0} {y0}))");
    let hash = crowdfit_artifact::digest_bytes(wkt.as_bytes()) as i64;
    tx.execute("INSERT INTO geometry VALUES (?1, ?2)", params![hash, wkt])?;
    {
        // One row per frame someone is present (not per frame of the span: four rows
        // 10^9 frames apart made a billion).
        let mut fd = tx.prepare("INSERT INTO frame_data VALUES (?1, ?2)")?;
        for f in scene.frames() {
            fd.execute(params![f, hash])?;
        }
        let mut tr = tx.prepare("INSERT INTO trajectory_data VALUES (?1, ?2, ?3, ?4, ?5, ?6)")?;
        let mut ac = tx.prepare("INSERT INTO crowdfit_actions VALUES (?1, ?2, ?3, ?4)")?;
        let mut pe = tx.prepare("INSERT INTO crowdfit_people VALUES (?1, ?2)")?;
        let mut gr = tx.prepare("INSERT INTO crowdfit_groups VALUES (?1, ?2)")?;
        let groups = crate::groups::group_names(scene);
        for (i, t) in scene.people.iter().enumerate() {
            pe.execute(params![ids[i], t.id])?;
            if let Some(g) = groups.get(t.id.as_str()) {
                gr.execute(params![ids[i], g])?;
            }
            let mut ori = Vec2::new(1.0, 0.0);
            for k in 0..t.len() {
                let f = t.start_frame + k as i64;
                let (a, b) = (k.saturating_sub(1), (k + 1).min(t.len() - 1));
                if let Some(d) = (t.positions[b] - t.positions[a]).try_normalize() {
                    ori = d;
                }
                let p = t.positions[k];
                tr.execute(params![f, ids[i], p.x, p.y, ori.x, ori.y])?;
                if t.tags[k] != NONE {
                    let target = targets
                        .and_then(|tg| tg.get(i))
                        .and_then(|v| v.get(k))
                        .and_then(Clone::clone);
                    ac.execute(params![f, ids[i], scene.actions.name(t.tags[k]), target])?;
                }
            }
        }
        let mut po = tx.prepare("INSERT INTO crowdfit_pois VALUES (?1, ?2, ?3)")?;
        for p in &scene.pois {
            po.execute(params![p.id, p.pos.x, p.pos.y])?;
        }
    }
    tx.execute_batch("CREATE INDEX frame_id_idx ON trajectory_data(frame, id);")?;
    tx.commit()?;
    db.close().map_err(|(_, e)| e)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A scene of one person `id` walking `n` frames from `start` (no actions).
    /// A fresh folder of this test process for `tag`.
    fn scratch(tag: &str) -> std::path::PathBuf {
        let dir = std::env::temp_dir().join(format!("crowdfit-{tag}-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    fn walker(id: &str, start: i64, n: usize) -> crate::Track {
        crate::Track {
            id: id.into(),
            start_frame: start,
            positions: (0..n).map(|k| Vec2::new(0.05 * k as f64, 0.0)).collect(),
            tags: vec![NONE; n],
            gaze_deg: None,
        }
    }

    #[test]
    fn a_written_file_reads_back_with_names_actions_and_pois() {
        let dir = scratch("jps");
        let path = dir.join("t.sqlite");
        let mut s = Scene::new("t", 25.0);
        s.actions = ActionSet::from_names(&["phone"]);
        s.people.push(crate::Track {
            id: "walker".into(),
            start_frame: 3,
            positions: (0..50).map(|k| Vec2::new(0.05 * k as f64, 1.0)).collect(),
            tags: (0..50).map(|k| u16::from(k >= 20)).collect(),
            gaze_deg: None,
        });
        s.pois.push(Poi {
            id: "shop".into(),
            pos: Vec2::new(2.0, 3.0),
        });
        // Two more walking together, a group.
        s.people.push(walker("ann", 0, 10));
        s.people.push(walker("bo", 0, 10));
        s.groups = vec![vec!["ann".into(), "bo".into()]];
        s.canonicalize();
        write_jupedsim(&path, &s, None).unwrap();
        let (back, rep) = read_jupedsim(&path, JupedsimOptions::default()).unwrap();
        assert_eq!(rep.rows, 70);
        assert_eq!(back.people.len(), 3);
        assert_eq!(back.groups, s.groups);
        let t = back.people.iter().find(|t| t.id == "walker").unwrap();
        assert_eq!((t.id.as_str(), t.start_frame, t.len()), ("walker", 3, 50));
        assert!((t.positions[10].x - 0.5).abs() < 1e-9);
        assert_eq!(back.actions.name(t.tags[30]), "phone");
        assert_eq!(t.tags[5], NONE);
        assert_eq!(back.pois, s.pois);
        let e = read_jupedsim(&dir.join("none.sqlite"), JupedsimOptions::default())
            .unwrap_err()
            .to_string();
        assert!(e.contains("none.sqlite"), "{e}");
        std::fs::write(dir.join("junk.sqlite"), b"not a database at all, really").unwrap();
        let e = read_jupedsim(&dir.join("junk.sqlite"), JupedsimOptions::default())
            .unwrap_err()
            .to_string();
        assert!(e.contains("junk.sqlite"), "{e}");
        let _ = std::fs::remove_dir_all(&dir);
    }

    /// A database another process holds locked was reported, after 5 s, as having no
    /// `trajectory_data` table.
    #[test]
    fn a_locked_database_is_named_locked() {
        let dir = scratch("jps3");
        let path = dir.join("locked.sqlite");
        let mut s = Scene::new("l", 25.0);
        s.people.push(walker("a", 0, 2));
        write_jupedsim(&path, &s, None).unwrap();
        let holder = Connection::open(&path).unwrap();
        holder.execute_batch("BEGIN EXCLUSIVE").unwrap();
        let e = read_jupedsim(&path, JupedsimOptions::default())
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("locked.sqlite") && e.contains("locked by another"),
            "{e}"
        );
        holder.execute_batch("COMMIT").unwrap();
        assert!(read_jupedsim(&path, JupedsimOptions::default()).is_ok());
        let _ = std::fs::remove_dir_all(&dir);
    }

    /// `fps` stored as an integer or a real (valid SQLite) was refused as of the wrong
    /// type, 1e308 was reported as duplicate rows, and a recursive `metadata` view spun
    /// for ever.
    #[test]
    fn metadata_of_any_sqlite_type_reads_and_views_are_refused() {
        let dir = scratch("jps4");
        let path = dir.join("m.sqlite");
        let mut s = Scene::new("m", 25.0);
        s.people.push(walker("a", 0, 10));
        let with = |sql: &str| {
            write_jupedsim(&path, &s, None).unwrap();
            Connection::open(&path).unwrap().execute_batch(sql).unwrap();
            read_jupedsim(&path, JupedsimOptions::default())
        };
        for fps in ["25", "25.0", "'25'"] {
            let r = with(&format!(
                "UPDATE metadata SET value = {fps} WHERE key = 'fps'"
            ));
            assert_eq!(r.unwrap().0.people[0].len(), 10, "fps {fps}");
        }
        let e = with("UPDATE metadata SET value = 1e308 WHERE key = 'fps'")
            .unwrap_err()
            .to_string();
        assert!(e.contains("m.sqlite") && e.contains("`fps` must be"), "{e}");
        let e = with(
            "DROP TABLE metadata; CREATE VIEW metadata(key, value) AS \
             WITH RECURSIVE r(n) AS (SELECT 1 UNION ALL SELECT n + 1 FROM r) \
             SELECT 'fps', n FROM r",
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("no `metadata` table"), "{e}");
        // A POI at infinity, or twice, is named.
        for (sql, want) in [
            (
                "INSERT INTO crowdfit_pois VALUES ('shop', 1e999, 2)",
                "POI `shop` is at (inf",
            ),
            (
                "INSERT INTO crowdfit_pois VALUES ('shop', 1, 2); \
                 INSERT INTO crowdfit_pois VALUES ('shop', 3, 4)",
                "POI `shop` has several rows",
            ),
        ] {
            let e = with(sql).unwrap_err().to_string();
            assert!(e.contains("m.sqlite") && e.contains(want), "{e}");
        }
        let _ = std::fs::remove_dir_all(&dir);
    }

    /// Frames 10^9 apart once made a `frame_data` row for every frame between them (a
    /// timeout and a 1.3 GB temporary file); a killed write's temporary file and journal
    /// stayed for ever.
    #[cfg(unix)]
    #[test]
    fn sparse_frames_write_a_row_each_and_dead_writes_are_cleaned_up() {
        let dir = scratch("jps2");
        let path = dir.join("far.sqlite");
        let mut s = Scene::new("far", 25.0);
        for (id, f) in [("a", 0), ("b", 1_000_000_000)] {
            s.people.push(walker(id, f, 2));
        }
        // A dead run's leftovers (4194999 is above any kernel's largest PID).
        let dead = dir.join(".far.sqlite.tmp-4194999");
        let journal = dir.join(".far.sqlite.tmp-4194999-journal");
        std::fs::write(&dead, b"partial").unwrap();
        std::fs::write(&journal, b"partial").unwrap();
        write_jupedsim(&path, &s, None).unwrap();
        let db = Connection::open(&path).unwrap();
        let rows: i64 = db
            .query_row("SELECT count(*) FROM frame_data", [], |r| r.get(0))
            .unwrap();
        assert_eq!(rows, 4);
        assert!(!dead.exists() && !journal.exists());
        let (back, _) = read_jupedsim(&path, JupedsimOptions::default()).unwrap();
        assert_eq!(back.people.len(), 2);
        let _ = std::fs::remove_dir_all(&dir);
    }
}
