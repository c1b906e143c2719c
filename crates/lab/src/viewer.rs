//! The crowd viewer: one self-contained HTML file that plays tagged tracks on a canvas,
//! several tagged files of the same tracks side by side (`crowdfit render viewer`,
//! `docs/viewer.md`).

use std::collections::{BTreeMap, HashMap};
use std::path::{Path, PathBuf};

use crowdfit_extract::{Region, StimKind};
use crowdfit_runtime::Graph;
use crowdfit_traj::Scene;
use serde_json::{Value, json};

use crowdfit_pipeline::fit::Targets;
use crowdfit_pipeline::inputs::{load_targets, scene_at};
use crowdfit_pipeline::{Error, Result};
use crowdfit_runtime::build::GraphParts;

/// The page; `__DATA__` and `__TITLE__` are filled in.
const TEMPLATE: &str = include_str!("../assets/viewer.html");

/// One tagged file's panel.
#[derive(Debug, Clone)]
pub struct Panel<'a> {
    /// The panel's heading ("action graph", "truth").
    pub label: String,
    /// Where it came from (shown in the page).
    pub name: String,
    pub scene: &'a Scene,
    /// Per track and frame, the id its action is directed at.
    pub targets: Option<&'a Targets>,
}

/// What the page holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ViewerStats {
    pub people: usize,
    pub frames: i64,
    pub panels: usize,
    pub bytes: usize,
}

/// The viewer of `panels` (all of the same tracks) as HTML. `graph` adds each action's
/// validity region and the region of influence; `explain` (the JSON lines of
/// `crowdfit fit --explain`, for the first panel's fit) adds each agent's last decision.
pub fn viewer_html(
    title: &str,
    panels: &[Panel<'_>],
    graph: Option<&Graph>,
    explain: Option<&str>,
) -> Result<String> {
    let Some(first) = panels.first() else {
        return Err(Error::param("viewer", "at least one tagged file", "none"));
    };
    let base = first.scene;
    for p in &panels[1..] {
        same_tracks(first, p)?;
    }
    // The union of the actions: `none` first, then by name, so colours are the same in
    // every viewer of the same actions.
    let none = crowdfit_traj::ActionSet::from_names::<&str>(&[])
        .name(crowdfit_traj::NONE)
        .to_owned();
    let mut names: std::collections::BTreeSet<String> = std::collections::BTreeSet::new();
    for p in panels {
        names.extend(p.scene.actions.names().iter().skip(1).cloned());
    }
    names.remove(&none);
    let actions: Vec<String> = std::iter::once(none).chain(names).collect();
    let index: HashMap<String, usize> = actions
        .iter()
        .enumerate()
        .map(|(i, n)| (n.clone(), i))
        .collect();
    let remaps: Vec<Vec<usize>> = panels
        .iter()
        .map(|p| {
            p.scene
                .actions
                .names()
                .iter()
                .map(|n| index.get(n).copied().unwrap_or(0))
                .collect()
        })
        .collect();
    if actions.len() > 250 {
        return Err(Error::param("viewer", "at most 250 actions", actions.len()));
    }
    // Positions, quantised to a step of at least 1 cm from the scene's corner.
    let (mut x0, mut y0, mut x1, mut y1) = (f64::MAX, f64::MAX, f64::MIN, f64::MIN);
    for t in &base.people {
        for p in &t.positions {
            x0 = x0.min(p.x);
            y0 = y0.min(p.y);
            x1 = x1.max(p.x);
            y1 = y1.max(p.y);
        }
    }
    if x0 > x1 {
        (x0, y0, x1, y1) = (0.0, 0.0, 0.0, 0.0);
    }
    let scale = ((x1 - x0).max(y1 - y0) / 65_535.0).max(0.01);
    let mut xy: Vec<u8> = Vec::new();
    for t in &base.people {
        for p in &t.positions {
            let qx = ((p.x - x0) / scale).round().clamp(0.0, 65_535.0) as u16;
            let qy = ((p.y - y0) / scale).round().clamp(0.0, 65_535.0) as u16;
            xy.extend_from_slice(&qx.to_le_bytes());
            xy.extend_from_slice(&qy.to_le_bytes());
        }
    }
    // Targets by index: tracks first, then POIs.
    let mut who: HashMap<&str, i64> = HashMap::new();
    for (i, p) in base.pois.iter().enumerate() {
        who.insert(p.id.as_str(), (base.people.len() + i) as i64);
    }
    for (i, t) in base.people.iter().enumerate() {
        who.insert(t.id.as_str(), i as i64);
    }
    let mut used = vec![false; actions.len()];
    let files: Vec<Value> = panels
        .iter()
        .zip(&remaps)
        .map(|(p, remap)| {
            let mut runs: Vec<i64> = Vec::new();
            for (ti, t) in p.scene.people.iter().enumerate() {
                let mut k = 0;
                while k < t.len() {
                    let a = remap[t.tags[k] as usize];
                    let tgt = target_at(p.targets, ti, k, &who);
                    let mut n = 1;
                    while k + n < t.len()
                        && remap[t.tags[k + n] as usize] == a
                        && target_at(p.targets, ti, k + n, &who) == tgt
                    {
                        n += 1;
                    }
                    used[a] = true;
                    runs.extend([n as i64, a as i64, tgt]);
                    k += n;
                }
            }
            json!({"label": p.label, "name": p.name, "runs": runs})
        })
        .collect();
    let (f0, f1) = base.frame_range();
    let region = graph.map_or_else(Region::default, |g| g.extract_params().region);
    let mut data = json!({
        "title": title,
        "fps": base.fps,
        "f0": f0,
        "f1": f1.max(f0 + 1),
        "origin": [x0, y0],
        "scale": scale,
        "actions": actions,
        "used": (0..actions.len()).filter(|&a| used[a]).collect::<Vec<_>>(),
        "tracks": base.people.iter().map(|t| json!({"id": t.id, "start": t.start_frame, "n": t.len()})).collect::<Vec<_>>(),
        "pois": base.pois.iter().map(|p| json!({"id": p.id, "x": p.pos.x, "y": p.pos.y})).collect::<Vec<_>>(),
        "xy": base64(&xy),
        "files": files,
        "region": {"half_x": region.half_x_m, "half_y": region.half_y_m},
    });
    if let Some(g) = graph {
        data["validity"] = validity(g);
    }
    if let Some(text) = explain {
        data["explain"] = explanations(text, &index)?;
    }
    let json = serde_json::to_string(&data).map_err(|e| Error::param("viewer", "JSON", e))?;
    Ok(fill(TEMPLATE, &html_escape(title), &script_safe(&json)))
}

/// JSON text that can stand inside a `<script>` element: every `<`, `>` and `&` (which
/// only occur inside strings) and the line separators U+2028/U+2029 as JSON escapes, so
/// neither `</script>` nor `<!--` nor `<script` can change how the HTML tokenizer reads
/// the element.
fn script_safe(json: &str) -> String {
    let mut out = String::with_capacity(json.len());
    for c in json.chars() {
        match c {
            '<' => out.push_str("\\u003c"),
            '>' => out.push_str("\\u003e"),
            '&' => out.push_str("\\u0026"),
            '\u{2028}' => out.push_str("\\u2028"),
            '\u{2029}' => out.push_str("\\u2029"),
            c => out.push(c),
        }
    }
    out
}

/// The template with its two placeholders filled, each found in the template itself and
/// never in what fills the other (a title `__DATA__` stays a title).
fn fill(template: &str, title: &str, data: &str) -> String {
    let (head, rest) = template.split_once("__TITLE__").unwrap_or((template, ""));
    let (mid, tail) = rest.split_once("__DATA__").unwrap_or((rest, ""));
    let mut out = String::with_capacity(template.len() + title.len() + data.len());
    out.push_str(head);
    out.push_str(title);
    out.push_str(mid);
    out.push_str(data);
    out.push_str(tail);
    out
}

fn target_at(t: Option<&Targets>, track: usize, k: usize, who: &HashMap<&str, i64>) -> i64 {
    t.and_then(|t| t.get(track))
        .and_then(|v| v.get(k))
        .and_then(|o| o.as_deref())
        .and_then(|id| who.get(id).copied())
        .unwrap_or(-1)
}

/// The panels must show the same people on the same frames at the same places.
fn same_tracks(a: &Panel<'_>, b: &Panel<'_>) -> Result<()> {
    let (sa, sb) = (a.scene, b.scene);
    let differ = |what: String| {
        Err(Error::param(
            "viewer",
            format!(
                "tagged files of the same tracks ({} and {})",
                a.name, b.name
            ),
            what,
        ))
    };
    if sa.people.len() != sb.people.len() {
        return differ(format!(
            "{} people against {}",
            sa.people.len(),
            sb.people.len()
        ));
    }
    for (ta, tb) in sa.people.iter().zip(&sb.people) {
        if ta.id != tb.id || ta.start_frame != tb.start_frame || ta.len() != tb.len() {
            return differ(format!(
                "track {} (frames {}..{}) against {} (frames {}..{})",
                ta.id,
                ta.start_frame,
                ta.end_frame(),
                tb.id,
                tb.start_frame,
                tb.end_frame()
            ));
        }
        if let Some(k) =
            (0..ta.len()).find(|&k| (ta.positions[k] - tb.positions[k]).length() > 1e-3)
        {
            return differ(format!(
                "{} at frame {}: ({:.3}, {:.3}) against ({:.3}, {:.3})",
                ta.id,
                ta.start_frame + k as i64,
                ta.positions[k].x,
                ta.positions[k].y,
                tb.positions[k].x,
                tb.positions[k].y
            ));
        }
    }
    Ok(())
}

/// Each action's validity circles, in the subject's local frame (x right, y along the
/// heading), by action name.
fn validity(g: &Graph) -> Value {
    let m = g.maps();
    let mut out = serde_json::Map::new();
    for (a, am) in m.per_action.iter().enumerate() {
        let mut circles = Vec::new();
        for k in StimKind::ALL {
            for c in am.validity[k.index()].iter().flatten() {
                circles.push(json!({
                    "kind": k.name(),
                    "x": c.centre[0],
                    "y": c.centre[1],
                    "r": c.radius_m,
                }));
            }
        }
        if !circles.is_empty() {
            out.insert(m.actions.name(a as u16).to_owned(), Value::Array(circles));
        }
    }
    Value::Object(out)
}

/// `crowdfit fit --explain` lines as, per agent, [frame, chosen, [[action, p, valid]]]
/// sorted by frame, candidates by probability.
fn explanations(text: &str, index: &HashMap<String, usize>) -> Result<Value> {
    let mut by_agent: BTreeMap<String, Vec<Value>> = BTreeMap::new();
    // A UTF-8 byte-order mark, as some editors write, is no content.
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    for (n, line) in text.lines().enumerate() {
        if line.trim().is_empty() {
            continue;
        }
        let bad = |what: &str| {
            Error::param(
                "--explain",
                "the JSON lines of `crowdfit fit --explain`",
                format!("line {}: {what}", n + 1),
            )
        };
        let v: Value = serde_json::from_str(line).map_err(|e| bad(&e.to_string()))?;
        let agent = v["agent"].as_str().ok_or_else(|| bad("no agent"))?;
        let frame = v["frame"].as_i64().ok_or_else(|| bad("no frame"))?;
        let act = |name: &Value| name.as_str().and_then(|s| index.get(s)).copied();
        let chosen =
            act(&v["chosen"]).ok_or_else(|| bad("a chosen action the files do not have"))?;
        let mut cands: Vec<(usize, f64, bool)> = v["candidates"]
            .as_array()
            .ok_or_else(|| bad("no candidates"))?
            .iter()
            .filter_map(|c| {
                Some((
                    act(&c["action"])?,
                    c["probability"].as_f64()?,
                    c["validity"] != "invalid",
                ))
            })
            .collect();
        cands.sort_by(|a, b| b.1.total_cmp(&a.1).then(a.0.cmp(&b.0)));
        let cands: Vec<Value> = cands
            .into_iter()
            .map(|(a, p, ok)| json!([a, (p * 1e4).round() / 1e4, u8::from(ok)]))
            .collect();
        by_agent
            .entry(agent.to_owned())
            .or_default()
            .push(json!([frame, chosen, cands]));
    }
    for list in by_agent.values_mut() {
        list.sort_by_key(|d| d[0].as_i64());
    }
    Ok(json!(by_agent))
}

fn html_escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

fn base64(b: &[u8]) -> String {
    const A: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut s = String::with_capacity(b.len().div_ceil(3) * 4);
    for c in b.chunks(3) {
        let n = (u32::from(c[0]) << 16)
            | (u32::from(*c.get(1).unwrap_or(&0)) << 8)
            | u32::from(*c.get(2).unwrap_or(&0));
        s.push(A[(n >> 18) as usize & 63] as char);
        s.push(A[(n >> 12) as usize & 63] as char);
        s.push(if c.len() > 1 {
            A[(n >> 6) as usize & 63] as char
        } else {
            '='
        });
        s.push(if c.len() > 2 {
            A[n as usize & 63] as char
        } else {
            '='
        });
    }
    s
}

/// What `crowdfit render viewer` reads: tagged files (with optional labels), a graph and
/// explanations.
#[derive(Debug, Clone, Default)]
pub struct ViewerInputs {
    pub files: Vec<PathBuf>,
    /// One per file; the file's stem when missing.
    pub labels: Vec<String>,
    pub graph: Option<PathBuf>,
    pub explain: Option<PathBuf>,
    /// Frames per second of the files (default 25).
    pub fps: Option<f64>,
    pub title: Option<String>,
}

/// Reads the inputs and writes the viewer to `out` (atomically).
pub fn write_viewer(inputs: &ViewerInputs, out: &Path) -> Result<ViewerStats> {
    let mut read: Vec<_> = inputs
        .files
        .iter()
        .map(|p| ("FILES", p.as_path()))
        .collect();
    read.extend(inputs.graph.as_deref().map(|p| ("--graph", p)));
    read.extend(inputs.explain.as_deref().map(|p| ("--explain", p)));
    crowdfit_pipeline::inputs::check_outputs(&read, &[("--out", out)])?;
    let graph = inputs.graph.as_deref().map(Graph::load).transpose()?;
    let fps = inputs
        .fps
        .or(graph.as_ref().map(Graph::fps))
        .unwrap_or(25.0);
    let mut scenes = Vec::new();
    for path in &inputs.files {
        let scene = scene_at(path, fps)?;
        let targets = load_targets(path, &scene)?;
        scenes.push((path, scene, targets));
    }
    let explain = inputs
        .explain
        .as_deref()
        .map(|p| -> Result<String> {
            let file = std::fs::File::open(p).map_err(|e| Error::io("reading", p, e))?;
            Ok(crowdfit_traj::read_text(p, std::io::BufReader::new(file))?)
        })
        .transpose()?;
    let panels: Vec<Panel<'_>> = scenes
        .iter()
        .enumerate()
        .map(|(i, (path, scene, targets))| Panel {
            label: inputs.labels.get(i).cloned().unwrap_or_else(|| {
                path.file_stem()
                    .map(|s| s.to_string_lossy().into_owned())
                    .unwrap_or_default()
            }),
            name: path.display().to_string(),
            scene,
            targets: targets.as_ref(),
        })
        .collect();
    let title = inputs.title.clone().unwrap_or_else(|| {
        format!(
            "crowdfit viewer: {}",
            panels
                .iter()
                .map(|p| p.label.as_str())
                .collect::<Vec<_>>()
                .join(" · ")
        )
    });
    let html =
        viewer_html(&title, &panels, graph.as_ref(), explain.as_deref()).map_err(|e| {
            match (&e, &inputs.explain) {
                (Error::Param { name, .. }, Some(p)) if name == "--explain" => {
                    Error::input(p, e.to_string())
                }
                _ => e,
            }
        })?;
    crowdfit_artifact::write_atomic(out, html.as_bytes())?;
    let (f0, f1) = scenes[0].1.frame_range();
    Ok(ViewerStats {
        people: scenes[0].1.people.len(),
        frames: f1 - f0,
        panels: panels.len(),
        bytes: html.len(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn base64_matches_the_rfc_vectors() {
        for (i, o) in [
            ("", ""),
            ("f", "Zg=="),
            ("fo", "Zm8="),
            ("foo", "Zm9v"),
            ("foob", "Zm9vYg=="),
            ("fooba", "Zm9vYmE="),
            ("foobar", "Zm9vYmFy"),
        ] {
            assert_eq!(base64(i.as_bytes()), o);
        }
    }

    /// `<!--<script>` in any string once swallowed the viewer's own script; `__DATA__` in
    /// a title once received the data.
    #[test]
    fn embedded_data_cannot_change_the_page() {
        let json = serde_json::to_string(&serde_json::json!({
            "id": "<!--<script>\u{2028}</script>&",
            "__DATA__": "__TITLE__",
        }))
        .unwrap();
        let safe = script_safe(&json);
        assert!(!safe.contains(['<', '>', '&', '\u{2028}']), "{safe}");
        let back: serde_json::Value = serde_json::from_str(&safe).unwrap();
        assert_eq!(back["id"], "<!--<script>\u{2028}</script>&");
        assert_eq!(TEMPLATE.matches("__TITLE__").count(), 1);
        assert_eq!(TEMPLATE.matches("__DATA__").count(), 1);
        let page = fill(TEMPLATE, "__DATA__ x", &safe);
        assert!(page.contains("<title>__DATA__ x</title>"));
        assert!(page.contains(&safe) && page.matches("__DATA__").count() == 1 + 1);
    }
}
