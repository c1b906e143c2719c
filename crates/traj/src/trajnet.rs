//! TrajNet++ ndjson: one JSON object per line, `{"scene": {"id", "p", "s", "e", "fps",
//! "tag"}}` or `{"track": {"f", "p", "x", "y"}}`. Frames are video frames; a scene's
//! `fps` is the annotation rate (2.5 in TrajNet++), so the video rate is the usual frame
//! step times it. crowdfit writes one scene line per person, with the person's crowdfit
//! id in `name` and its group in `group`, and its actions in each track line's `action`
//! and `target` (fields TrajNet++ tools ignore). `docs/formats.md` says what is kept and lost.

use std::collections::{BTreeMap, BTreeSet, HashMap};
use std::path::Path;

use serde_json::{Value, json};

use crate::points::{Sample, Samples, scene_from_samples, usual_step};
use crate::{ActionSet, Error, ImportReport, NONE, Scene, Vec2};

/// Options of the ndjson reader.
#[derive(Debug, Clone, Copy)]
pub struct TrajnetOptions {
    /// Output frame rate.
    pub fps: f64,
    /// The video frame rate the `f` numbers count; inferred from the scene lines' `fps`
    /// and the usual frame step when `None`.
    pub source_fps: Option<f64>,
    /// Longer gaps between samples split a track, seconds.
    pub max_gap_s: f64,
}

impl Default for TrajnetOptions {
    fn default() -> Self {
        Self {
            fps: 25.0,
            source_fps: None,
            max_gap_s: 1.0,
        }
    }
}

/// Reads a TrajNet++ ndjson file.
pub fn read_trajnet(path: &Path, opts: TrajnetOptions) -> Result<(Scene, ImportReport), Error> {
    let bytes = std::fs::read(path).map_err(|source| Error::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let text = crate::limits::utf8(path, bytes)?;
    read_trajnet_str(path, &text, opts)
}

/// Reads ndjson text; `path` names the source in errors.
pub fn read_trajnet_str(
    path: &Path,
    text: &str,
    opts: TrajnetOptions,
) -> Result<(Scene, ImportReport), Error> {
    crate::limits::check_lines(path, text.as_bytes())?;
    // A UTF-8 byte-order mark, as some editors write, is no content.
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let mut report = ImportReport::default();
    let bad = |line: u64, message: String| Error::Malformed {
        path: path.to_path_buf(),
        line,
        message,
    };
    // Frames per person, as read: (f, position, line, action name).
    type Row = (f64, Vec2, u64, Option<String>);
    let mut rows: BTreeMap<i64, Vec<Row>> = BTreeMap::new();
    let mut names: HashMap<i64, String> = HashMap::new();
    let mut groups: HashMap<i64, String> = HashMap::new();
    let mut rates: Vec<f64> = Vec::new();
    for (i, raw) in text.split('\n').enumerate() {
        let line = i as u64 + 1;
        let l = raw.trim();
        if l.is_empty() {
            continue;
        }
        let v: Value =
            serde_json::from_str(l).map_err(|e| bad(line, format!("not a JSON object: {e}")))?;
        if let Some(s) = v.get("scene") {
            if let Some(f) = s.get("fps").and_then(Value::as_f64)
                && f > 0.0
                && f.is_finite()
            {
                rates.push(f);
            }
            if let (Some(p), Some(n)) = (
                s.get("p").and_then(Value::as_i64),
                s.get("name").and_then(Value::as_str),
            ) {
                names.insert(p, n.to_owned());
            }
            if let (Some(p), Some(g)) = (
                s.get("p").and_then(Value::as_i64),
                s.get("group").and_then(Value::as_str),
            ) {
                groups.insert(p, g.to_owned());
            }
            continue;
        }
        let Some(t) = v.get("track") else {
            return Err(bad(
                line,
                "expected a `scene` or a `track` object".to_owned(),
            ));
        };
        let num = |k: &str| -> Result<f64, Error> {
            match t.get(k).and_then(Value::as_f64) {
                Some(x) if x.is_finite() => Ok(x),
                _ => Err(crate::csv_io::bad(
                    path,
                    line,
                    k,
                    "a finite number",
                    &t.get(k).map_or("nothing".to_owned(), Value::to_string),
                )),
            }
        };
        let (f, p, x, y) = (num("f")?, num("p")?, num("x")?, num("y")?);
        if f.fract() != 0.0 || f.abs() > crate::resample::MAX_FRAME as f64 {
            return Err(crate::csv_io::bad(
                path,
                line,
                "f",
                "a whole frame number within ±2^53",
                &f.to_string(),
            ));
        }
        if p.fract() != 0.0 || p.abs() > 9.0e15 {
            return Err(crate::csv_io::bad(
                path,
                line,
                "p",
                "a whole pedestrian id",
                &p.to_string(),
            ));
        }
        let action = t
            .get("action")
            .and_then(Value::as_str)
            .filter(|a| !a.is_empty() && *a != "none")
            .map(str::to_owned);
        report.rows += 1;
        rows.entry(p as i64)
            .or_default()
            .push((f, Vec2::new(x, y), line, action));
    }
    if report.rows == 0 {
        return Err(Error::Empty {
            path: path.to_path_buf(),
            expected: "TrajNet++ `track` lines `{\"track\": {\"f\", \"p\", \"x\", \"y\"}}`"
                .to_owned(),
        });
    }
    let used: BTreeSet<&str> = rows
        .values()
        .flatten()
        .filter_map(|r| r.3.as_deref())
        .collect();
    let actions = ActionSet::from_names(&used.into_iter().collect::<Vec<_>>());
    // Frames → seconds: the video rate is the usual frame step × the annotation rate.
    let mut frames: Samples = BTreeMap::new();
    for (p, list) in &rows {
        frames.insert(
            p.to_string(),
            list.iter()
                .map(|r| Sample {
                    t: r.0,
                    pos: r.1,
                    line: r.2,
                    tag: NONE,
                })
                .collect(),
        );
    }
    let step = usual_step(&frames).unwrap_or(1.0);
    let source_fps = match opts.source_fps {
        Some(f) => f,
        None => {
            rates.sort_by(f64::total_cmp);
            let annotation = rates.get(rates.len() / 2).copied().unwrap_or(2.5);
            step * annotation
        }
    };
    let mut samples: Samples = BTreeMap::new();
    let group_of: HashMap<String, String> = groups
        .iter()
        .map(|(p, g)| {
            (
                names.get(p).cloned().unwrap_or_else(|| p.to_string()),
                g.clone(),
            )
        })
        .collect();
    for (p, list) in rows {
        let id = names.get(&p).cloned().unwrap_or_else(|| p.to_string());
        samples.insert(
            id,
            list.into_iter()
                .map(|(f, pos, line, a)| Sample {
                    t: f / source_fps,
                    pos,
                    line,
                    tag: a.and_then(|a| actions.id(&a)).unwrap_or(NONE),
                })
                .collect(),
        );
    }
    let scene = scene_from_samples(
        path,
        {
            let mut s = Scene::new(&crate::csv_io::stem(path), opts.fps);
            s.actions = actions;
            s
        },
        samples,
        step / source_fps,
        opts.max_gap_s,
        &mut report,
    )?;
    let mut scene = scene;
    scene.groups = crate::groups::groups_from_names(&scene, &group_of);
    scene.canonicalize();
    Ok((scene, report))
}

/// Pedestrian numbers for TrajNet++ (which wants integers): the ids themselves when they
/// all are distinct non-negative integers, bare or as the `p<N>` that numbered formats
/// are read as, else 1, 2, … in track order.
pub(crate) fn numeric_ids(scene: &Scene) -> Vec<i64> {
    let parsed: Vec<Option<i64>> = scene
        .people
        .iter()
        .map(|t| {
            let n =
                t.id.strip_prefix(crate::scene::PERSON_PREFIX)
                    .unwrap_or(&t.id);
            n.parse::<i64>().ok().filter(|v| *v >= 0)
        })
        .collect();
    let distinct: BTreeSet<i64> = parsed.iter().flatten().copied().collect();
    if parsed.iter().all(Option::is_some) && distinct.len() == parsed.len() {
        parsed.into_iter().flatten().collect()
    } else {
        (1..=scene.people.len() as i64).collect()
    }
}

/// The scene as TrajNet++ ndjson: a `scene` line per person (with its crowdfit id as
/// `name`), then `track` lines by frame and person, with `action` (and `target`, when
/// `targets` are given) on the frames that have one.
pub fn write_trajnet_string(scene: &Scene, targets: Option<&[Vec<Option<String>>]>) -> String {
    let ids = numeric_ids(scene);
    let groups = crate::groups::group_names(scene);
    let mut out = String::new();
    for (i, t) in scene.people.iter().enumerate() {
        let mut line = json!({"scene": {
            "id": i,
            "p": ids[i],
            "s": t.start_frame,
            "e": t.end_frame() - 1,
            "fps": scene.fps,
            "tag": 0,
            "name": t.id,
        }});
        if let Some(g) = groups.get(t.id.as_str()) {
            line["scene"]["group"] = json!(g);
        }
        out.push_str(&line.to_string());
        out.push('\n');
    }
    let mut rows: Vec<(i64, usize, usize)> = Vec::new();
    for (i, t) in scene.people.iter().enumerate() {
        for k in 0..t.len() {
            rows.push((t.start_frame + k as i64, i, k));
        }
    }
    rows.sort_unstable();
    for (f, i, k) in rows {
        let t = &scene.people[i];
        let mut track = json!({
            "f": f,
            "p": ids[i],
            "x": round_m(t.positions[k].x),
            "y": round_m(t.positions[k].y),
        });
        if t.tags[k] != NONE {
            track["action"] = json!(scene.actions.name(t.tags[k]));
        }
        if let Some(tg) = targets
            .and_then(|tg| tg.get(i))
            .and_then(|v| v.get(k))
            .and_then(|o| o.as_deref())
        {
            track["target"] = json!(tg);
        }
        out.push_str(&json!({ "track": track }).to_string());
        out.push('\n');
    }
    out
}

/// Metres to the millimetre, as the other writers round.
fn round_m(v: f64) -> f64 {
    (v * 1000.0).round() / 1000.0
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_trajnet_frames_at_the_video_rate() {
        // ETH-style: frames step 10 at an annotation rate of 2.5 fps → 25 fps video.
        let text = r#"{"scene": {"id": 0, "p": 7, "s": 780, "e": 800, "fps": 2.5, "tag": [1, []]}}
{"track": {"f": 780, "p": 7, "x": 1.0, "y": 2.0}}
{"track": {"f": 790, "p": 7, "x": 1.4, "y": 2.0}}
{"track": {"f": 800, "p": 7, "x": 1.8, "y": 2.0}}
"#;
        let (s, rep) =
            read_trajnet_str(Path::new("eth.ndjson"), text, TrajnetOptions::default()).unwrap();
        assert_eq!(rep.rows, 3);
        let t = &s.people[0];
        assert_eq!((t.id.as_str(), t.start_frame, t.len()), ("7", 780, 21));
        assert!((t.positions[5].x - 1.2).abs() < 1e-9);
    }

    #[test]
    fn groups_round_trip_through_the_scene_lines() {
        let mut s = Scene::new("t", 25.0);
        for id in ["ann", "bo", "cy"] {
            s.people.push(crate::Track {
                id: id.into(),
                start_frame: 0,
                positions: (0..30).map(|k| Vec2::new(0.04 * k as f64, 0.0)).collect(),
                tags: vec![NONE; 30],
                gaze_deg: None,
            });
        }
        s.groups = vec![vec!["ann".into(), "cy".into()]];
        let text = write_trajnet_string(&s, None);
        assert!(text.contains("\"group\":\"g1\""), "{text}");
        let opts = TrajnetOptions {
            source_fps: Some(25.0),
            ..TrajnetOptions::default()
        };
        let (back, _) = read_trajnet_str(Path::new("t.ndjson"), &text, opts).unwrap();
        assert_eq!(back.people.len(), 3);
        assert_eq!(back.groups, s.groups);
    }

    #[test]
    fn errors_name_the_line() {
        let e = read_trajnet_str(
            Path::new("x.ndjson"),
            "{\"track\": {\"f\": 1, \"p\": 1, \"x\": 0, \"y\": 0}}\n{\"track\": {\"f\": 2, \"p\": 1, \"x\": \"a\", \"y\": 0}}\n",
            TrajnetOptions::default(),
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("x.ndjson:2") && e.contains("`x`"), "{e}");
        let e = read_trajnet_str(Path::new("x.ndjson"), "{oops\n", TrajnetOptions::default())
            .unwrap_err()
            .to_string();
        assert!(e.contains("x.ndjson:1") && e.contains("JSON"), "{e}");
    }
}
