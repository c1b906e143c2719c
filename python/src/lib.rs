//! `crowdfit._crowdfit`: the Rust side of the Python package (`python/crowdfit`).
//!
//! Tables cross the boundary as annotated CSV text (`frame,id,kind,x,y,action[,target]`,
//! `docs/formats.md`), which the Python side turns into pandas DataFrames; the live
//! [`Fitter`] takes and returns numpy arrays. Every Rust error becomes a
//! `crowdfit.CrowdfitError` (a `ValueError`) whose message is the Rust error's, or a
//! `FileNotFoundError` for a missing file. Preprocessing, fitting and `advance` run with
//! the GIL released.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use crowdfit_pipeline::eval::{Measured, ReportFormat, report};
use crowdfit_pipeline::inputs::{Format, PixelFiles, load_scene, load_targets, write_scene};
use crowdfit_pipeline::params::{ImportParams, PixelParams, PreprocessOptions};
use crowdfit_pipeline::runtime::{
    ActionId, AgentInput, Detail, EventKind, Fitter as RtFitter, FitterParams, Graph as RtGraph,
    KernelQuery, Method, PoiInput, TargetId, Walking,
};
use crowdfit_pipeline::traj::{CsvOptions, PixelOptions, Scene, read_csv_str, read_targets_str};
use crowdfit_pipeline::{Quiet, stages, tune};
use glam::DVec2;
use numpy::{IntoPyArray, PyArray1, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::create_exception;
use pyo3::exceptions::{PyFileNotFoundError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict};

create_exception!(
    _crowdfit,
    CrowdfitError,
    PyValueError,
    "An error of crowdfit: bad input, a bad file, an unknown action."
);

/// The error and its causes, as one message.
fn err(e: impl std::error::Error) -> PyErr {
    let mut msg = e.to_string();
    let mut src = e.source();
    while let Some(s) = src {
        let t = s.to_string();
        if !msg.contains(&t) {
            msg.push_str(": ");
            msg.push_str(&t);
        }
        src = s.source();
    }
    CrowdfitError::new_err(msg)
}

/// A FileNotFoundError naming `path` when it does not exist.
fn exists(path: &Path) -> PyResult<()> {
    if path.exists() || path == Path::new("-") {
        Ok(())
    } else {
        Err(PyFileNotFoundError::new_err(format!(
            "{}: no such file",
            path.display()
        )))
    }
}

/// A format by the name the command line gives it (`Format::name`), or one of the
/// names of what it holds (`obsmat`, `jupedsim`, `trajnet`).
fn format_of(name: Option<&str>) -> PyResult<Option<Format>> {
    let Some(n) = name else {
        return Ok(None);
    };
    let n = n.to_ascii_lowercase();
    let alias = match n.as_str() {
        "obsmat" => "eth",
        "jupedsim" => "sqlite",
        "trajnet" => "ndjson",
        other => other,
    };
    Format::ALL
        .into_iter()
        .find(|f| f.name() == alias)
        .map(Some)
        .ok_or_else(|| {
            let names: Vec<&str> = Format::ALL.iter().map(|f| f.name()).collect();
            CrowdfitError::new_err(format!(
                "unknown format `{n}`; expected {}",
                names.join(", ")
            ))
        })
}

fn positive_fps(fps: f64) -> PyResult<f64> {
    if fps > 0.0 && fps.is_finite() {
        Ok(fps)
    } else {
        Err(CrowdfitError::new_err(format!(
            "fps must be a positive number of frames per second, got {fps}"
        )))
    }
}

/// A table's CSV text as a scene with its targets.
type Tagged = (Scene, Option<Vec<Vec<Option<String>>>>);

fn scene_of_text(text: &str, fps: f64) -> PyResult<Tagged> {
    let name = Path::new("<DataFrame>");
    let opts = CsvOptions {
        fps: positive_fps(fps)?,
        ..CsvOptions::default()
    };
    let (scene, _) = read_csv_str(name, text, opts).map_err(err)?;
    let targets = read_targets_str(name, text, &scene).map_err(err)?;
    Ok((scene, targets))
}

fn text_of(scene: &Scene, targets: Option<&[Vec<Option<String>>]>) -> PyResult<String> {
    crowdfit_pipeline::traj::write_csv_string(scene, targets).map_err(err)
}

/// read_text(path, format=None, fps=25.0, homography=None, pixel_order="row-col",
/// actions=None, camera=None, smooth=0.4, join=True) -> str: any file crowdfit reads, as
/// annotated CSV text (with its `target` column when the file has one). The pixel formats
/// (CVAT, MOTChallenge, KPF) need `homography` or `camera`; `fps` is then the video's rate.
#[pyfunction]
#[pyo3(signature = (path, format=None, fps=25.0, homography=None, pixel_order="row-col", actions=None, camera=None, smooth=PixelOptions::SMOOTH_S, join=true))]
#[allow(clippy::too_many_arguments)]
fn read_text(
    py: Python<'_>,
    path: PathBuf,
    format: Option<&str>,
    fps: f64,
    homography: Option<PathBuf>,
    pixel_order: &str,
    actions: Option<PathBuf>,
    camera: Option<PathBuf>,
    smooth: f64,
    join: bool,
) -> PyResult<String> {
    exists(&path)?;
    for f in homography.iter().chain(actions.iter()).chain(camera.iter()) {
        exists(f)?;
    }
    let files = PixelFiles {
        homography: homography.as_deref(),
        order: pixel_order.parse().map_err(CrowdfitError::new_err)?,
        camera: camera.as_deref(),
        actions: actions.as_deref(),
    };
    let mut pixels = PixelParams {
        smooth_s: smooth,
        join_fragments: join,
        ..PixelParams::default()
    };
    files.apply(&mut pixels).map_err(err)?;
    let p = ImportParams {
        format: format_of(format)?,
        fps: positive_fps(fps)?,
        pixels,
        ..ImportParams::default()
    };
    py.detach(|| {
        let scene = load_scene(&path, &p, None).map_err(err)?.scene;
        let targets = load_targets(&path, &scene).map_err(err)?;
        text_of(&scene, targets.as_deref())
    })
}

/// write_text(text, path, fps=25.0): annotated CSV text written in the format `path`'s
/// name says (.csv, .ndjson, .sqlite/.db), atomically.
#[pyfunction]
#[pyo3(signature = (text, path, fps=25.0))]
fn write_text(py: Python<'_>, text: &str, path: PathBuf, fps: f64) -> PyResult<()> {
    let (scene, targets) = scene_of_text(text, fps)?;
    py.detach(|| write_scene(&path, &scene, targets.as_deref()).map_err(err))
}

/// preprocess(inputs, out, tune=False, force=False) -> str: the whole pipeline into folder
/// `out` (each stage cached); returns the graph artifact's path.
#[pyfunction]
#[pyo3(signature = (inputs, out, tune=false, force=false))]
fn preprocess(
    py: Python<'_>,
    inputs: Vec<PathBuf>,
    out: PathBuf,
    tune: bool,
    force: bool,
) -> PyResult<String> {
    if inputs.is_empty() {
        return Err(CrowdfitError::new_err(
            "preprocess needs at least one input",
        ));
    }
    for i in &inputs {
        exists(i)?;
    }
    py.detach(|| {
        let mut o = PreprocessOptions::default();
        if tune {
            let t = tune::TuneOptions {
                base: o,
                ..tune::TuneOptions::default()
            };
            let r = tune::tune(&inputs, &t, &out, force, &Quiet).map_err(err)?;
            tune::write_tables(&r, &out, None).map_err(err)?;
            o = r.options;
        }
        let done = stages::preprocess(&inputs, &o, &out, force, &Quiet).map_err(err)?;
        Ok(done.graph.display().to_string())
    })
}

/// An action graph: what `preprocess` makes and a fitter runs over.
#[pyclass(name = "Graph", module = "crowdfit._crowdfit", frozen)]
struct Graph {
    inner: Arc<RtGraph>,
}

#[pymethods]
impl Graph {
    /// Graph.load(path) -> Graph: reads a graph artifact (`graph.bin`).
    #[staticmethod]
    fn load(py: Python<'_>, path: PathBuf) -> PyResult<Self> {
        exists(&path)?;
        let g = py.detach(|| RtGraph::load(&path).map_err(err))?;
        Ok(Self { inner: Arc::new(g) })
    }

    /// Graph.from_bytes(b) -> Graph: a graph artifact's bytes.
    #[staticmethod]
    fn from_bytes(b: &[u8]) -> PyResult<Self> {
        let g = RtGraph::from_bytes(b).map_err(err)?;
        Ok(Self { inner: Arc::new(g) })
    }

    /// The action names, `none` first.
    #[getter]
    fn actions(&self) -> Vec<String> {
        self.inner.actions().names().to_vec()
    }

    /// Frames per second of the graph.
    #[getter]
    fn fps(&self) -> f64 {
        self.inner.fps()
    }

    /// graph.walking(action) -> dict: what the action (a name or an id) does to walking:
    /// what the training tracks measured (frames, mean_speed_mps, speed_ratio, stop_share,
    /// facing, facing_by_chance) and the gait a crowd whose idle walkers never stand walks
    /// it with (stop_chance, walk_factor).
    fn walking<'py>(
        &self,
        py: Python<'py>,
        action: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let id = action_of(&self.inner, action)?;
        walking_dict(py, &self.inner.walking(id))
    }

    fn __repr__(&self) -> String {
        format!(
            "Graph({} actions at {} fps)",
            self.inner.actions().len(),
            self.inner.fps()
        )
    }
}

fn walking_dict<'py>(py: Python<'py>, w: &Walking) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("frames", w.frames)?;
    d.set_item("mean_speed_mps", w.mean_speed_mps)?;
    d.set_item("speed_ratio", w.speed_ratio)?;
    d.set_item("stop_share", w.stop_share)?;
    d.set_item("facing", w.facing)?;
    d.set_item("facing_by_chance", w.facing_by_chance)?;
    d.set_item("stop_chance", w.stop_chance)?;
    d.set_item("walk_factor", w.walk_factor)?;
    Ok(d)
}

/// An action given by name or by id (its index in `graph.actions`), as the runtime's id.
fn action_of(graph: &RtGraph, action: &Bound<'_, PyAny>) -> PyResult<ActionId> {
    if let Ok(name) = action.extract::<String>() {
        return graph.action_id(&name).map_err(err);
    }
    let n = graph.actions().len();
    match action.extract::<i64>() {
        Ok(id) if (0..n as i64).contains(&id) => Ok(ActionId(id as u16)),
        Ok(id) => Err(CrowdfitError::new_err(format!(
            "unknown action id {id}; the graph's ids are 0 to {} ({})",
            n - 1,
            graph.actions().names().join(", ")
        ))),
        Err(_) => Err(pyo3::exceptions::PyTypeError::new_err(format!(
            "an action is a name (str) or an id (int), not {}",
            action.get_type().name()?
        ))),
    }
}

fn method_of(m: &str) -> PyResult<Method> {
    m.parse::<Method>().map_err(err)
}

/// `None` (the default for the timing), `"exact"` or `"table"`.
fn kernel_query_of(q: Option<&str>) -> PyResult<Option<KernelQuery>> {
    q.map(|q| q.parse::<KernelQuery>().map_err(err)).transpose()
}

/// fit_text(graph, text, seed=1, method="graph", fps=None) -> str: the table's tracks
/// tagged by `graph` (annotated CSV text with `action` and `target`).
#[pyfunction]
#[pyo3(signature = (graph, text, seed=1, method="graph", fps=None))]
fn fit_text(
    py: Python<'_>,
    graph: &Graph,
    text: &str,
    seed: u64,
    method: &str,
    fps: Option<f64>,
) -> PyResult<String> {
    let fps = fps.unwrap_or(graph.inner.fps());
    let (scene, _) = scene_of_text(text, fps)?;
    let params = FitterParams::default()
        .with_seed(seed)
        .with_method(method_of(method)?);
    let g = Arc::clone(&graph.inner);
    py.detach(|| {
        let (fitted, targets) =
            crowdfit_pipeline::fit::fit_scene(g, &scene, params, &[], &Quiet).map_err(err)?;
        text_of(&fitted, Some(&targets))
    })
}

/// evaluate_json(truth, fitted, fps=25.0) -> str: the `crowdfit eval` figures of the
/// fitted table against the truth, as JSON.
#[pyfunction]
#[pyo3(signature = (truth, fitted, fps=25.0))]
fn evaluate_json(truth: &str, fitted: &str, fps: f64) -> PyResult<String> {
    let (ts, tt) = scene_of_text(truth, fps)?;
    let (fs, ft) = scene_of_text(fitted, fps)?;
    let t = Measured::of("truth", &ts, tt.as_ref());
    let f = Measured::of("fitted", &fs, ft.as_ref());
    report(&t, &[f], ReportFormat::Json).map_err(err)
}

/// The tags of one `advance`, aligned with the ids passed.
#[pyclass(name = "Step", module = "crowdfit._crowdfit", frozen)]
struct Step {
    /// Per agent, the index of its action in `graph.actions` (0: none).
    #[pyo3(get)]
    action_ids: Py<PyArray1<u16>>,
    /// Per agent, the id of whom or what its action is directed at (0 where its kind is 0).
    #[pyo3(get)]
    targets: Py<PyArray1<i64>>,
    /// Per agent, what the target is: 0 nothing, 1 an agent, 2 a POI.
    #[pyo3(get)]
    target_kinds: Py<PyArray1<u8>>,
    /// (agent, action, target or None, "started" | "ended"), in order.
    #[pyo3(get)]
    events: Vec<(i64, String, Option<i64>, &'static str)>,
    /// Graph frames the call ran.
    #[pyo3(get)]
    frames: u32,
}

/// The live fitter: feed agent positions every frame, read action tags.
#[pyclass(name = "Fitter", module = "crowdfit._crowdfit")]
struct Fitter {
    inner: RtFitter,
    graph: Arc<RtGraph>,
    /// Reused per call: the agents in input order.
    input: Vec<AgentInput>,
    order: Vec<(u64, usize)>,
}

/// A target as (id, kind), the C ABI's convention: kind 0 (and id 0) for none.
fn target_pair(t: Option<TargetId>) -> (i64, u8) {
    match t {
        None => (0, 0),
        Some(TargetId::Agent(a)) => (a as i64, 1),
        Some(TargetId::Poi(p)) => (p as i64, 2),
    }
}

fn id_u64(id: i64) -> PyResult<u64> {
    u64::try_from(id).map_err(|_| CrowdfitError::new_err(format!("agent id {id} is negative")))
}

#[pymethods]
impl Fitter {
    #[new]
    #[pyo3(signature = (
        graph, seed=1, method="graph", none_weight=1.0, decide_every=0, refresh_s=2.0,
        max_catch_up_s=2.0, kernel_query=None, infer_companions=true, explain=false
    ))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        graph: &Graph,
        seed: u64,
        method: &str,
        none_weight: f64,
        decide_every: u32,
        refresh_s: f64,
        max_catch_up_s: f64,
        kernel_query: Option<&str>,
        infer_companions: bool,
        explain: bool,
    ) -> PyResult<Self> {
        let mut params = FitterParams::default()
            .with_seed(seed)
            .with_method(method_of(method)?)
            .with_none_weight(none_weight)
            .with_decide_every(decide_every)
            .with_refresh(refresh_s)
            .with_max_catch_up(max_catch_up_s)
            .with_explain(explain);
        if let Some(q) = kernel_query_of(kernel_query)? {
            params = params.with_kernel_query(q);
        }
        if !infer_companions {
            params = params.with_infer_companions(None);
        }
        let inner = RtFitter::new(Arc::clone(&graph.inner), params).map_err(err)?;
        Ok(Self {
            inner,
            graph: Arc::clone(&graph.inner),
            input: Vec::new(),
            order: Vec::new(),
        })
    }

    /// advance(dt, ids, positions, headings=None, pois=None) -> Step: advances the clock
    /// by `dt` seconds with the agents present now (ids: int64 array (N,), positions:
    /// float64 array (N, 2) in metres; headings optional (N, 2); pois: optional
    /// (ids (M,), positions (M, 2))). An agent missing from `ids` has left.
    #[pyo3(signature = (dt, ids, positions, headings=None, pois=None))]
    fn advance<'py>(
        &mut self,
        py: Python<'py>,
        dt: f64,
        ids: PyReadonlyArray1<'py, i64>,
        positions: PyReadonlyArray2<'py, f64>,
        headings: Option<PyReadonlyArray2<'py, f64>>,
        pois: Option<(PyReadonlyArray1<'py, i64>, PyReadonlyArray2<'py, f64>)>,
    ) -> PyResult<Step> {
        let ids = ids.as_array();
        let pos = positions.as_array();
        let n = ids.len();
        if pos.shape() != [n, 2] {
            return Err(CrowdfitError::new_err(format!(
                "positions must have shape ({n}, 2) for {n} ids, got {:?}",
                pos.shape()
            )));
        }
        let heads = headings.as_ref().map(|h| h.as_array());
        if let Some(h) = &heads
            && h.shape() != [n, 2]
        {
            return Err(CrowdfitError::new_err(format!(
                "headings must have shape ({n}, 2) for {n} ids, got {:?}",
                h.shape()
            )));
        }
        self.input.clear();
        for k in 0..n {
            let heading = heads.as_ref().map(|h| DVec2::new(h[[k, 0]], h[[k, 1]]));
            self.input.push(AgentInput {
                id: id_u64(ids[k])?,
                pos: DVec2::new(pos[[k, 0]], pos[[k, 1]]),
                heading,
            });
        }
        let mut poi_in = Vec::new();
        if let Some((pi, pp)) = &pois {
            let (pi, pp) = (pi.as_array(), pp.as_array());
            if pp.shape() != [pi.len(), 2] {
                return Err(CrowdfitError::new_err(format!(
                    "POI positions must have shape ({}, 2), got {:?}",
                    pi.len(),
                    pp.shape()
                )));
            }
            for k in 0..pi.len() {
                poi_in.push(PoiInput {
                    id: id_u64(pi[k])?,
                    pos: DVec2::new(pp[[k, 0]], pp[[k, 1]]),
                });
            }
        }
        // Tags come sorted by id: map them back to the input order.
        self.order.clear();
        self.order
            .extend(self.input.iter().enumerate().map(|(k, a)| (a.id, k)));
        self.order.sort_unstable();
        let (inner, input, order) = (&mut self.inner, &self.input, &self.order);
        let graph = &self.graph;
        let (actions, targets, kinds, events, frames) = py.detach(|| {
            let step = inner.advance(dt, input, &poi_in).map_err(err)?;
            let mut actions = vec![0u16; n];
            let mut targets = vec![0i64; n];
            let mut kinds = vec![0u8; n];
            for (&(_, tag), &(_, k)) in step.tags.iter().zip(order) {
                actions[k] = tag.action.0;
                (targets[k], kinds[k]) = target_pair(tag.target);
            }
            let events: Vec<_> = step
                .events
                .iter()
                .map(|e| {
                    let (t, kind) = target_pair(e.target);
                    (
                        e.agent as i64,
                        graph.action_name(e.action).to_owned(),
                        (kind != 0).then_some(t),
                        match e.kind {
                            EventKind::Started => "started",
                            EventKind::Ended => "ended",
                            EventKind::Answered => "answered",
                        },
                    )
                })
                .collect();
            Ok::<_, PyErr>((actions, targets, kinds, events, step.frames))
        })?;
        Ok(Step {
            action_ids: actions.into_pyarray(py).unbind(),
            targets: targets.into_pyarray(py).unbind(),
            target_kinds: kinds.into_pyarray(py).unbind(),
            events,
            frames,
        })
    }

    /// snapshot() -> bytes: the fitter's whole state (`Fitter::snapshot`, docs/runtime.md
    /// "Save and restore"); `Fitter.restore(graph, data)` continues exactly from it.
    fn snapshot<'py>(&self, py: Python<'py>) -> Bound<'py, PyBytes> {
        PyBytes::new(py, &self.inner.snapshot())
    }

    /// restore(graph, data) -> Fitter: a fitter restored from `snapshot()`'s bytes over
    /// the graph it was taken against (else CrowdfitError).
    #[staticmethod]
    fn restore(graph: &Graph, data: &[u8]) -> PyResult<Self> {
        let inner = RtFitter::restore(Arc::clone(&graph.inner), data).map_err(err)?;
        Ok(Self {
            inner,
            graph: Arc::clone(&graph.inner),
            input: Vec::new(),
            order: Vec::new(),
        })
    }

    /// speed_factors(ids) -> float64 array: each agent's factor on its preferred speed
    /// now (`Fitter::speed_factor`: its action's walking, 0 for an instance that
    /// stands; 1 for an agent not present), for a host that scales every agent's speed
    /// each frame.
    fn speed_factors<'py>(
        &self,
        py: Python<'py>,
        ids: PyReadonlyArray1<'py, i64>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let ids = ids.as_array();
        let mut out = Vec::with_capacity(ids.len());
        for &id in ids {
            out.push(self.inner.speed_factor(id_u64(id)?).unwrap_or(1.0));
        }
        Ok(out.into_pyarray(py))
    }

    /// explain_json(agent) -> str | None: the agent's last decision explained, as JSON
    /// (`crowdfit fit --explain`'s lines); None unless the fitter was made with
    /// `explain=True` and the agent has decided.
    fn explain_json(&self, agent: i64) -> PyResult<Option<String>> {
        let Some(e) = self.inner.explain(id_u64(agent)?) else {
            return Ok(None);
        };
        let names = std::collections::HashMap::new();
        crowdfit_pipeline::fit::explanation_json(&self.graph, e, &names)
            .map(Some)
            .map_err(err)
    }

    /// set_weight(action, weight, agent=None): scales an action's (a name or an id) score
    /// for every agent, or for one agent when given.
    #[pyo3(signature = (action, weight, agent=None))]
    fn set_weight(
        &mut self,
        action: &Bound<'_, PyAny>,
        weight: f64,
        agent: Option<i64>,
    ) -> PyResult<()> {
        let action = action_of(&self.graph, action)?;
        match agent {
            None => self.inner.set_action_weight(action, weight),
            Some(a) => self.inner.set_agent_weight(id_u64(a)?, action, weight),
        }
        .map_err(err)
    }

    /// set_detail(ids, level, every_s=1.0): the host's level of detail for these agents
    /// ("full", "reduced" with `every_s` seconds between looks, or "off"); agents not
    /// seen yet get it at their first step.
    #[pyo3(signature = (ids, level, every_s=1.0))]
    fn set_detail(
        &mut self,
        ids: PyReadonlyArray1<'_, i64>,
        level: &str,
        every_s: f64,
    ) -> PyResult<()> {
        let detail = match level {
            "full" => Detail::Full,
            "reduced" => Detail::Reduced(every_s),
            "off" => Detail::Off,
            l => {
                return Err(CrowdfitError::new_err(format!(
                    "unknown level of detail {l:?} (full, reduced, off)"
                )));
            }
        };
        for &id in ids.as_slice()? {
            self.inner.set_detail(id_u64(id)?, detail).map_err(err)?;
        }
        Ok(())
    }

    /// set_group(ids, group): puts these agents in one group (a number of the host's
    /// choosing; None: in none). Members of a group are each other's companions; agents in
    /// no group get companions inferred from how they walk.
    #[pyo3(signature = (ids, group))]
    fn set_group(&mut self, ids: PyReadonlyArray1<'_, i64>, group: Option<i64>) -> PyResult<()> {
        let group = group.map(id_u64).transpose()?;
        for &id in ids.as_slice()? {
            self.inner.set_group(id_u64(id)?, group);
        }
        Ok(())
    }

    /// The host time of the last call, in seconds (None before the first).
    #[getter]
    fn time(&self) -> Option<f64> {
        self.inner.time()
    }
}

/// The generators' bounds, as the CLI's `simulate` checks them
/// (`crowdfit_pipeline::simulate::MAX_SECONDS`).
fn check_seconds(seconds: f64) -> PyResult<f64> {
    use crowdfit_pipeline::simulate::MAX_SECONDS;
    if seconds > 0.0 && seconds <= MAX_SECONDS {
        Ok(seconds)
    } else {
        Err(CrowdfitError::new_err(format!(
            "seconds must be in (0, {MAX_SECONDS}] (a day), got {seconds}"
        )))
    }
}

/// A built-in generator's scene, `seconds` long, as annotated CSV text with its targets.
fn generated_text(
    py: Python<'_>,
    seconds: f64,
    generate: impl FnOnce(f64) -> (Scene, Vec<Vec<Option<String>>>) + Send,
) -> PyResult<String> {
    let seconds = check_seconds(seconds)?;
    py.detach(|| {
        let (scene, targets) = generate(seconds);
        text_of(&scene, Some(&targets))
    })
}

/// storefront_text(seconds=60.0, seed=1) -> str: crowdfit's built-in store-front scene
/// (the demo's training scene, tagged by its behaviour model) as annotated CSV text.
#[pyfunction]
#[pyo3(signature = (seconds=60.0, seed=1))]
fn storefront_text(py: Python<'_>, seconds: f64, seed: u64) -> PyResult<String> {
    use crowdfit_pipeline::sim::storefront::{StorefrontParams, generate};
    generated_text(py, seconds, |seconds| {
        let p = StorefrontParams {
            seconds,
            ..StorefrontParams::default()
        };
        let g = generate(&p, seed);
        (g.scene, g.targets)
    })
}

/// plaza_text(seconds=60.0, seed=1) -> str: the plaza scene (a 30 m x 5 m square with
/// stalls, tagged by the plaza's own conventions, `docs/annotators.md`) as annotated CSV.
#[pyfunction]
#[pyo3(signature = (seconds=60.0, seed=1))]
fn plaza_text(py: Python<'_>, seconds: f64, seed: u64) -> PyResult<String> {
    use crowdfit_pipeline::sim::plaza::{PlazaParams, generate};
    generated_text(py, seconds, |seconds| {
        let p = PlazaParams {
            seconds,
            ..PlazaParams::default()
        };
        let g = generate(&p, seed);
        (g.scene, g.targets)
    })
}

/// time_rust_advance(graph, dt, ids, positions, seed=1) -> float: seconds the Rust
/// `Fitter::advance` takes over the frames of `positions` (shape (F, N, 2), agents `ids`
/// (N,)), the loop entirely in Rust: what `python/bench.py` compares the Python loop with.
#[pyfunction]
#[pyo3(signature = (graph, dt, ids, positions, seed=1))]
fn time_rust_advance<'py>(
    py: Python<'py>,
    graph: &Graph,
    dt: f64,
    ids: PyReadonlyArray1<'py, i64>,
    positions: numpy::PyReadonlyArray3<'py, f64>,
    seed: u64,
) -> PyResult<f64> {
    let ids = ids.as_array();
    let pos = positions.as_array();
    let (frames, n) = (pos.shape()[0], pos.shape()[1]);
    if n != ids.len() || pos.shape()[2] != 2 {
        return Err(CrowdfitError::new_err(format!(
            "positions must have shape (F, {}, 2), got {:?}",
            ids.len(),
            pos.shape()
        )));
    }
    let mut crowd = Vec::with_capacity(frames);
    for f in 0..frames {
        let mut frame = Vec::with_capacity(n);
        for k in 0..n {
            frame.push(AgentInput {
                id: id_u64(ids[k])?,
                pos: DVec2::new(pos[[f, k, 0]], pos[[f, k, 1]]),
                heading: None,
            });
        }
        crowd.push(frame);
    }
    let mut fitter = RtFitter::new(
        Arc::clone(&graph.inner),
        FitterParams::default().with_seed(seed),
    )
    .map_err(err)?;
    py.detach(|| {
        let start = std::time::Instant::now();
        for frame in &crowd {
            std::hint::black_box(fitter.advance(dt, frame, &[]).map_err(err)?.tags.len());
        }
        Ok(start.elapsed().as_secs_f64())
    })
}

/// file_bytes(path) -> bytes: a file's bytes (for Graph.from_bytes round trips).
#[pyfunction]
fn file_bytes<'py>(py: Python<'py>, path: PathBuf) -> PyResult<Bound<'py, PyBytes>> {
    exists(&path)?;
    let b = std::fs::read(&path).map_err(err)?;
    Ok(PyBytes::new(py, &b))
}

#[pymodule]
fn _crowdfit(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("CrowdfitError", m.py().get_type::<CrowdfitError>())?;
    m.add_function(wrap_pyfunction!(read_text, m)?)?;
    m.add_function(wrap_pyfunction!(write_text, m)?)?;
    m.add_function(wrap_pyfunction!(preprocess, m)?)?;
    m.add_function(wrap_pyfunction!(fit_text, m)?)?;
    m.add_function(wrap_pyfunction!(evaluate_json, m)?)?;
    m.add_function(wrap_pyfunction!(file_bytes, m)?)?;
    m.add_function(wrap_pyfunction!(storefront_text, m)?)?;
    m.add_function(wrap_pyfunction!(plaza_text, m)?)?;
    m.add_function(wrap_pyfunction!(time_rust_advance, m)?)?;
    m.add_class::<Graph>()?;
    m.add_class::<Fitter>()?;
    m.add_class::<Step>()?;
    Ok(())
}
