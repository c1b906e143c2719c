//! The crate's errors: [`Error`], and [`InputError`] for a step's input.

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
    Artifact(#[from] crate::ArtifactError),
    /// A fitter snapshot that cannot be restored here ([`crate::Fitter::restore`]).
    #[error("cannot restore the fitter snapshot: {0}")]
    Snapshot(String),
}

/// What is wrong with a step's input ([`Error::Input`]).
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum InputError {
    /// [`crate::Fitter::step`] with a frame not after the last one stepped.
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
    /// [`crate::Fitter::step_at`] with a time before the last call's.
    #[error("time {} s is before the last call's, {} s", secs(time), secs(last))]
    TimeBackwards {
        /// The last call's time.
        last: f64,
        /// The time given.
        time: f64,
    },
    /// A time that is not finite (or beyond 2^53 graph frames).
    #[error(
        "time {} s is not a usable clock value (finite, within ±2^53 graph frames)",
        secs(.0)
    )]
    BadTime(f64),
    /// [`crate::Fitter::advance`] with a step that is negative or not finite.
    #[error(
        "time step {} s must be finite, >= 0, and keep the clock within ±2^53 graph frames",
        secs(.0)
    )]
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

/// Seconds as a message shows them: as written below 10^9 s, else in scientific notation
/// (a step of 1e308 s printed 309 digits).
fn secs(t: &f64) -> String {
    if t.is_finite() && t.abs() >= 1e9 {
        format!("{t:e}")
    } else {
        format!("{t}")
    }
}
