//! Fitting recorded or simulated trajectories with a graph, and calibration: do the
//! graph's decision probabilities match where held-out examples truly went?

use std::collections::{BTreeMap, HashMap};
use std::sync::Arc;

use crowdfit_extract::extract;
use crowdfit_runtime::build::{Calibration, SceneFeed};
use crowdfit_runtime::{
    ActionId, Explanation, Fitter, FitterParams, Graph, TargetId, Verdict, id_of,
};
use crowdfit_traj::Scene;

use crate::{Error, Observer, Result};
use crowdfit_runtime::build::GraphParts;

/// Per track and frame, the id of what the fitted action is directed at.
pub type Targets = Vec<Vec<Option<String>>>;

/// Fits `scene` with `graph`: returns it with fitted tags (only the actions used, in
/// canonical order) and the per-track per-frame targets. `weights` scale actions for
/// every agent (`ACTION=W`). A scene at another frame rate than the graph's is fitted in
/// time (`Fitter::step_at`): each frame gets the tag current at its time.
pub fn fit_scene(
    graph: Arc<Graph>,
    scene: &Scene,
    params: FitterParams,
    weights: &[(String, f64)],
    obs: &dyn Observer,
) -> Result<(Scene, Targets)> {
    fit_scene_explained(graph, scene, params, weights, obs, None)
}

/// [`fit_scene`], and with `explain` every decision explained as one JSON line
/// ([`explanation_json`]), in the order they were made.
pub fn fit_scene_explained(
    graph: Arc<Graph>,
    scene: &Scene,
    params: FitterParams,
    weights: &[(String, f64)],
    obs: &dyn Observer,
    mut explain: Option<&mut String>,
) -> Result<(Scene, Targets)> {
    let mut params = params.with_explain(explain.is_some());
    // A file with groups says who walks alone too: nobody's companions are inferred.
    if !scene.groups.is_empty() {
        params = params.with_infer_companions(None);
    }
    let mut fitter = Fitter::new(graph, params)?;
    for (a, w) in weights {
        let id = fitter.graph().action_id(a)?;
        fitter.set_action_weight(id, *w)?;
    }
    let mut out = scene.clone();
    out.actions = fitter.graph().actions().clone();
    if let Some(p) = scene.pois.iter().find(|p| !p.pos.is_finite()) {
        return Err(Error::param(
            "POIs",
            "finite positions",
            format!("POI `{}` at ({}, {})", p.id, p.pos.x, p.pos.y),
        ));
    }
    let mut names: HashMap<u64, &str> = HashMap::new();
    let ids = scene
        .people
        .iter()
        .map(|t| ("person", t.id.as_str()))
        .chain(scene.pois.iter().map(|p| ("POI", p.id.as_str())));
    for (kind, id) in ids {
        if let Some(other) = names.insert(id_of(id), id) {
            let found = if other == id {
                format!("the id `{id}` twice (a {kind} and another person or POI)")
            } else {
                format!("`{other}` and `{id}`, whose 64-bit ids collide")
            };
            return Err(Error::param(
                "ids",
                "one id per person and POI; rename one",
                found,
            ));
        }
    }
    // The scene's groups: each member's group is its group's index.
    for (g, members) in scene.groups.iter().enumerate() {
        for m in members {
            fitter.set_group(id_of(m), Some(g as u64));
        }
    }
    let feed = SceneFeed::centred(scene, &fitter.graph().extract_params().heading);
    let index: HashMap<u64, usize> = feed
        .ids
        .iter()
        .enumerate()
        .map(|(i, &id)| (id, i))
        .collect();
    let mut targets: Targets = scene.people.iter().map(|t| vec![None; t.len()]).collect();
    // Only the frames someone is present: a frame with nobody would only drop every agent,
    // which the next frame with people does too (an agent missing from a step is dropped).
    let frames = scene.frames();
    let mut input = Vec::new();
    let same_rate = (scene.fps - fitter.graph().fps()).abs() < 1e-9;
    let graph = fitter.shared_graph().clone();
    for (i, &f) in frames.iter().enumerate() {
        if i % 250 == 0 {
            obs.progress(i as u64, frames.len() as u64);
        }
        feed.agents_at(f, &mut input);
        // At the graph's rate a frame is a graph frame; at another, the frame's time.
        let step = if same_rate {
            fitter.step(f, &input, &feed.pois)?
        } else {
            fitter.step_at(f as f64 / scene.fps, &input, &feed.pois)?
        };
        if let Some(out) = explain.as_deref_mut() {
            for e in step.explanations {
                out.push_str(&explanation_json(&graph, e, &names)?);
                out.push('\n');
            }
        }
        for (id, tag) in step.tags {
            let ti = index[id];
            let k = (f - out.people[ti].start_frame) as usize;
            out.people[ti].tags[k] = tag.action.0;
            targets[ti][k] = tag.target.map(|t| match t {
                TargetId::Agent(a) | TargetId::Poi(a) => names
                    .get(&a)
                    .map_or_else(|| a.to_string(), |s| (*s).to_owned()),
            });
        }
    }
    if std::env::var_os("CROWDFIT_DEBUG_STATS").is_some() {
        eprintln!("stats: {:?}", fitter.stats());
    }
    // Keep only the actions used, in canonical order (tracks are already canonical).
    out.canonicalize();
    Ok((out, targets))
}

/// One decision as a JSON object on one line: the agent and targets by their names in
/// the input, actions by name, the time in seconds (frame / the graph's fps), each
/// candidate's validity verdict, score, weight, probability and evidence
/// (`docs/formats.md`, "Explanations").
pub fn explanation_json(
    graph: &Graph,
    e: &Explanation,
    names: &HashMap<u64, &str>,
) -> Result<String> {
    use serde_json::json;
    let name = |id: u64| {
        names
            .get(&id)
            .map_or_else(|| id.to_string(), |s| (*s).to_owned())
    };
    let target = |t: Option<TargetId>| match t {
        Some(TargetId::Agent(a) | TargetId::Poi(a)) => json!(name(a)),
        None => serde_json::Value::Null,
    };
    let candidates: Vec<serde_json::Value> = e
        .candidates
        .iter()
        .map(|c| {
            let (validity, tgt) = match c.validity {
                Verdict::Invalid => ("invalid", None),
                Verdict::Unconstrained => ("unconstrained", None),
                Verdict::Directed(t) => ("directed", t),
            };
            json!({
                "action": graph.action_name(c.action),
                "validity": validity,
                "target": target(tgt),
                "score": c.score,
                "weight": c.weight,
                "probability": c.probability,
                "chance": c.chance,
                "continuation_refused": c.continuation_refused,
                "evidence": c.evidence.iter().map(|v| json!({
                    "source": v.source,
                    "person": v.person,
                    "frame": v.frame,
                    "examples": v.examples,
                    "contribution": v.contribution,
                })).collect::<Vec<_>>(),
            })
        })
        .collect();
    let v = json!({
        "agent": name(e.agent),
        "frame": e.frame,
        "time_s": e.frame as f64 / graph.fps(),
        "from": graph.action_name(e.from),
        "chosen": graph.action_name(e.chosen),
        "target": target(e.target),
        "draw": e.draw,
        "kind": if e.due.is_some() { "schedule" } else { "draw" },
        "due_frame": e.due.filter(|&d| d != i64::MAX),
        "candidates": candidates,
    });
    serde_json::to_string(&v).map_err(|e| Error::param("explain", "JSON", e))
}

/// One row of a calibration table: a target action, its mean predicted probability and
/// the share of the examples that truly went there.
#[derive(Debug, Clone, PartialEq)]
pub struct CalibrationRow {
    pub action: String,
    pub predicted: f64,
    pub truth: f64,
}

/// The calibration of decisions leaving `from`.
#[derive(Debug, Clone, PartialEq)]
pub struct CalibrationReport {
    pub from: String,
    /// Decisions scored.
    pub decisions: usize,
    pub rows: Vec<CalibrationRow>,
}

/// Scores every `step`-th example of `truth` that leaves `from` as a decision every Δ
/// frames would (the fitter's own candidate scores and probabilities, with `params`'s
/// W_none), and compares the mean probabilities with where the examples went.
pub fn calibration(
    graph: &Graph,
    truth: &Scene,
    from: &str,
    step: usize,
    params: FitterParams,
    obs: &dyn Observer,
) -> Result<CalibrationReport> {
    obs.message("extracting the examples");
    let ex = extract(&[truth], graph.extract_params())?;
    let Some(from_id) = graph.actions().id(from) else {
        return Err(Error::Unknown {
            what: "action",
            name: from.to_owned(),
            known: graph.actions().names().join(", "),
        });
    };
    let mut cal = Calibration::new(graph, params);
    let mut rows: BTreeMap<u16, (f64, f64)> = BTreeMap::new();
    let mut n = 0usize;
    let total = ex.examples.len().div_ceil(step.max(1)) as u64;
    for (i, e) in ex.examples.iter().step_by(step.max(1)).enumerate() {
        if i % 512 == 0 {
            obs.progress(i as u64, total);
        }
        if graph.actions().id(ex.actions.name(e.from)) != Some(from_id) {
            continue;
        }
        let probs = cal.probabilities(ActionId(from_id), &e.config);
        if probs.is_empty() {
            continue;
        }
        n += 1;
        for (k, p) in probs {
            rows.entry(k.0).or_default().0 += p;
        }
        if let Some(t) = graph.actions().id(ex.actions.name(e.to)) {
            rows.entry(t).or_default().1 += 1.0;
        }
    }
    let d = n.max(1) as f64;
    Ok(CalibrationReport {
        from: from.to_owned(),
        decisions: n,
        rows: rows
            .into_iter()
            .map(|(k, (p, t))| CalibrationRow {
                action: graph.actions().name(k).to_owned(),
                predicted: p / d,
                truth: t / d,
            })
            .collect(),
    })
}

impl CalibrationReport {
    /// The report as text, `mode` naming the graph's scoring mode.
    pub fn text(&self, mode: &str) -> String {
        use std::fmt::Write as _;
        let mut s = String::new();
        let _ = writeln!(
            s,
            "{} decisions from `{}` scored ({mode})",
            self.decisions, self.from
        );
        let _ = writeln!(s, "{:<16} {:>10} {:>10}", "to", "predicted", "true");
        for r in &self.rows {
            let _ = writeln!(
                s,
                "{:<16} {:>10.4} {:>10.4}",
                r.action, r.predicted, r.truth
            );
        }
        s
    }
}

/// The scoring mode of a graph in words (`symmetric similarity, uniform weights`).
pub fn scoring_mode(graph: &Graph) -> String {
    let p = graph.cluster_params();
    format!(
        "{} similarity, {} weights",
        if p.symmetric { "symmetric" } else { "one-way" },
        match p.weighting {
            crowdfit_cluster::Weighting::Uniform => "uniform",
            crowdfit_cluster::Weighting::TargetMap => "map",
        }
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crowdfit_traj::{Poi, Track, Vec2};

    /// Two POIs of one name were "ids that hash alike" without a name, and a POI at
    /// infinity was named by its hash.
    #[test]
    fn bad_pois_are_named_before_fitting() {
        let sf = crowdfit_sim::storefront::generate(
            &crowdfit_sim::storefront::StorefrontParams {
                seconds: 30.0,
                ..Default::default()
            },
            1,
        );
        let ex = extract(&[&sf.scene], &crowdfit_extract::ExtractParams::default()).unwrap();
        let maps = crowdfit_maps::build_maps(&ex, &crowdfit_maps::MapParams::default()).unwrap();
        let c = crowdfit_cluster::cluster_examples(
            &ex,
            &maps,
            &crowdfit_cluster::ClusterParams::defaults(ex.params.samples()),
        );
        let g = Arc::new(
            crowdfit_runtime::build::build_graph(&ex, maps, c, Default::default()).unwrap(),
        );
        let mut s = Scene::new("s", 25.0);
        s.people.push(Track {
            id: "a".into(),
            start_frame: 0,
            positions: vec![Vec2::ZERO; 5],
            tags: vec![0; 5],
            gaze_deg: None,
        });
        let poi = |x: f64| Poi {
            id: "shop".into(),
            pos: Vec2::new(x, 1.0),
        };
        let fit = |s: &Scene| {
            fit_scene(g.clone(), s, FitterParams::default(), &[], &crate::Quiet)
                .unwrap_err()
                .to_string()
        };
        s.pois = vec![poi(f64::INFINITY)];
        let e = fit(&s);
        assert!(e.contains("POI `shop`") && e.contains("inf"), "{e}");
        s.pois = vec![poi(1.0), poi(2.0)];
        let e = fit(&s);
        assert!(e.contains("`shop` twice"), "{e}");
    }
}
