//! crowdfit's lab, over the pipeline library: what measures, shows and demonstrates the
//! method rather than runs it. The pipeline never depends on this crate, so a tool that only
//! preprocesses and fits (the Python package, `crowdfit preprocess`, `crowdfit fit`) builds no
//! plotting crate.
//!
//! - [`demo`]: the main job, returning a [`demo::DemoReport`].
//! - [`matrix`]: the fidelity matrix over real and built-in scenes.
//! - [`bench`]: the scale bench (`crowdfit bench scale`).
//! - [`viewer`]: the self-contained viewer page.
//! - [`plot`], [`render`], [`chart`]: charts and map pictures (plotters, a bundled font).
//!
//! Long work reports through the pipeline's [`Observer`](crowdfit_pipeline::Observer);
//! this crate prints nothing itself.

pub mod bench;
pub mod chart;
pub mod demo;
pub mod matrix;
pub mod plot;
pub mod render;
pub mod viewer;
