//! A C ABI over `crowdfit_runtime`, for engines that cannot call Rust: Unity (P/Invoke),
//! Unreal (a C++ module linking the static library) and Godot (GDExtension).
//!
//! Conventions (`docs/runtime.md`, "From C, Unity, Unreal and Godot"):
//! - Handles are opaque: `CfGraph` from `cf_graph_load` or `cf_graph_from_bytes`,
//!   `CfFitter` from `cf_fitter_new`; each is freed by its `_free` function (null is a
//!   no-op). A fitter keeps its own share of the graph, so the graph handle may be freed
//!   first.
//! - Every fallible call returns a `CfStatus`; on anything but `CfStatus::Ok` the
//!   message is `cf_last_error` (per thread, until the thread's next failing call).
//! - No panic crosses the boundary: one is caught and returned as `CfStatus::Panic`.
//! - Arrays the caller passes are (pointer, count); a null pointer is allowed with count
//!   0. Arrays the library returns (tags, events) stay valid until the next call on the
//!   same fitter or its free.
//! - A fitter is not thread-safe: call it from one thread at a time. Different fitters
//!   (over one graph or several) may run on different threads.
//!
//! The header `include/crowdfit.h` is generated from this file by cbindgen; a test checks
//! it is current (`CROWDFIT_BLESS=1 cargo test -p crowdfit_ffi` rewrites it).

use std::cell::RefCell;
use std::ffi::{CStr, CString, c_char};
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::sync::Arc;

use crowdfit_runtime::{
    ActionId, AgentInput, Detail, Error, EventKind, Fitter, FitterParams, Graph, KernelQuery,
    Method, PoiInput, Step, Tag, TargetId, Vec2,
};

/// The version of this ABI: it changes whenever a signature or a struct layout does.
/// 2: `CfParams::refresh_s`, and levels of detail (`cf_fitter_set_detail`).
/// 3: every game setting in `CfParams` (method, kernel query, catch-up, companions);
/// action ids are `uint16_t` everywhere and the weight setters take them; walking is
/// asked one way, `cf_graph_walking` (`CfWalking`, which replaces `CfLocomotion`).
///
/// The conventions Rust, C and Python share (docs/runtime.md, "One face"):
///
/// | idea | Rust (`crowdfit_runtime`) | C (`crowdfit.h`) | Python (`crowdfit`) |
/// |---|---|---|---|
/// | the settings | `FitterParams` fields and `with_*` | `CfParams` fields, from `cf_params_default()` | `Fitter(graph, ...)` keywords |
/// | their names | `seed`, `method`, `none_weight`, `decide_every`, `refresh_s`, `max_catch_up_s`, `kernel_query`, `infer_companions` | the same | the same |
/// | method, kernel query | `Method`, `Option<KernelQuery>` | `CF_METHOD_*`, `CF_KERNEL_QUERY_*` (0: the default) | `"graph"`, `"random"`, `"random-vm"`, `"prior"`; `None`, `"exact"`, `"table"` |
/// | explanations | `explain`, `Fitter::explain` | none (`crowdfit fit --explain`) | `explain=True`, `Fitter.explain` |
/// | an action | `ActionId` (`u16`), `none` = 0 | `uint16_t`, `none` = 0 | an int id, or the name (a `str`) |
/// | an action by name | `Graph::action_id(name)` | `cf_graph_action_id` | `graph.actions.index(name)`, or the name itself |
/// | an unknown action | `Error::UnknownAction` | `CF_STATUS_UNKNOWN_ACTION` | `CrowdfitError` |
/// | an agent, a POI | `u64` | `uint64_t` | `int64` ≥ 0 |
/// | a target | `Option<TargetId>`: `Agent(id)`, `Poi(id)` | `target_kind` `CF_TARGET_AGENT` 1, `CF_TARGET_POI` 2, and `target` | `target_kinds` 1, 2 and `targets`; an event's target an int |
/// | no target | `None` | `target_kind` `CF_TARGET_NONE` 0, `target` 0 | `target_kinds` 0, `targets` 0; an event's target `None` |
/// | walking of an action | `Graph::walking(action)`: `Walking` | `cf_graph_walking`: `CfWalking` | `graph.walking(action)`: a dict |
/// | speed factor (one meaning: the factor on an agent's preferred speed now) | `Fitter::speed_factor(agent)` | `cf_fitter_speed_factor` | `fitter.speed_factors(ids)` |
/// | an error | `Result<_, Error>` | `CfStatus`, then `cf_last_error()` | `CrowdfitError` (a `ValueError`); `TypeError` for a wrong type |
pub const CF_ABI_VERSION: u32 = 3;

/// `CfParams::method`: the action graph (the method).
pub const CF_METHOD_GRAPH: u32 = 0;
/// `CfParams::method`: baseline, random actions with the training's frequencies.
pub const CF_METHOD_RANDOM: u32 = 1;
/// `CfParams::method`: baseline, random actions among those passing their validity test.
pub const CF_METHOD_RANDOM_VM: u32 = 2;
/// `CfParams::method`: baseline, the training's own start rates and durations, blind to
/// the stimuli.
pub const CF_METHOD_PRIOR: u32 = 3;

/// `CfParams::kernel_query`: the default (the evidence table on events, the exact query
/// on a clock).
pub const CF_KERNEL_QUERY_DEFAULT: u32 = 0;
/// `CfParams::kernel_query`: the fast query on each agent's own configuration.
pub const CF_KERNEL_QUERY_EXACT: u32 = 1;
/// `CfParams::kernel_query`: the graph's evidence table, shared by its fitters.
pub const CF_KERNEL_QUERY_TABLE: u32 = 2;

/// Levels of detail (`cf_fitter_set_detail`; `docs/runtime.md`, "Levels of detail"):
/// stimuli looked at every graph frame.
pub const CF_DETAIL_FULL: u32 = 0;
/// Stimuli looked at every `every_s` seconds; the history is still recorded, the agent
/// is seen by others, and its scheduled starts and ends happen at their frames.
pub const CF_DETAIL_REDUCED: u32 = 1;
/// Stimuli not looked at and the agent seen by nobody: its actions go on blind at their
/// learned lengths and start rates, naming no target, until it comes back.
pub const CF_DETAIL_OFF: u32 = 2;

/// What a call returns.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CfStatus {
    /// Success.
    Ok = 0,
    /// A required pointer was null.
    NullArgument = 1,
    /// A file could not be read.
    Io = 2,
    /// The bytes are not a usable graph (wrong kind, version, checksum, or inconsistent).
    BadGraph = 3,
    /// A step's input was refused (a frame or time going backwards, a NaN or infinite
    /// position, an id twice); the fitter is as it was before the call.
    BadInput = 4,
    /// An action name the graph does not have.
    UnknownAction = 5,
    /// A parameter out of range (a negative or NaN weight, say).
    BadParameter = 6,
    /// A string was not UTF-8.
    BadString = 7,
    /// No agent with that id is present.
    UnknownAgent = 8,
    /// An internal error was caught before it crossed the boundary; please report it.
    Panic = 9,
    /// The bytes are not a fitter snapshot that can be restored over this graph (another
    /// graph's, truncated, changed, or no snapshot at all).
    BadSnapshot = 10,
}

/// A loaded action graph.
#[derive(Debug)]
pub struct CfGraph {
    graph: Arc<Graph>,
    /// Action names as C strings, by action id.
    names: Vec<CString>,
}

/// A fitter over a graph, with the last call's tags and events.
///
/// Not thread-safe: call each fitter from one thread at a time (a host that steps it from
/// a worker pool must lock it). Different fitters may run on different threads at once,
/// and one graph may be shared by fitters on any threads.
#[derive(Debug)]
pub struct CfFitter {
    fitter: Fitter,
    tags: Vec<CfTag>,
    events: Vec<CfEvent>,
    agents: Vec<AgentInput>,
    pois: Vec<PoiInput>,
    frames: u32,
}

/// What an action is directed at: nothing, an agent or a POI.
pub const CF_TARGET_NONE: u32 = 0;
/// `CfTag::target_kind`: the target is an agent id.
pub const CF_TARGET_AGENT: u32 = 1;
/// `CfTag::target_kind`: the target is a POI id.
pub const CF_TARGET_POI: u32 = 2;

/// `CfEvent::kind`: the action started.
pub const CF_EVENT_STARTED: u32 = 1;
/// `CfEvent::kind`: the action ended.
pub const CF_EVENT_ENDED: u32 = 2;
/// `CfEvent::kind`: the action just started is directed at an agent whose action is
/// directed back: the one talked to answers, both ends of a conversation linked.
pub const CF_EVENT_ANSWERED: u32 = 3;

/// One agent's input for a call: position in metres (the graph's x, y plane), heading
/// optional (`has_heading` 0: derived from motion).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CfAgent {
    /// The host's id of the agent, stable across calls.
    pub id: u64,
    /// Position, metres.
    pub x: f64,
    /// Position, metres.
    pub y: f64,
    /// Heading (any length but 0), used when `has_heading` is 1.
    pub heading_x: f64,
    /// Heading.
    pub heading_y: f64,
    /// 1: the heading is given; 0: derive it from motion.
    pub has_heading: u32,
}

/// A point of interest for a call.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CfPoi {
    /// The host's id of the POI.
    pub id: u64,
    /// Position, metres.
    pub x: f64,
    /// Position, metres.
    pub y: f64,
}

/// An agent's current action.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct CfTag {
    /// The agent.
    pub agent: u64,
    /// The action id (0: none); its name is `cf_graph_action_name`.
    pub action: u16,
    /// `CF_TARGET_NONE`, `CF_TARGET_AGENT` or `CF_TARGET_POI`.
    pub target_kind: u32,
    /// The target's id (0 when there is none).
    pub target: u64,
}

/// An action that started or ended.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct CfEvent {
    /// The graph frame it happened at.
    pub frame: i64,
    /// The agent.
    pub agent: u64,
    /// `CF_EVENT_STARTED`, `CF_EVENT_ENDED` or `CF_EVENT_ANSWERED`.
    pub kind: u32,
    /// The action id (never 0).
    pub action: u16,
    /// `CF_TARGET_NONE`, `CF_TARGET_AGENT` or `CF_TARGET_POI`.
    pub target_kind: u32,
    /// The target's id (0 when there is none).
    pub target: u64,
}

/// What an action does to walking (`Graph::walking`): what the training tracks measured,
/// and the gait a host whose idle walkers never stand walks it with. "Speed factor" means
/// one thing, the factor on an agent's preferred speed: `walk_factor` for an instance
/// that walks, `cf_fitter_speed_factor` for one agent now.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CfWalking {
    /// Training frames it was measured on (0: not measured).
    pub frames: u64,
    /// Measured: mean speed while doing it (standing frames included), m/s.
    pub mean_speed_mps: f64,
    /// Measured: that mean speed over the mean speed doing nothing (below 1: slower).
    pub speed_ratio: f64,
    /// Measured: share of its frames standing (under 0.2 m/s). Idle people stand too:
    /// this is not the chance to stop an agent with (`stop_chance` is).
    pub stop_share: f64,
    /// Measured: mean cosine between heading and the direction to its target (1 faces
    /// it); valid when `has_facing` is 1.
    pub facing: f64,
    /// 1 when `facing` is measured (a directed action).
    pub has_facing: u32,
    /// The chance an instance stands its agent for the instance's length.
    pub stop_chance: f64,
    /// The factor on the preferred speed of an instance that walks.
    pub walk_factor: f64,
}

/// A fitter's parameters; start from `cf_params_default`.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CfParams {
    /// Seed of every agent's generator.
    pub seed: u64,
    /// W_none: scales the score of `none` (higher: fewer actions).
    pub none_weight: f64,
    /// Decide every this many graph frames (0: the graph's horizon), where decisions run
    /// on a clock (graphs built `--timing clocked` or `paper`, the random baselines).
    pub decide_every: u32,
    /// Decisions on events (the default timing): at most this many seconds between two
    /// evaluations of an agent's evidence (default 2).
    pub refresh_s: f64,
    /// How actions are chosen: `CF_METHOD_GRAPH` (the default) or a baseline.
    pub method: u32,
    /// How the kernel evidence is computed: `CF_KERNEL_QUERY_DEFAULT`, `_EXACT` or `_TABLE`.
    pub kernel_query: u32,
    /// At most this many seconds of graph frames are run by one call after a long gap
    /// (default 2).
    pub max_catch_up_s: f64,
    /// 1 (the default): companions are inferred from motion for agents the host put in
    /// no group (`cf_fitter_set_group`), with the default detector; 0: never.
    pub infer_companions: u32,
}

thread_local! {
    static LAST_ERROR: RefCell<CString> = RefCell::new(CString::default());
}

fn set_error(message: &str) {
    let c = CString::new(message.replace('\0', " ")).unwrap_or_default();
    LAST_ERROR.with(|e| *e.borrow_mut() = c);
}

/// An error's message with its causes (an I/O error's OS reason: "g.bin: No such file or
/// directory (os error 2)"), as `cf_last_error` gives it.
fn message_of(e: &(dyn std::error::Error + 'static)) -> String {
    let mut m = e.to_string();
    let mut cause = e.source();
    while let Some(c) = cause {
        let text = c.to_string();
        if !m.contains(&text) {
            m.push_str(": ");
            m.push_str(&text);
        }
        cause = c.source();
    }
    m
}

fn fail(status: CfStatus, message: &str) -> CfStatus {
    set_error(message);
    status
}

/// The status and message of a call naming an agent that is not present.
fn unknown_agent(agent: u64) -> CfStatus {
    fail(
        CfStatus::UnknownAgent,
        &format!("no agent with id {agent} is present"),
    )
}

fn status_of(e: &Error) -> CfStatus {
    match e {
        Error::UnknownAction(..) => CfStatus::UnknownAction,
        Error::Params(_) => CfStatus::BadParameter,
        Error::Input(_) => CfStatus::BadInput,
        Error::Artifact(crowdfit_artifact::Error::Io { .. }) => CfStatus::Io,
        Error::Snapshot(_) => CfStatus::BadSnapshot,
        _ => CfStatus::BadGraph,
    }
}

/// Runs `f`, turning an error into its status and message and a panic into
/// `CfStatus::Panic`.
fn guard(f: impl FnOnce() -> Result<(), CfStatus>) -> CfStatus {
    match catch_unwind(AssertUnwindSafe(f)) {
        Ok(Ok(())) => CfStatus::Ok,
        Ok(Err(s)) => s,
        Err(p) => {
            let what = p
                .downcast_ref::<&str>()
                .map(|s| (*s).to_owned())
                .or_else(|| p.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "unknown".to_owned());
            fail(
                CfStatus::Panic,
                &format!("internal error (please report it): {what}"),
            )
        }
    }
}

fn check(r: Result<(), Error>) -> Result<(), CfStatus> {
    r.map_err(|e| fail(status_of(&e), &message_of(&e)))
}

/// `ptr` as a shared reference, or `CfStatus::NullArgument` naming `what`.
///
/// # Safety
/// `ptr` is null or points to a live `T` not mutated during the borrow.
unsafe fn get<'a, T>(ptr: *const T, what: &str) -> Result<&'a T, CfStatus> {
    // SAFETY: the caller guarantees `ptr` is null or valid for the borrow.
    unsafe { ptr.as_ref() }.ok_or_else(|| fail(CfStatus::NullArgument, &format!("{what} is null")))
}

/// `ptr` as an exclusive reference, or `CfStatus::NullArgument`.
///
/// # Safety
/// `ptr` is null or points to a live `T` used by no one else during the borrow.
unsafe fn get_mut<'a, T>(ptr: *mut T, what: &str) -> Result<&'a mut T, CfStatus> {
    // SAFETY: the caller guarantees `ptr` is null or valid and unaliased for the borrow.
    unsafe { ptr.as_mut() }.ok_or_else(|| fail(CfStatus::NullArgument, &format!("{what} is null")))
}

/// `n` elements at `ptr` (null allowed when `n` is 0).
///
/// # Safety
/// When `n` > 0, `ptr` points to `n` live, initialised, aligned elements.
unsafe fn slice<'a, T>(ptr: *const T, n: usize, what: &str) -> Result<&'a [T], CfStatus> {
    if n == 0 {
        return Ok(&[]);
    }
    if ptr.is_null() {
        return Err(fail(
            CfStatus::NullArgument,
            &format!("{what} is null with a count of {n}"),
        ));
    }
    // SAFETY: non-null, and the caller guarantees `n` valid elements.
    Ok(unsafe { std::slice::from_raw_parts(ptr, n) })
}

/// A C string as UTF-8.
///
/// # Safety
/// `s` is null or a NUL-terminated string live during the borrow.
unsafe fn text<'a>(s: *const c_char, what: &str) -> Result<&'a str, CfStatus> {
    if s.is_null() {
        return Err(fail(CfStatus::NullArgument, &format!("{what} is null")));
    }
    // SAFETY: non-null and NUL-terminated by the caller's guarantee.
    let c = unsafe { CStr::from_ptr(s) };
    c.to_str()
        .map_err(|_| fail(CfStatus::BadString, &format!("{what} is not UTF-8")))
}

/// Writes `value` to `out`.
///
/// # Safety
/// `out` is null or valid for a write of `T`.
/// `Err` for a null `out`, checked before anything is built for it (a handle built for a
/// null `out` could only leak).
fn need<T>(out: *mut T, what: &str) -> Result<(), CfStatus> {
    if out.is_null() {
        return Err(fail(CfStatus::NullArgument, &format!("{what} is null")));
    }
    Ok(())
}

unsafe fn put<T>(out: *mut T, value: T, what: &str) -> Result<(), CfStatus> {
    if out.is_null() {
        return Err(fail(CfStatus::NullArgument, &format!("{what} is null")));
    }
    // SAFETY: non-null and valid for a write by the caller's guarantee.
    unsafe { out.write(value) };
    Ok(())
}

fn target_parts(t: Option<TargetId>) -> (u32, u64) {
    match t {
        None => (CF_TARGET_NONE, 0),
        Some(TargetId::Agent(a)) => (CF_TARGET_AGENT, a),
        Some(TargetId::Poi(p)) => (CF_TARGET_POI, p),
    }
}

fn c_tag(agent: u64, t: &Tag) -> CfTag {
    let (target_kind, target) = target_parts(t.target);
    CfTag {
        agent,
        action: t.action.0,
        target_kind,
        target,
    }
}

fn graph_handle(graph: Graph) -> *mut CfGraph {
    let names = graph
        .actions()
        .names()
        .iter()
        .map(|n| CString::new(n.replace('\0', " ")).unwrap_or_default())
        .collect();
    Box::into_raw(Box::new(CfGraph {
        graph: Arc::new(graph),
        names,
    }))
}

/// The ABI version this library implements (`CF_ABI_VERSION`).
#[unsafe(no_mangle)]
pub extern "C" fn cf_abi_version() -> u32 {
    CF_ABI_VERSION
}

/// The message of the calling thread's last failed call (empty if none). The pointer is
/// valid until the thread's next failing call; copy the text to keep it.
#[unsafe(no_mangle)]
pub extern "C" fn cf_last_error() -> *const c_char {
    LAST_ERROR.with(|e| e.borrow().as_ptr())
}

/// Loads a graph artifact (`crowdfit preprocess` writes `DIR/graph.bin`) into `*out`.
///
/// # Safety
/// `path` is a NUL-terminated UTF-8 path; `out` is valid for a write.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn cf_graph_load(path: *const c_char, out: *mut *mut CfGraph) -> CfStatus {
    guard(|| {
        need(out, "out")?;
        // SAFETY: forwarded from this function's contract.
        let path = unsafe { text(path, "path") }?;
        let g = Graph::load(std::path::Path::new(path))
            .map_err(|e| fail(status_of(&e), &message_of(&e)))?;
        // SAFETY: forwarded from this function's contract.
        unsafe { put(out, graph_handle(g), "out") }
    })
}

/// Decodes a graph artifact held in memory (a packed asset) into `*out`.
///
/// # Safety
/// `bytes` points to `len` readable bytes (null allowed with `len` 0); `out` is valid for
/// a write.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn cf_graph_from_bytes(
    bytes: *const u8,
    len: usize,
    out: *mut *mut CfGraph,
) -> CfStatus {
    guard(|| {
        need(out, "out")?;
        // SAFETY: forwarded from this function's contract.
        let b = unsafe { slice(bytes, len, "bytes") }?;
        let g = Graph::from_bytes(b).map_err(|e| fail(status_of(&e), &message_of(&e)))?;
        // SAFETY: forwarded from this function's contract.
        unsafe { put(out, graph_handle(g), "out") }
    })
}

/// Frees a graph (null: nothing). Fitters made from it keep working.
///
/// # Safety
/// `graph` is null or a handle from `cf_graph_load`/`cf_graph_from_bytes` not yet freed.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn cf_graph_free(graph: *mut CfGraph) {
    if !graph.is_null() {
        // SAFETY: a live handle made by Box::into_raw, freed once by the caller's contract.
        drop(unsafe { Box::from_raw(graph) });
    }
}

/// Frames per second of the graph's clock (0 for a null handle).
///
/// # Safety
/// `graph` is null or a live handle.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn cf_graph_fps(graph: *const CfGraph) -> f64 {
    // SAFETY: forwarded from this function's contract.
    unsafe { graph.as_ref() }.map_or(0.0, |g| g.graph.fps())
}

/// Number of actions, `none` (id 0) included (0 for a null handle).
///
/// # Safety
/// `graph` is null or a live handle.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn cf_graph_action_count(graph: *const CfGraph) -> u32 {
    // SAFETY: forwarded from this function's contract.
    unsafe { graph.as_ref() }.map_or(0, |g| g.names.len() as u32)
}

/// The name of action `action` as a NUL-terminated string owned by the graph (valid
/// until it is freed); null for an unknown id or a null handle.
///
/// # Safety
/// `graph` is null or a live handle.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn cf_graph_action_name(graph: *const CfGraph, action: u16) -> *const c_char {
    // SAFETY: forwarded from this function's contract.
    let Some(g) = (unsafe { graph.as_ref() }) else {
        return std::ptr::null();
    };
    g.names
        .get(usize::from(action))
        .map_or(std::ptr::null(), |n| n.as_ptr())
}

/// The id of the action named `name` into `*out`.
///
/// # Safety
/// `graph` is a live handle, `name` a NUL-terminated string, `out` valid for a write.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn cf_graph_action_id(
    graph: *const CfGraph,
    name: *const c_char,
    out: *mut u16,
) -> CfStatus {
    guard(|| {
        // SAFETY: forwarded from this function's contract.
        let g = unsafe { get(graph, "graph") }?;
        // SAFETY: forwarded from this function's contract.
        let name = unsafe { text(name, "name") }?;
        let id = g
            .graph
            .action_id(name)
            .map_err(|e| fail(status_of(&e), &message_of(&e)))?;
        // SAFETY: forwarded from this function's contract.
        unsafe { put(out, id.0, "out") }
    })
}

/// The default parameters (seed 1, W_none 1, deciding every horizon on a clock, a
/// refresh every 2 s on events, the action graph, the default kernel query, 2 s of
/// catch-up, companions inferred).
#[unsafe(no_mangle)]
pub extern "C" fn cf_params_default() -> CfParams {
    let d = FitterParams::default();
    CfParams {
        seed: d.seed,
        none_weight: d.none_weight,
        decide_every: d.decide_every,
        refresh_s: d.refresh_s,
        method: CF_METHOD_GRAPH,
        kernel_query: CF_KERNEL_QUERY_DEFAULT,
        max_catch_up_s: d.max_catch_up_s,
        infer_companions: u32::from(d.infer_companions.is_some()),
    }
}

/// The runtime's parameters of `p`, or `CfStatus::BadParameter` for a method or kernel
/// query that is not one of the constants.
fn fitter_params(p: &CfParams) -> Result<FitterParams, CfStatus> {
    let bad = |what: &str, v: u32| {
        fail(
            CfStatus::BadParameter,
            &format!("invalid parameter: unknown {what} {v}"),
        )
    };
    let method = match p.method {
        CF_METHOD_GRAPH => Method::Graph,
        CF_METHOD_RANDOM => Method::Random,
        CF_METHOD_RANDOM_VM => Method::RandomValidity,
        CF_METHOD_PRIOR => Method::Prior,
        v => return Err(bad("method", v)),
    };
    let mut params = FitterParams::default()
        .with_seed(p.seed)
        .with_none_weight(p.none_weight)
        .with_decide_every(p.decide_every)
        .with_refresh(p.refresh_s)
        .with_method(method)
        .with_max_catch_up(p.max_catch_up_s);
    params = match p.kernel_query {
        CF_KERNEL_QUERY_DEFAULT => params,
        CF_KERNEL_QUERY_EXACT => params.with_kernel_query(KernelQuery::Exact),
        CF_KERNEL_QUERY_TABLE => params.with_kernel_query(KernelQuery::Table),
        v => return Err(bad("kernel query", v)),
    };
    if p.infer_companions == 0 {
        params = params.with_infer_companions(None);
    }
    Ok(params)
}

/// A fitter over `graph` with `params` (null: the defaults) into `*out`.
///
/// # Safety
/// `graph` is a live handle; `params` is null or readable; `out` is valid for a write.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn cf_fitter_new(
    graph: *const CfGraph,
    params: *const CfParams,
    out: *mut *mut CfFitter,
) -> CfStatus {
    guard(|| {
        need(out, "out")?;
        // SAFETY: forwarded from this function's contract.
        let g = unsafe { get(graph, "graph") }?;
        // SAFETY: forwarded from this function's contract.
        let p = unsafe { params.as_ref() }
            .copied()
            .unwrap_or_else(|| cf_params_default());
        let params = fitter_params(&p)?;
        let fitter = Fitter::new(g.graph.clone(), params)
            .map_err(|e| fail(status_of(&e), &message_of(&e)))?;
        // SAFETY: forwarded from this function's contract.
        unsafe { put(out, fitter_handle(fitter), "out") }
    })
}

/// Frees a fitter (null: nothing).
///
/// # Safety
/// `fitter` is null or a handle from `cf_fitter_new` not yet freed.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn cf_fitter_free(fitter: *mut CfFitter) {
    if !fitter.is_null() {
        // SAFETY: a live handle made by Box::into_raw, freed once by the caller's contract.
        drop(unsafe { Box::from_raw(fitter) });
    }
}

fn fitter_handle(fitter: Fitter) -> *mut CfFitter {
    // A restored fitter's tags are readable before its first call.
    let tags = fitter.tags().iter().map(|(id, t)| c_tag(*id, t)).collect();
    Box::into_raw(Box::new(CfFitter {
        fitter,
        tags,
        events: Vec::new(),
        agents: Vec::new(),
        pois: Vec::new(),
        frames: 0,
    }))
}

/// The fitter's whole state (`Fitter::snapshot`, docs/runtime.md "Save and restore") into
/// a new buffer: `*out` and `*len` receive it; free it with `cf_bytes_free`.
///
/// # Safety
/// `fitter` is a live handle; `out` and `len` are valid for a write.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn cf_fitter_snapshot(
    fitter: *const CfFitter,
    out: *mut *mut u8,
    len: *mut usize,
) -> CfStatus {
    guard(|| {
        need(out, "out")?;
        need(len, "len")?;
        // SAFETY: forwarded from this function's contract.
        let f = unsafe { get(fitter, "fitter") }?;
        let bytes = f.fitter.snapshot().into_boxed_slice();
        let n = bytes.len();
        let p = Box::into_raw(bytes).cast::<u8>();
        // SAFETY: forwarded from this function's contract.
        unsafe { put(len, n, "len") }?;
        // SAFETY: forwarded from this function's contract.
        unsafe { put(out, p, "out") }
    })
}

/// Frees a buffer of `cf_fitter_snapshot` (null: nothing).
///
/// # Safety
/// `bytes` and `len` are exactly what `cf_fitter_snapshot` returned, not yet freed.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn cf_bytes_free(bytes: *mut u8, len: usize) {
    if !bytes.is_null() {
        // SAFETY: a boxed slice of `len` bytes made by `cf_fitter_snapshot`, freed once.
        drop(unsafe { Box::from_raw(std::ptr::slice_from_raw_parts_mut(bytes, len)) });
    }
}

/// A fitter restored from `cf_fitter_snapshot`'s bytes over `graph` (the graph the
/// snapshot was taken against: else `CF_STATUS_BAD_SNAPSHOT`) into `*out`.
///
/// # Safety
/// `graph` is a live handle; `bytes` points to `len` readable bytes; `out` is valid for a
/// write.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn cf_fitter_restore(
    graph: *const CfGraph,
    bytes: *const u8,
    len: usize,
    out: *mut *mut CfFitter,
) -> CfStatus {
    guard(|| {
        need(out, "out")?;
        // SAFETY: forwarded from this function's contract.
        let g = unsafe { get(graph, "graph") }?;
        // SAFETY: forwarded from this function's contract.
        let b = unsafe { slice(bytes, len, "bytes") }?;
        let fitter = Fitter::restore(g.graph.clone(), b).map_err(|e| {
            let status = match e {
                Error::Artifact(_) => CfStatus::BadSnapshot,
                _ => status_of(&e),
            };
            fail(status, &message_of(&e))
        })?;
        // SAFETY: forwarded from this function's contract.
        unsafe { put(out, fitter_handle(fitter), "out") }
    })
}

enum Clock {
    Frame(i64),
    At(f64),
    Advance(f64),
}

/// The common body of the three step calls.
///
/// # Safety
/// As the step calls.
unsafe fn run_step(
    fitter: *mut CfFitter,
    clock: Clock,
    agents: *const CfAgent,
    n_agents: usize,
    pois: *const CfPoi,
    n_pois: usize,
) -> CfStatus {
    guard(|| {
        // SAFETY: forwarded from the step call's contract.
        let h = unsafe { get_mut(fitter, "fitter") }?;
        // SAFETY: forwarded from the step call's contract.
        let agents = unsafe { slice(agents, n_agents, "agents") }?;
        // SAFETY: forwarded from the step call's contract.
        let pois = unsafe { slice(pois, n_pois, "pois") }?;
        h.agents.clear();
        h.agents.extend(agents.iter().map(|a| AgentInput {
            id: a.id,
            pos: Vec2::new(a.x, a.y),
            heading: (a.has_heading != 0).then(|| Vec2::new(a.heading_x, a.heading_y)),
        }));
        h.pois.clear();
        h.pois.extend(pois.iter().map(|p| PoiInput {
            id: p.id,
            pos: Vec2::new(p.x, p.y),
        }));
        let step: Result<Step<'_>, Error> = match clock {
            Clock::Frame(f) => h.fitter.step(f, &h.agents, &h.pois),
            Clock::At(t) => h.fitter.step_at(t, &h.agents, &h.pois),
            Clock::Advance(dt) => h.fitter.advance(dt, &h.agents, &h.pois),
        };
        let step = step.map_err(|e| fail(status_of(&e), &message_of(&e)))?;
        h.frames = step.frames;
        h.tags.clear();
        h.tags.extend(step.tags.iter().map(|(id, t)| c_tag(*id, t)));
        h.events.clear();
        h.events.extend(step.events.iter().map(|e| {
            let (target_kind, target) = target_parts(e.target);
            CfEvent {
                frame: e.frame,
                agent: e.agent,
                kind: match e.kind {
                    EventKind::Started => CF_EVENT_STARTED,
                    EventKind::Ended => CF_EVENT_ENDED,
                    EventKind::Answered => CF_EVENT_ANSWERED,
                },
                action: e.action.0,
                target_kind,
                target,
            }
        }));
        Ok(())
    })
}

/// Advances the host clock by `dt` seconds (≥ 0): runs the graph frames that fall in
/// it, on positions interpolated from the last call's (`Fitter::advance`). `agents` are
/// every agent present; one missing has left. Then read `cf_fitter_tags` and
/// `cf_fitter_events`.
///
/// # Safety
/// `fitter` is a live handle; `agents` and `pois` point to `n_agents` and `n_pois`
/// elements (null allowed with a count of 0).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn cf_fitter_advance(
    fitter: *mut CfFitter,
    dt: f64,
    agents: *const CfAgent,
    n_agents: usize,
    pois: *const CfPoi,
    n_pois: usize,
) -> CfStatus {
    // SAFETY: forwarded from this function's contract.
    unsafe { run_step(fitter, Clock::Advance(dt), agents, n_agents, pois, n_pois) }
}

/// Advances the host clock to `time` seconds (never backwards), as `cf_fitter_advance`.
///
/// # Safety
/// As `cf_fitter_advance`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn cf_fitter_step_at(
    fitter: *mut CfFitter,
    time: f64,
    agents: *const CfAgent,
    n_agents: usize,
    pois: *const CfPoi,
    n_pois: usize,
) -> CfStatus {
    // SAFETY: forwarded from this function's contract.
    unsafe { run_step(fitter, Clock::At(time), agents, n_agents, pois, n_pois) }
}

/// Runs one graph frame `frame` (frames of `cf_graph_fps`, increasing from call to call).
///
/// # Safety
/// As `cf_fitter_advance`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn cf_fitter_step(
    fitter: *mut CfFitter,
    frame: i64,
    agents: *const CfAgent,
    n_agents: usize,
    pois: *const CfPoi,
    n_pois: usize,
) -> CfStatus {
    // SAFETY: forwarded from this function's contract.
    unsafe { run_step(fitter, Clock::Frame(frame), agents, n_agents, pois, n_pois) }
}

/// The last call's tags, one per present agent, sorted by agent id (on a restored fitter
/// before its first call, the snapshot's); their count into `*len`. Valid until the next
/// call on this fitter. Null (and 0) for a null handle.
///
/// # Safety
/// `fitter` is null or a live handle; `len` is null or valid for a write.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn cf_fitter_tags(fitter: *const CfFitter, len: *mut usize) -> *const CfTag {
    // SAFETY: forwarded from this function's contract.
    let h = unsafe { fitter.as_ref() };
    let (ptr, n) = h.map_or((std::ptr::null(), 0), |h| (h.tags.as_ptr(), h.tags.len()));
    // SAFETY: forwarded from this function's contract.
    if let Some(l) = unsafe { len.as_mut() } {
        *l = n;
    }
    ptr
}

/// The last call's events (actions started and ended, in order); their count into
/// `*len`. Valid until the next call on this fitter.
///
/// # Safety
/// As `cf_fitter_tags`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn cf_fitter_events(
    fitter: *const CfFitter,
    len: *mut usize,
) -> *const CfEvent {
    // SAFETY: forwarded from this function's contract.
    let h = unsafe { fitter.as_ref() };
    let (ptr, n) = h.map_or((std::ptr::null(), 0), |h| {
        (h.events.as_ptr(), h.events.len())
    });
    // SAFETY: forwarded from this function's contract.
    if let Some(l) = unsafe { len.as_mut() } {
        *l = n;
    }
    ptr
}

/// Graph frames the last call ran (0 when the host ticks faster than the graph).
///
/// # Safety
/// `fitter` is null or a live handle.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn cf_fitter_frames_run(fitter: *const CfFitter) -> u32 {
    // SAFETY: forwarded from this function's contract.
    unsafe { fitter.as_ref() }.map_or(0, |h| h.frames)
}

/// Agent `agent`'s current tag into `*out`.
///
/// # Safety
/// `fitter` is a live handle; `out` is valid for a write.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn cf_fitter_tag(
    fitter: *const CfFitter,
    agent: u64,
    out: *mut CfTag,
) -> CfStatus {
    guard(|| {
        // SAFETY: forwarded from this function's contract.
        let h = unsafe { get(fitter, "fitter") }?;
        let t = h.fitter.tag(agent).ok_or_else(|| unknown_agent(agent))?;
        // SAFETY: forwarded from this function's contract.
        unsafe { put(out, c_tag(agent, &t), "out") }
    })
}

/// What action `action` does to walking (`Graph::walking`), into `*out`; idling's walking
/// for an id the graph does not have.
///
/// # Safety
/// `graph` is a live handle; `out` is valid for a write.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn cf_graph_walking(
    graph: *const CfGraph,
    action: u16,
    out: *mut CfWalking,
) -> CfStatus {
    guard(|| {
        // SAFETY: forwarded from this function's contract.
        let g = unsafe { get(graph, "graph") }?;
        let w = g.graph.walking(ActionId(action));
        let c = CfWalking {
            frames: w.frames,
            mean_speed_mps: w.mean_speed_mps,
            speed_ratio: w.speed_ratio,
            stop_share: w.stop_share,
            facing: w.facing.unwrap_or(0.0),
            has_facing: u32::from(w.facing.is_some()),
            stop_chance: w.stop_chance,
            walk_factor: w.walk_factor,
        };
        // SAFETY: forwarded from this function's contract.
        unsafe { put(out, c, "out") }
    })
}

/// The factor on agent `agent`'s preferred speed now, into `*out`: its action's
/// `cf_graph_walking`, 0 for an instance that stands, 1 while idling (`Fitter::speed_factor`). A host
/// whose idle walkers never stand multiplies the agent's speed by it every frame.
///
/// # Safety
/// `fitter` is a live handle; `out` is valid for a write.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn cf_fitter_speed_factor(
    fitter: *const CfFitter,
    agent: u64,
    out: *mut f64,
) -> CfStatus {
    guard(|| {
        // SAFETY: forwarded from this function's contract.
        let h = unsafe { get(fitter, "fitter") }?;
        let f = h
            .fitter
            .speed_factor(agent)
            .ok_or_else(|| unknown_agent(agent))?;
        // SAFETY: forwarded from this function's contract.
        unsafe { put(out, f, "out") }
    })
}

/// Scales the weight of action `action` (an id, `cf_graph_action_id`) for every agent
/// (from the next decision).
///
/// # Safety
/// `fitter` is a live handle.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn cf_fitter_set_action_weight(
    fitter: *mut CfFitter,
    action: u16,
    weight: f64,
) -> CfStatus {
    guard(|| {
        // SAFETY: forwarded from this function's contract.
        let h = unsafe { get_mut(fitter, "fitter") }?;
        check(h.fitter.set_action_weight(ActionId(action), weight))
    })
}

/// Scales the weight of `action` for one agent; for an agent not seen yet it applies
/// from its first step (at most 65,536 agents not yet seen may have weights waiting:
/// `cf_fitter_clear_pending_weights` drops them).
///
/// # Safety
/// `fitter` is a live handle.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn cf_fitter_set_agent_weight(
    fitter: *mut CfFitter,
    agent: u64,
    action: u16,
    weight: f64,
) -> CfStatus {
    guard(|| {
        // SAFETY: forwarded from this function's contract.
        let h = unsafe { get_mut(fitter, "fitter") }?;
        check(h.fitter.set_agent_weight(agent, ActionId(action), weight))
    })
}

/// Drops the weights set for agents that have not joined; `*dropped` (when not null)
/// receives how many agents' weights were dropped.
///
/// # Safety
/// `fitter` is a live handle; `dropped` is null or valid for a write.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn cf_fitter_clear_pending_weights(
    fitter: *mut CfFitter,
    dropped: *mut u64,
) -> CfStatus {
    guard(|| {
        // SAFETY: forwarded from this function's contract.
        let h = unsafe { get_mut(fitter, "fitter") }?;
        let n = h.fitter.clear_pending_weights() as u64;
        if !dropped.is_null() {
            // SAFETY: forwarded from this function's contract.
            unsafe { put(dropped, n, "dropped") }?;
        }
        Ok(())
    })
}

/// Sets agent `agent`'s level of detail (`CF_DETAIL_FULL`, `CF_DETAIL_REDUCED` with
/// `every_s` seconds between looks, in (0, 3600], or `CF_DETAIL_OFF`; `every_s` is read
/// only for the reduced level). It takes effect at the next graph frame; for an agent not
/// seen yet it applies from its first step. An unknown level or a bad `every_s` is
/// `CF_STATUS_BAD_PARAMETER`.
///
/// # Safety
/// `fitter` is a live handle.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn cf_fitter_set_detail(
    fitter: *mut CfFitter,
    agent: u64,
    level: u32,
    every_s: f64,
) -> CfStatus {
    guard(|| {
        // SAFETY: forwarded from this function's contract.
        let h = unsafe { get_mut(fitter, "fitter") }?;
        let detail = match level {
            CF_DETAIL_FULL => Detail::Full,
            CF_DETAIL_REDUCED => Detail::Reduced(every_s),
            CF_DETAIL_OFF => Detail::Off,
            l => {
                return Err(fail(
                    CfStatus::BadParameter,
                    &format!("level of detail {l} (0 full, 1 reduced, 2 off)"),
                ));
            }
        };
        check(h.fitter.set_detail(agent, detail))
    })
}

/// `group` for [`cf_fitter_set_group`]: in no group.
pub const CF_NO_GROUP: u64 = u64::MAX;

/// Puts agent `agent` in group `group` (a number of the host's choosing;
/// `CF_NO_GROUP`: in none), from the next graph frame on, present or not. People of one
/// group are each other's companions: where the graph's training knew groups, an agent
/// talks with companions as the training's people did, and with strangers as they did.
/// Agents in no group get companions inferred from how they walk (`docs/runtime.md`,
/// "Groups and companions").
///
/// # Safety
/// `fitter` is a live handle.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn cf_fitter_set_group(
    fitter: *mut CfFitter,
    agent: u64,
    group: u64,
) -> CfStatus {
    guard(|| {
        // SAFETY: forwarded from this function's contract.
        let h = unsafe { get_mut(fitter, "fitter") }?;
        h.fitter
            .set_group(agent, (group != CF_NO_GROUP).then_some(group));
        Ok(())
    })
}

/// Sets W_none (from the next decision).
///
/// # Safety
/// `fitter` is a live handle.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn cf_fitter_set_none_weight(fitter: *mut CfFitter, weight: f64) -> CfStatus {
    guard(|| {
        // SAFETY: forwarded from this function's contract.
        let h = unsafe { get_mut(fitter, "fitter") }?;
        check(h.fitter.set_none_weight(weight))
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_panic_becomes_a_status_and_a_message() {
        let s = guard(|| panic!("boom at the boundary"));
        assert_eq!(s, CfStatus::Panic);
        // SAFETY: cf_last_error returns this thread's live NUL-terminated message.
        let msg = unsafe { CStr::from_ptr(cf_last_error()) }.to_string_lossy();
        assert!(msg.contains("boom at the boundary"), "{msg}");
        assert_eq!(guard(|| Ok(())), CfStatus::Ok);
    }
}
