//! How long work tells its caller what it is doing: the command line shows it as progress,
//! a library user may ignore it.

/// Receives what the pipeline is doing. Every method has an empty default.
pub trait Observer: Sync {
    /// A stage or phase named `name` starts.
    fn begin(&self, _name: &str) {}
    /// What the current stage is doing now.
    fn message(&self, _message: &str) {}
    /// The current stage has done `done` of `total` units of work (shown as a bar).
    fn progress(&self, _done: u64, _total: u64) {}
    /// The current stage ended.
    fn end(&self) {}
    /// A line for the user (for example that an artifact is up to date).
    fn note(&self, _line: &str) {}
}

/// An observer that shows nothing.
#[derive(Debug, Clone, Copy, Default)]
pub struct Quiet;

impl Observer for Quiet {}
