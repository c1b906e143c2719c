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
mod companions;
mod decide;
mod error;
mod events;
mod explain;
mod explanation;
mod feed;
mod fitter;
mod frame;
mod gait;
mod graph;
mod ids;
mod inputs;
mod look;
mod memo;
mod params;
mod snapshot;
mod timing;

/// The artifact codec's error, which [`Error::Artifact`] carries.
pub use crowdfit_artifact::Error as ArtifactError;
pub use crowdfit_cluster::Source;
pub use crowdfit_maps::STANDING_MPS;
pub use crowdfit_traj::{ActionSet, DetectorParams, Vec2};
pub use decide::DecisionStats;
pub use error::{Error, InputError};
pub use explanation::{Candidate, EVIDENCE, Evidence, Explanation, Verdict};
pub use fitter::{Fitter, MAX_PENDING_AGENTS, Step};
pub use gait::Walking;
pub use graph::{Graph, Node};
pub use ids::{ActionId, id_of};
pub use inputs::{AgentInput, Detail, Event, EventKind, PoiInput, Tag, TargetId};
pub use params::{FitterParams, KernelQuery, MAX_CATCH_UP_S, Method, REFRESH_S};
pub use timing::{TimingMode, TimingParams};
