//! Deterministic generators of annotated scenes and of crowds to fit behaviours to.
//!
//! - [`storefront`]: the built-in annotated scene, a synthetic stand-in for the paper's
//!   department-store video, tagged by a documented behaviour model that acts as a human
//!   annotator would (`docs/storefront.md`).
//! - [`corridor`]: an annotated corridor whose actions change walking (phoning slows,
//!   half the waits stand), the training input of the closed loop.
//! - [`flock`]: one large group walking together (Reynolds 1987 boids plus goal seeking).
//! - [`rules`]: individuals crossing in both directions (Helbing & Molnár 1995 social forces).
//! - [`orca`]: the same crossing crowd with ORCA collision avoidance (van den Berg et al.
//!   2011) through the `dodgy_2d` crate, steppable live ([`orca::OrcaCrowd`]).
//! - [`example_based`] (feature `example-based`): agents steering by the most similar
//!   stored example of annotated scenes (Lerner, Chrysanthou and Lischinski 2007), with the
//!   fitter's own configurations and similarity.
//!
//! Every generator is a pure function of its parameters and seed and returns a
//! [`crowdfit_traj::Scene`] (write it with the traj crate's CSV writer). All share one
//! world: a sidewalk in front of a shop window with four window POIs ([`World`]).
//!
//! This crate knows scenes; only the example-based crowd knows examples and similarity
//! (and only behind its feature). It must not know about maps or graphs.

mod annotate;
pub mod conventions;
pub mod corridor;
#[cfg(feature = "example-based")]
pub mod example_based;
pub mod flock;
pub mod orca;
pub mod plaza;
mod rng;
pub mod rules;
mod steer;
pub mod storefront;
mod tagging;
mod world;

pub use rng::Rng;
pub use steer::separate;
pub use world::World;
