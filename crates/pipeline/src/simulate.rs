//! The built-in scenes and crowds, from one set of options.

use std::path::PathBuf;

use crowdfit_sim::World;
use crowdfit_sim::corridor::CorridorParams;
use crowdfit_sim::example_based::ExampleCrowdParams;
use crowdfit_sim::flock::FlockParams;
use crowdfit_sim::orca::OrcaParams;
use crowdfit_sim::plaza::PlazaParams;
use crowdfit_sim::rules::RulesParams;
use crowdfit_sim::storefront::{BehaviourParams, StorefrontParams};
use crowdfit_traj::Scene;

use crate::fit::Targets;
use crate::inputs::scene_at;
use crate::{Error, Result};

/// What to generate.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// The annotated store-front scene (the built-in training input).
    Storefront,
    /// The second annotated scene family: a plaza with windows and stalls, its own
    /// behaviour model and world (`crowdfit_sim::plaza`).
    Plaza,
    /// An annotated corridor whose actions change walking (`crowdfit_sim::corridor`):
    /// the closed loop's training input.
    Corridor,
    /// One large group walking together (boids).
    Flock,
    /// Individuals crossing both ways (social forces).
    Rules,
    /// The same crossing crowd with ORCA collision avoidance (`dodgy_2d`).
    Orca,
    /// Agents steering by the most similar stored example (needs example scenes).
    ExampleBased,
}

impl Kind {
    /// Every kind, in the order `crowdfit simulate --help` lists them.
    pub const ALL: [Kind; 7] = [
        Kind::Storefront,
        Kind::Plaza,
        Kind::Corridor,
        Kind::Flock,
        Kind::Rules,
        Kind::Orca,
        Kind::ExampleBased,
    ];

    /// What it generates, in a line or two (the command line's help).
    pub fn about(self) -> &'static str {
        match self {
            Kind::Storefront => "the annotated store-front scene (the built-in training input)",
            Kind::Plaza => {
                "the second annotated family: a plaza with windows and stalls, its own \
                 behaviour model, world and densities (only --seed, --seconds, --agents and \
                 --fps apply)"
            }
            Kind::Corridor => {
                "an annotated corridor whose actions change walking: phoning halves the \
                 speed, half the waits stand still (the closed loop's training input; \
                 --agents does not apply)"
            }
            Kind::Flock => "one large group walking together (boids)",
            Kind::Rules => "individuals crossing both ways (social forces)",
            Kind::Orca => {
                "the same crossing crowd with ORCA collision avoidance (dodgy_2d, as Bevy \
                 games use)"
            }
            Kind::ExampleBased => {
                "agents steering by the most similar stored example (needs --examples)"
            }
        }
    }

    /// The kind's name as the command line spells it.
    pub fn name(self) -> &'static str {
        match self {
            Kind::Storefront => "storefront",
            Kind::Plaza => "plaza",
            Kind::Corridor => "corridor",
            Kind::Flock => "flock",
            Kind::Rules => "rules",
            Kind::Orca => "orca",
            Kind::ExampleBased => "example-based",
        }
    }
}

/// The largest world side the generators accept, metres.
pub const MAX_WORLD_M: f64 = 1e5;

/// The longest scene the generators make, seconds (a day). Every face bounds it the same
/// way: the CLI's `simulate`, Python's generators.
pub const MAX_SECONDS: f64 = 86_400.0;

/// The highest frame rate the generators take, frames per second.
pub const MAX_FPS: f64 = 1_000.0;

/// The most frames a generated scene spans: 2^22, `traj`'s limit per resampled track (46 h
/// at 25 fps).
pub const MAX_FRAMES: f64 = 4_194_304.0;

/// The most agent-frames (agents at once x frames) a generated scene may ask for: about
/// 6 GB of tracks in memory, and a 10 GB CSV. Past it, a run would grow until the machine
/// stops it.
pub const MAX_AGENT_FRAMES: f64 = (1u64 << 28) as f64;

/// The most agents (or people at once) a generator takes.
pub const MAX_AGENTS: usize = 1_000_000;

/// Options of every generator; each uses those that apply to it.
#[derive(Debug, Clone, PartialEq)]
pub struct SimulateOptions {
    /// The same seed gives a byte-identical scene.
    pub seed: u64,
    /// Duration, seconds (`None`: the generator's default).
    pub seconds: Option<f64>,
    /// Agents (flock, rules, orca) or most people at once (store-front, example-based)
    /// (`None`: the generator's default).
    pub agents: Option<usize>,
    pub fps: f64,
    pub world: World,
    /// Store-front: people arriving per second, both ends together.
    pub arrivals_per_s: f64,
    /// Store-front and example-based: share of arriving parties that are groups.
    pub group_share: f64,
    /// Store-front: behaviour rules' start rates per second, by rule name.
    pub rates: Vec<(String, f64)>,
    /// Store-front: behaviour rules' mean durations in frames, by rule name.
    pub mean_frames: Vec<(String, f64)>,
    /// Example-based: annotated scenes whose people's next steps the agents follow.
    pub examples: Vec<PathBuf>,
    /// ORCA only: a graph whose fitter runs in the same loop, each walker's preferred
    /// speed following its current action's learned speed factor (the closed loop).
    pub behaviour: Option<PathBuf>,
}

impl Default for SimulateOptions {
    fn default() -> Self {
        let sf = StorefrontParams::default();
        Self {
            seed: 1,
            seconds: None,
            agents: None,
            fps: sf.fps,
            world: World::default(),
            arrivals_per_s: sf.arrivals_per_s,
            group_share: sf.group_share,
            rates: Vec::new(),
            mean_frames: Vec::new(),
            examples: Vec::new(),
            behaviour: None,
        }
    }
}

/// The scene's duration, rate and crowd within the limits above, else an error naming the
/// limit (before anything is generated).
fn check_size(kind: Kind, o: &SimulateOptions) -> Result<()> {
    if !(o.fps > 0.0 && o.fps <= MAX_FPS) {
        return Err(Error::param(
            "fps",
            format!("a positive number of frames per second, at most {MAX_FPS}"),
            o.fps,
        ));
    }
    if let Some(s) = o.seconds.filter(|s| !(*s > 0.0 && *s <= MAX_SECONDS)) {
        return Err(Error::param(
            "seconds",
            format!("a positive number of seconds, at most {MAX_SECONDS} (a day)"),
            s,
        ));
    }
    if o.agents == Some(0) {
        return Err(Error::param("--agents", "at least 1", 0));
    }
    if let Some(n) = o.agents.filter(|&n| n > MAX_AGENTS) {
        return Err(Error::param("--agents", format!("at most {MAX_AGENTS}"), n));
    }
    let seconds = o.seconds.unwrap_or_else(|| kind.default_seconds());
    let frames = seconds * o.fps;
    if frames > MAX_FRAMES {
        return Err(Error::param(
            "seconds x fps",
            format!("at most {MAX_FRAMES} frames (46 h at 25 fps)"),
            format!("{frames:.0} frames ({seconds} s at {} fps)", o.fps),
        ));
    }
    let agents = o.agents.unwrap_or_else(|| kind.default_agents()) as f64;
    if agents * frames > MAX_AGENT_FRAMES {
        return Err(Error::param(
            "agents x frames",
            format!(
                "at most {MAX_AGENT_FRAMES} agent-frames (about 6 GB of tracks): fewer \
                 agents, fewer seconds or a lower fps"
            ),
            format!("{agents} x {frames:.0}"),
        ));
    }
    Ok(())
}

impl Kind {
    /// The agents (or most people at once) a generator has when no `agents` is given;
    /// the corridor, which takes no count, by the store-front's.
    pub fn default_agents(self) -> usize {
        match self {
            Kind::Storefront | Kind::Corridor => StorefrontParams::default().max_people,
            Kind::Plaza => PlazaParams::default().walk.max_people,
            Kind::Flock => FlockParams::default().agents,
            Kind::Rules => RulesParams::default().agents,
            Kind::Orca => OrcaParams::default().agents,
            Kind::ExampleBased => ExampleCrowdParams::default().max_people,
        }
    }

    /// The duration a generator has when no `seconds` is given.
    pub fn default_seconds(self) -> f64 {
        match self {
            Kind::Storefront => StorefrontParams::default().seconds,
            Kind::Plaza => PlazaParams::default().seconds,
            Kind::Corridor => CorridorParams::default().seconds,
            Kind::Flock => FlockParams::default().seconds,
            Kind::Rules => RulesParams::default().seconds,
            Kind::Orca => OrcaParams::default().seconds,
            Kind::ExampleBased => ExampleCrowdParams::default().seconds,
        }
    }
}

/// A warning when the world held fewer agents than asked for: ORCA, the rules and the
/// flock place agents no closer than a clearance, so a world too small for the count
/// holds as many as fit.
pub fn shortfall(kind: Kind, o: &SimulateOptions, scene: &Scene) -> Option<String> {
    if !matches!(kind, Kind::Flock | Kind::Rules | Kind::Orca) {
        return None;
    }
    let asked = o.agents?;
    let mut events: Vec<(i64, i32)> = Vec::new();
    for t in &scene.people {
        events.push((t.start_frame, 1));
        events.push((t.end_frame(), -1));
    }
    events.sort_unstable();
    let (mut now, mut most) = (0i64, 0i64);
    for (_, d) in events {
        now += i64::from(d);
        most = most.max(now);
    }
    let most = most as usize;
    (most < asked).then(|| {
        format!(
            "--agents {asked}: the {} m x {} m world holds {most} at once; {} simulated {most}",
            o.world.length_m,
            o.world.width_m,
            kind.name()
        )
    })
}

/// Generates a scene of `kind`; the store-front and plaza scenes come with their targets.
pub fn simulate(kind: Kind, o: &SimulateOptions) -> Result<(Scene, Option<Targets>)> {
    check_size(kind, o)?;
    let w = &o.world;
    // (Beyond 100 km, single-precision avoidance (ORCA) loses centimetres.)
    if !(w.length_m > 0.0 && w.length_m <= MAX_WORLD_M) {
        return Err(Error::param(
            "--length-m",
            "a length in metres above 0 and at most 100000",
            format!("{:?}", w.length_m),
        ));
    }
    if !(w.width_m >= 1.0 && w.width_m <= MAX_WORLD_M) {
        return Err(Error::param(
            "--width-m",
            "a width in metres of at least 1 and at most 100000",
            format!("{:?}", w.width_m),
        ));
    }
    if let Some(x) = w.window_x_m.iter().find(|x| !x.is_finite()) {
        return Err(Error::param("--window-x", "finite positions in metres", x));
    }
    let world = o.world.clone();
    Ok(match kind {
        Kind::Storefront => {
            let mut behaviour = BehaviourParams::default();
            for (list, is_rate) in [(&o.rates, true), (&o.mean_frames, false)] {
                for (k, v) in list {
                    if !v.is_finite() || *v < 0.0 {
                        return Err(Error::param(k, "a finite non-negative number", v));
                    }
                    let Some(rule) = behaviour.rule_mut(k) else {
                        return Err(Error::Unknown {
                            what: "behaviour rule",
                            name: k.clone(),
                            known: BehaviourParams::RULE_NAMES.join(", "),
                        });
                    };
                    if is_rate {
                        rule.rate_per_s = *v;
                    } else {
                        rule.mean_frames = v.max(1.0);
                    }
                }
            }
            let d = StorefrontParams::default();
            let p = StorefrontParams {
                seconds: o.seconds.unwrap_or(d.seconds),
                fps: o.fps,
                world,
                arrivals_per_s: o.arrivals_per_s,
                max_people: o.agents.unwrap_or(d.max_people),
                group_share: o.group_share.clamp(0.0, 1.0),
                behaviour,
                ..d
            };
            let g = crowdfit_sim::storefront::generate(&p, o.seed);
            (g.scene, Some(g.targets))
        }
        Kind::Plaza => {
            let d = PlazaParams::default();
            let p = PlazaParams {
                seconds: o.seconds.unwrap_or(d.seconds),
                walk: StorefrontParams {
                    fps: o.fps,
                    max_people: o.agents.unwrap_or(d.walk.max_people),
                    ..d.walk
                },
                ..d
            };
            let g = crowdfit_sim::plaza::generate(&p, o.seed);
            (g.scene, Some(g.targets))
        }
        Kind::Corridor => {
            let d = CorridorParams::default();
            let p = CorridorParams {
                seconds: o.seconds.unwrap_or(d.seconds),
                fps: o.fps,
                world,
                ..d
            };
            (crowdfit_sim::corridor::generate(&p, o.seed), None)
        }
        Kind::Flock => {
            let d = FlockParams::default();
            let p = FlockParams {
                seconds: o.seconds.unwrap_or(d.seconds),
                fps: o.fps,
                world,
                agents: o.agents.unwrap_or(d.agents),
                ..d
            };
            (crowdfit_sim::flock::generate(&p, o.seed), None)
        }
        Kind::Rules => {
            let d = RulesParams::default();
            let p = RulesParams {
                seconds: o.seconds.unwrap_or(d.seconds),
                fps: o.fps,
                world,
                agents: o.agents.unwrap_or(d.agents),
                ..d
            };
            (crowdfit_sim::rules::generate(&p, o.seed), None)
        }
        Kind::Orca => {
            let d = OrcaParams::default();
            let p = OrcaParams {
                seconds: o.seconds.unwrap_or(d.seconds),
                fps: o.fps,
                world,
                agents: o.agents.unwrap_or(d.agents),
                ..d
            };
            match &o.behaviour {
                None => (crowdfit_sim::orca::generate(&p, o.seed), None),
                Some(g) => {
                    let graph = std::sync::Arc::new(crowdfit_runtime::Graph::load(g)?);
                    let (scene, targets) = orca_closed_loop(&p, o.seed, graph)?;
                    (scene, Some(targets))
                }
            }
        }
        Kind::ExampleBased => {
            if o.examples.is_empty() {
                return Err(Error::param(
                    "examples",
                    "annotated scenes to learn steering from (--examples FILE ...)",
                    "none",
                ));
            }
            let mut sources = Vec::new();
            for f in &o.examples {
                sources.push(scene_at(f, o.fps)?);
            }
            let refs: Vec<_> = sources.iter().collect();
            let d = ExampleCrowdParams::default();
            let p = ExampleCrowdParams {
                seconds: o.seconds.unwrap_or(d.seconds),
                fps: o.fps,
                world,
                max_people: o.agents.unwrap_or(d.max_people),
                group_share: o.group_share.clamp(0.0, 1.0),
                ..d
            };
            (
                crowdfit_sim::example_based::generate(&refs, &p, o.seed)?,
                None,
            )
        }
    })
}

/// An ORCA crowd with a fitter over `graph` in the same loop: after every ORCA step the
/// fitter tags the walkers (seed `seed`), and each walker's preferred speed for the next
/// step becomes its own times `Fitter::speed_factor`: its current action's learned gait
/// (`Graph::gait`), where an instance stands with the standing the action adds over
/// idling and otherwise walks at the speed that keeps the action's mean, so people on the
/// phone walk, or stop, as the training's did. Returns the
/// scene tagged with the fitted actions, and their targets. Deterministic: the same
/// inputs give the same crowd at any thread count.
pub fn orca_closed_loop(
    p: &OrcaParams,
    seed: u64,
    graph: std::sync::Arc<crowdfit_runtime::Graph>,
) -> Result<(Scene, Targets)> {
    use std::collections::HashMap;

    use crowdfit_runtime::{AgentInput, Fitter, FitterParams, PoiInput, TargetId};

    if (graph.fps() - p.fps).abs() > 1e-9 {
        return Err(Error::param(
            "--fps",
            format!(
                "the behaviour graph's rate, {} frames per second",
                graph.fps()
            ),
            p.fps,
        ));
    }
    let pois = p.world.pois();
    let poi_inputs: Vec<PoiInput> = pois
        .iter()
        .enumerate()
        .map(|(k, q)| PoiInput {
            id: k as u64,
            pos: q.pos,
        })
        .collect();
    let mut fitter = Fitter::new(
        std::sync::Arc::clone(&graph),
        FitterParams::default().with_seed(seed),
    )?;
    // (frame, walker number) -> (action, target) as the fitter tagged it.
    let mut tags: HashMap<(i64, u64), (u16, Option<TargetId>)> = HashMap::new();
    let mut agents = Vec::new();
    let mut failed = None;
    let mut scene = crowdfit_sim::orca::generate_with(p, seed, |frame, crowd| {
        if failed.is_some() {
            return;
        }
        agents.clear();
        agents.extend(crowd.people().map(|(n, pos)| AgentInput {
            id: n,
            pos,
            heading: None,
        }));
        let step = match fitter.step(frame, &agents, &poi_inputs) {
            Ok(s) => s,
            Err(e) => {
                failed = Some(e);
                return;
            }
        };
        for (n, t) in step.tags {
            tags.insert((frame, *n), (t.action.0, t.target));
        }
        for a in &agents {
            let f = fitter.speed_factor(a.id).unwrap_or(1.0);
            crowd.set_speed_factor(a.id, f);
        }
    });
    if let Some(e) = failed {
        return Err(e.into());
    }
    scene.actions = graph.actions().clone();
    let name_of = |t: TargetId| match t {
        TargetId::Agent(n) => crowdfit_sim::orca::walker_id(n),
        TargetId::Poi(k) => pois
            .get(k as usize)
            .map_or_else(String::new, |q| q.id.clone()),
    };
    let mut targets = Vec::with_capacity(scene.people.len());
    for t in &mut scene.people {
        let n = crowdfit_sim::orca::walker_number(&t.id).unwrap_or(0);
        let mut tt = Vec::with_capacity(t.positions.len());
        for (k, tag) in t.tags.iter_mut().enumerate() {
            let frame = t.start_frame + k as i64;
            let (a, target) = tags.get(&(frame, n)).copied().unwrap_or((0, None));
            *tag = a;
            tt.push(target.map(name_of));
        }
        targets.push(tt);
    }
    Ok((scene, targets))
}

/// How a scene's people walk while doing one action, over each frame's next step.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Walking {
    /// Frames measured (each track's last frame has no next step).
    pub frames: u64,
    /// Sum of the speeds, m/s.
    pub speed_sum: f64,
    /// Frames under `STANDING_MPS`.
    pub standing: u64,
}

impl Walking {
    /// Mean speed, m/s (0 over no frames).
    pub fn mean_mps(&self) -> f64 {
        if self.frames == 0 {
            0.0
        } else {
            self.speed_sum / self.frames as f64
        }
    }

    /// Share of the frames standing (0 over no frames).
    pub fn standing_share(&self) -> f64 {
        if self.frames == 0 {
            0.0
        } else {
            self.standing as f64 / self.frames as f64
        }
    }
}

/// How `scene`'s people walk on each action, by action name: the speed from each frame
/// to the next, counted for the action at the frame.
pub fn walking_by_action(scene: &Scene) -> std::collections::BTreeMap<String, Walking> {
    let mut by = vec![Walking::default(); scene.actions.len()];
    for t in &scene.people {
        for (k, step) in t.positions.windows(2).enumerate() {
            let v = (step[1] - step[0]).length() * scene.fps;
            let Some(w) = by.get_mut(usize::from(t.tags[k])) else {
                continue;
            };
            w.frames += 1;
            w.speed_sum += v;
            w.standing += u64::from(v < crowdfit_runtime::STANDING_MPS);
        }
    }
    by.into_iter()
        .enumerate()
        .filter(|(_, w)| w.frames > 0)
        .map(|(a, w)| (scene.actions.name(a as u16).to_owned(), w))
        .collect()
}
