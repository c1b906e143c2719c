//! The action graph and the fitter that games embed (paper §4.4, §5.1, §6.3).
//!
//! A [`Graph`] is the one artifact a game loads: the actions, per node its maps and
//! validity regions, per edge (self-edges included) its clustered representatives and
//! query index, the topological distances and the build parameters. A [`Fitter`] runs over
//! a graph: each frame the caller hands it every agent's position (heading optional) and
//! the POIs; it keeps each agent's recent history and current action and answers with an
//! action tag per agent, and, for directed actions, the agent or POI it is directed at.
//!
//! The smallest game loop:
//!
//! ```no_run
//! use std::sync::Arc;
//! use crowdfit_runtime::{AgentInput, Fitter, FitterParams, Graph, Vec2};
//!
//! let graph = Arc::new(Graph::from_bytes(&std::fs::read("graph.bin")?)?);
//! let mut fitter = Fitter::new(graph.clone(), FitterParams::default().with_seed(7))?;
//! for frame in 0..250 {
//!     let t = frame as f64 / graph.fps();
//!     let agents = [AgentInput { id: 1, pos: Vec2::new(1.3 * t, 0.0), heading: None }];
//!     for (id, tag) in fitter.step(frame, &agents, &[])?.tags {
//!         println!("agent {id}: {}", graph.action_name(tag.action));
//!     }
//! }
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! Determinism: every agent draws from its own generator seeded from (seed, agent id), and
//! all decisions of a frame read the same snapshot, so results do not depend on the order
//! agents are given in or on the thread count (`parallel` feature).
//!
//! This crate must stay small: it builds without clap, csv, rayon (unless `parallel`),
//! criterion, indicatif, anyhow or any image crate, and knows nothing of files other than
//! its own artifact. What only building or measuring a graph needs is in [`build`].

#![warn(missing_docs)]

mod agent;
pub mod build;
mod decide;
mod explain;
mod feed;
mod fitter;
mod graph;
mod params;
mod snapshot;
mod timing;

pub use agent::{AgentInput, Event, EventKind, PoiInput, Tag, TargetId};
pub use crowdfit_cluster::Source;
pub use crowdfit_maps::{Locomotion, STANDING_MPS};
pub use crowdfit_traj::{ActionSet, Vec2};
pub use decide::DecisionStats;
pub use explain::{Candidate, EVIDENCE, Evidence, Explanation, Verdict};
pub use feed::SceneFeed;
pub use fitter::{Fitter, MAX_CATCH_UP_S, MAX_PENDING_AGENTS, Step};
pub use graph::{Graph, Node};
pub use params::{FitterParams, Method};
pub use timing::{TimingMode, TimingParams};

/// An action of a graph's action set; [`ActionId::NONE`] is no action.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct ActionId(pub u16);

impl ActionId {
    /// No action.
    pub const NONE: ActionId = ActionId(crowdfit_traj::NONE);

    /// True for [`ActionId::NONE`].
    pub fn is_none(self) -> bool {
        self == Self::NONE
    }
}

/// Errors of this crate.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// An action name the graph does not have.
    #[error("unknown action `{0}` (the graph's actions are {1})")]
    UnknownAction(String, String),
    /// A parameter out of range.
    #[error("invalid parameter: {0}")]
    Params(String),
    /// The stage artifacts a graph is built from disagree.
    #[error(
        "the clusters and maps disagree on the action set; rebuild them from the same examples"
    )]
    Mismatch,
    /// A graph that decodes (its checksum holds) but whose parts disagree: a corrupt or
    /// hand-made artifact.
    #[error("{path}: inconsistent graph: {message}; remake it with `crowdfit preprocess`")]
    Corrupt {
        /// Where the graph came from.
        path: String,
        /// What disagrees.
        message: String,
    },
    /// A step's input the fitter refuses; the fitter is left as it was before the call.
    #[error("bad step input: {0}")]
    Input(#[from] InputError),
    /// Reading or decoding the artifact failed.
    #[error(transparent)]
    Artifact(#[from] crowdfit_artifact::Error),
    /// A fitter snapshot that cannot be restored here ([`Fitter::restore`]).
    #[error("cannot restore the fitter snapshot: {0}")]
    Snapshot(String),
}

/// What is wrong with a step's input ([`Error::Input`]).
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum InputError {
    /// [`Fitter::step`] with a frame not after the last one stepped.
    #[error("frame {frame} does not come after the last frame stepped, {last}")]
    FrameNotAfter {
        /// The last frame stepped.
        last: i64,
        /// The frame given.
        frame: i64,
    },
    /// A frame number beyond ±2^53.
    #[error("frame {0} is beyond ±2^53")]
    BadFrame(i64),
    /// [`Fitter::step_at`] with a time before the last call's.
    #[error("time {time} s is before the last call's, {last} s")]
    TimeBackwards {
        /// The last call's time.
        last: f64,
        /// The time given.
        time: f64,
    },
    /// A time that is not finite (or beyond 2^53 graph frames).
    #[error("time {0} s is not a usable clock value")]
    BadTime(f64),
    /// [`Fitter::advance`] with a step that is negative or not finite.
    #[error("time step {0} s is not finite and >= 0")]
    BadStep(f64),
    /// An agent's position or heading is NaN or infinite.
    #[error("agent {0} has a position or heading that is not finite")]
    NonFiniteAgent(u64),
    /// A POI's position is NaN or infinite.
    #[error("POI {0} has a position that is not finite")]
    NonFinitePoi(u64),
    /// The same agent id twice in one call.
    #[error("agent id {0} appears twice in one call")]
    DuplicateAgent(u64),
    /// The same POI id twice in one call.
    #[error("POI id {0} appears twice in one call")]
    DuplicatePoi(u64),
}

/// A stable 64-bit id for a string id (FNV-1a), for callers whose agents have names.
pub fn id_of(name: &str) -> u64 {
    crowdfit_artifact::digest_bytes(name.as_bytes())
}
