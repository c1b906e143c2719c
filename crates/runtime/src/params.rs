//! The fitter's parameters: how actions are chosen and how often.

/// How actions are chosen.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Method {
    /// The action graph (the method).
    Graph,
    /// Baseline: at each decision, an action drawn with the training data's frequencies.
    Random,
    /// Baseline: like `Random`, but only among actions that pass their validity test.
    RandomValidity,
    /// Baseline: the training's own timing, blind to the stimuli: at each decision, the
    /// node's learned start rates and the actions' learned durations, among actions that
    /// pass their validity test (the graph's timing model without its evidence and its
    /// coarse configurations).
    Prior,
}

impl Method {
    /// Every method, the method first, then the baselines.
    pub const ALL: [Method; 4] = [
        Method::Graph,
        Method::Random,
        Method::RandomValidity,
        Method::Prior,
    ];

    /// Its name in every face (the CLI's `--method`, Python's `method=`, reports):
    /// `graph`, `random`, `random-vm`, `prior`.
    pub fn name(self) -> &'static str {
        match self {
            Method::Graph => "graph",
            Method::Random => "random",
            Method::RandomValidity => "random-vm",
            Method::Prior => "prior",
        }
    }

    /// What it is, in a line (the CLI's help).
    pub fn about(self) -> &'static str {
        match self {
            Method::Graph => "the action graph",
            Method::Random => "baseline: random actions with the training frequencies",
            Method::RandomValidity => "baseline: random actions filtered by the validity maps",
            Method::Prior => {
                "baseline: the training's own start rates and durations, with the validity \
                 maps, blind to the stimuli"
            }
        }
    }
}

impl std::str::FromStr for Method {
    type Err = crate::Error;

    /// A [`Method::name`] (`random_vm` too, for Python's keyword habits).
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        if s == "random_vm" {
            return Ok(Method::RandomValidity);
        }
        named(&Method::ALL, Method::name, "method", s)
    }
}

/// The default of [`FitterParams::max_catch_up_s`]: the longest stretch of host time one
/// call catches up on, in seconds (a call later than this after the last one runs only the
/// graph frames of its last 2 s).
pub const MAX_CATCH_UP_S: f64 = 2.0;

/// How a decision's kernel evidence is computed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum KernelQuery {
    /// The fast query on the agent's own configuration: bit-identical to scoring every
    /// representative (`docs/matching.md`).
    Exact,
    /// The graph's evidence table (`docs/runtime.md`, "The evidence table"): the exact
    /// query's scores of a quantised configuration, computed once per key and shared by
    /// every fitter of the graph.
    Table,
}

impl KernelQuery {
    /// Both ways.
    pub const ALL: [KernelQuery; 2] = [KernelQuery::Exact, KernelQuery::Table];

    /// Its name in every face (the CLI's `--kernel`, Python's `kernel_query=`): `exact`,
    /// `table`.
    pub fn name(self) -> &'static str {
        match self {
            KernelQuery::Exact => "exact",
            KernelQuery::Table => "table",
        }
    }

    /// What it is, in a line (the CLI's help).
    pub fn about(self) -> &'static str {
        match self {
            KernelQuery::Exact => {
                "the fast query on each agent's own configuration (bit-identical to scoring \
                 every representative)"
            }
            KernelQuery::Table => {
                "the graph's evidence table: the exact query's scores of a quantised \
                 configuration, computed once per key (docs/runtime.md, \"The evidence table\")"
            }
        }
    }
}

impl std::str::FromStr for KernelQuery {
    type Err = crate::Error;

    /// A [`KernelQuery::name`].
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        named(&KernelQuery::ALL, KernelQuery::name, "kernel query", s)
    }
}

/// The one of `all` whose `name` is `s`, or an error naming them.
fn named<T: Copy>(
    all: &[T],
    name: fn(T) -> &'static str,
    what: &str,
    s: &str,
) -> Result<T, crate::Error> {
    all.iter().copied().find(|&v| name(v) == s).ok_or_else(|| {
        let names: Vec<&str> = all.iter().map(|&v| name(v)).collect();
        crate::Error::Params(format!(
            "unknown {what} `{s}`; expected {}",
            names.join(", ")
        ))
    })
}

/// The default of [`FitterParams::refresh_s`]: under the learned timing on events, an
/// agent's evidence is computed again at least this often, in seconds, even when nothing
/// it depends on changed.
pub const REFRESH_S: f64 = 2.0;

/// Parameters of a fitter. Start from [`FitterParams::default`] and change what you need
/// (fields or the `with_*` methods); new parameters may be added in later versions.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct FitterParams {
    /// Seed of every agent's generator (each agent's stream comes from (seed, agent id)).
    pub seed: u64,
    /// Decide every this many frames (0 = the graph's Δ), when decisions run on a clock:
    /// the paper's timing, the learned timing of graphs built `--timing clocked` (and of
    /// graph schema 8 and before), and the random baselines. Between decisions an action
    /// only ends when its validity test fails. Deciding every d ≠ Δ frames scales the
    /// probability of leaving the current action by d/Δ, so lengths follow the data.
    /// Under the learned timing on events it only staggers each agent's first
    /// evaluation.
    pub decide_every: u32,
    /// Under the learned timing on events (the default): at most this many seconds
    /// between two evaluations of an agent's evidence, even when nothing it depends on
    /// changed (default [`REFRESH_S`]; > 0, finite).
    pub refresh_s: f64,
    /// W_none: multiplies the score of `none` (0 = act whenever anything is possible), on
    /// top of the graph's own W_none (`GraphParams::none_weight`, 1 unless tuned).
    pub none_weight: f64,
    /// How actions are chosen.
    pub method: Method,
    /// Record an explanation of every decision ([`crate::Fitter::explain`],
    /// [`crate::Step::explanations`]). Costs an exhaustive scoring per decision.
    pub explain: bool,
    /// At most this many seconds of graph frames are run by one call of
    /// [`crate::Fitter::step_at`] or [`crate::Fitter::advance`] after a long gap (a paused
    /// game does not replay the pause); like an engine's largest frame delta (bevy's
    /// `Time<Virtual>::max_delta`). Default [`MAX_CATCH_UP_S`], 2 s.
    pub max_catch_up_s: f64,
    /// How the kernel evidence is computed; `None` (the default): the evidence table
    /// under the learned timing on events, the exact query on a clock (so graphs of
    /// schema 8 and before fit as they did).
    pub kernel_query: Option<KernelQuery>,
    /// Companions inferred from motion for agents the host put in no group
    /// ([`crate::Fitter::set_group`]), with these parameters; `None`: never inferred (an
    /// agent without a group then has no companions). Only graphs whose training knew
    /// groups use companions ([`crate::Graph::companions`]).
    pub infer_companions: Option<crate::DetectorParams>,
    /// Score with the exhaustive reference instead of the fast query (same results,
    /// slower; for benchmarks): set through `build::with_exhaustive_query`.
    pub(crate) exhaustive: bool,
}

impl Default for FitterParams {
    fn default() -> Self {
        Self {
            seed: 1,
            decide_every: 0,
            none_weight: 1.0,
            method: Method::Graph,
            explain: false,
            max_catch_up_s: MAX_CATCH_UP_S,
            refresh_s: REFRESH_S,
            kernel_query: None,
            infer_companions: Some(crowdfit_traj::DetectorParams::default()),
            exhaustive: false,
        }
    }
}

impl FitterParams {
    /// With at most `seconds` of frames run per call after a long gap (> 0, finite).
    pub fn with_max_catch_up(mut self, seconds: f64) -> Self {
        self.max_catch_up_s = seconds;
        self
    }

    /// With at most `seconds` between two evaluations of an agent under the learned
    /// timing on events (> 0, finite).
    pub fn with_refresh(mut self, seconds: f64) -> Self {
        self.refresh_s = seconds;
        self
    }

    /// Inferring companions with `p` for agents in no group (`None`: never).
    pub fn with_infer_companions(mut self, p: Option<crate::DetectorParams>) -> Self {
        self.infer_companions = p;
        self
    }

    /// Computing the kernel evidence this way.
    pub fn with_kernel_query(mut self, q: KernelQuery) -> Self {
        self.kernel_query = Some(q);
        self
    }

    /// With this seed.
    pub fn with_seed(mut self, seed: u64) -> Self {
        self.seed = seed;
        self
    }

    /// With this W_none.
    pub fn with_none_weight(mut self, w: f64) -> Self {
        self.none_weight = w;
        self
    }

    /// With this method.
    pub fn with_method(mut self, method: Method) -> Self {
        self.method = method;
        self
    }

    /// Recording an explanation of every decision, or not.
    pub fn with_explain(mut self, on: bool) -> Self {
        self.explain = on;
        self
    }

    /// Deciding every this many frames (0: the graph's Δ).
    pub fn with_decide_every(mut self, frames: u32) -> Self {
        self.decide_every = frames;
        self
    }
}

/// What every decision of a fitter reads besides the graph and the agents: the
/// parameters, the user's global action weights and the training frequencies (for the
/// random baselines).
#[derive(Debug, Clone)]
pub(crate) struct Policy {
    pub params: FitterParams,
    /// Per action id, the global weight (1 unless the user scaled it).
    pub weights: Vec<f64>,
    /// Per action id, the share of training examples leading to it.
    pub frequencies: Vec<f64>,
    /// The graph's own W_none (tuned at preprocessing), which the fitter's multiplies.
    pub graph_none_weight: f64,
    /// Changes whenever a global weight changes: an agent evaluated under other weights
    /// evaluates again.
    pub generation: u64,
    /// [`FitterParams::refresh_s`] in graph frames (at least 1).
    pub refresh_frames: i64,
    /// The graph's timing rates, looked up once.
    pub rates: crate::timing::Rates,
    /// The constrained actions' start circles, for the look on events.
    pub checker: crate::look::Checker,
    /// The companion detector, where the graph uses companions and the parameters infer
    /// them.
    pub detector: Option<Detector>,
}

impl Policy {
    /// The policy of `params` over `graph`, every global weight 1.
    pub fn new(graph: &crate::Graph, params: FitterParams) -> Self {
        let n = graph.actions.len();
        let refresh_frames = (params.refresh_s * graph.fps).round().clamp(1.0, 1e15) as i64;
        let constrained: Vec<u16> = (0..n as u16)
            .filter(|&k| graph.maps.constrained(k))
            .collect();
        let detector = params
            .infer_companions
            .filter(|_| graph.companions)
            .map(|p| Detector::of(p, graph.fps));
        Self {
            params,
            weights: vec![1.0; n],
            frequencies: graph.target_frequencies(),
            graph_none_weight: graph.params.none_weight,
            generation: 0,
            refresh_frames,
            checker: crate::look::Checker::of(&graph.maps, &constrained),
            detector,
            rates: crate::timing::Rates::of(&graph.timing),
        }
    }

    /// The weight of `action` for an agent with per-agent weights `own` (empty: all 1):
    /// global × own × (the graph's W_none × the fitter's W_none, for `none`).
    pub fn weight(&self, own: &[f64], action: u16) -> f64 {
        let g = self.weights[action as usize];
        let own = own.get(action as usize).copied().unwrap_or(1.0);
        let none = if action == crowdfit_traj::NONE {
            self.params.none_weight * self.graph_none_weight
        } else {
            1.0
        };
        g * own * none
    }
}

/// The detector of a fitter, in graph frames.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Detector {
    pub p: crowdfit_traj::DetectorParams,
    /// Graph frames between two looks.
    pub every: u32,
    /// Frames together that make companions.
    pub need: u32,
    /// Frames velocities are measured over.
    pub window: usize,
}

impl Detector {
    /// The detector of `p` at `fps`.
    pub fn of(p: crowdfit_traj::DetectorParams, fps: f64) -> Self {
        Self {
            p,
            every: p.every_frames(fps),
            need: p.need_frames(fps),
            window: p.velocity_frames(fps),
        }
    }
}

#[cfg(test)]
mod method_tests {
    use super::Method;

    /// Every method's name parses back to it: the one table the CLI, Python and the demo
    /// read (issue 39).
    #[test]
    fn method_names_round_trip_and_others_are_refused() {
        for m in Method::ALL {
            assert_eq!(m.name().parse::<Method>().unwrap(), m);
            assert!(!m.about().is_empty());
        }
        assert_eq!(
            "random_vm".parse::<Method>().unwrap(),
            Method::RandomValidity
        );
        let e = "magic".parse::<Method>().unwrap_err().to_string();
        assert!(
            e.contains("unknown method `magic`") && e.contains("random-vm"),
            "{e}"
        );
    }
}
