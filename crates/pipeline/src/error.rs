//! The pipeline's one error type.

use std::path::PathBuf;

/// Errors of the pipeline: a stage crate's error, a file that could not be read or
/// written, or a parameter or input that makes no sense.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// An artifact could not be read or written.
    #[error(transparent)]
    Artifact(#[from] crowdfit_artifact::Error),
    /// A trajectory file could not be read or written.
    #[error(transparent)]
    Traj(#[from] crowdfit_traj::Error),
    /// Example extraction failed.
    #[error(transparent)]
    Extract(#[from] crowdfit_extract::Error),
    /// Building the maps failed.
    #[error(transparent)]
    Maps(#[from] crowdfit_maps::Error),
    /// Clustering failed.
    #[error(transparent)]
    Cluster(#[from] crowdfit_cluster::Error),
    /// The graph or the fitter refused.
    #[error(transparent)]
    Runtime(#[from] crowdfit_runtime::Error),
    /// The example-based crowd could not be made.
    #[error(transparent)]
    ExampleCrowd(#[from] crowdfit_sim::example_based::ExampleCrowdError),
    /// A file system operation failed.
    #[error("{what} {}", path.display())]
    Io {
        /// What was being done (`creating`, `writing`, ...).
        what: &'static str,
        path: PathBuf,
        source: std::io::Error,
    },
    /// A parameter out of its range or of the wrong form.
    #[error("{name}: expected {expected}, found {found}")]
    Param {
        name: String,
        expected: String,
        found: String,
    },
    /// A name that is not one of those known (an action, a behaviour rule).
    #[error("unknown {what} `{name}`; expected one of {known}")]
    Unknown {
        what: &'static str,
        name: String,
        known: String,
    },
    /// An input file that cannot be used as given.
    #[error("{}: {message}", path.display())]
    Input { path: PathBuf, message: String },
    /// A picture could not be drawn.
    #[error("drawing {}: {message}", path.display())]
    Draw { path: PathBuf, message: String },
}

impl Error {
    /// A parameter error.
    pub fn param(name: &str, expected: impl Into<String>, found: impl std::fmt::Display) -> Self {
        Self::Param {
            name: name.to_owned(),
            expected: expected.into(),
            found: found.to_string(),
        }
    }

    /// An input error about `path`.
    pub fn input(path: &std::path::Path, message: impl Into<String>) -> Self {
        Self::Input {
            path: path.to_path_buf(),
            message: message.into(),
        }
    }

    /// An I/O error while doing `what` to `path`.
    pub fn io(what: &'static str, path: &std::path::Path, source: std::io::Error) -> Self {
        Self::Io {
            what,
            path: path.to_path_buf(),
            source,
        }
    }
}

/// The pipeline's result.
pub type Result<T, E = Error> = std::result::Result<T, E>;

/// Creates a folder and its parents.
pub fn create_dir(dir: &std::path::Path) -> Result<()> {
    std::fs::create_dir_all(dir).map_err(|e| Error::io("creating", dir, e))
}
