//! The pipeline library: provenance covers every parameter, and the stages run make-style.

mod closed_loop;
mod fidelity;
mod property;
mod provenance;
mod query;
mod snapshot;
