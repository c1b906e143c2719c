//! Deterministic generators of annotated scenes and of crowds to fit behaviours to.
//!
//! - [`storefront`]: the built-in annotated scene, a synthetic stand-in for the paper's
//!   department-store video, tagged by a documented behaviour model that acts as a human
//!   annotator would (`docs/storefront.md`).
//! - [`flock`]: one large group walking together (Reynolds 1987 boids plus goal seeking).
//! - [`rules`]: individuals crossing in both directions (Helbing & Molnár 1995 social forces).
//!
//! Every generator is a pure function of its parameters and seed and returns a
//! [`crowdfit_traj::Scene`] (write it with the traj crate's CSV writer). All share one
//! world: a sidewalk in front of a shop window with four window POIs ([`World`]).
//!
//! This crate knows scenes only; it must not know about examples, maps or graphs.

mod annotate;
pub mod flock;
mod rng;
pub mod rules;
mod steer;
pub mod storefront;
mod world;

pub use rng::Rng;
pub use steer::separate;
pub use world::World;
