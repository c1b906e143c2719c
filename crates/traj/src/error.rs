//! The trajectory crate's error: bad input names its file and line.

use std::path::PathBuf;

/// Errors of the trajectory readers and writers. Every variant about file content names
/// the file and the 1-based line.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    #[error("{}", path.display())]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("{}: empty file: expected {expected}", path.display())]
    Empty { path: PathBuf, expected: String },
    #[error("{}:{line}: header has no `{column}` column (expected {expected}, found `{found}`)", path.display())]
    MissingColumn {
        path: PathBuf,
        line: u64,
        column: String,
        expected: String,
        found: String,
    },
    #[error("{}:{line}: column `{column}`: expected {expected}, found `{found}`", path.display())]
    BadValue {
        path: PathBuf,
        line: u64,
        column: String,
        expected: String,
        found: String,
    },
    #[error("{}:{line}: unknown kind `{found}` (expected `person` or `poi`)", path.display())]
    UnknownKind {
        path: PathBuf,
        line: u64,
        found: String,
    },
    #[error("{}:{line}: duplicate row for id `{id}` at frame {frame} (first at line {first_line})", path.display())]
    DuplicateRow {
        path: PathBuf,
        line: u64,
        id: String,
        frame: i64,
        first_line: u64,
    },
    #[error("{}:{line}: POI `{id}` has several positions (first at line {first_line}); a POI has one row", path.display())]
    PoiMoved {
        path: PathBuf,
        line: u64,
        id: String,
        first_line: u64,
    },
    #[error("{}:{line}: id `{id}` is a {now} here but a {before} at line {first_line}", path.display())]
    KindChanged {
        path: PathBuf,
        line: u64,
        id: String,
        now: &'static str,
        before: &'static str,
        first_line: u64,
    },
    #[error("{}:{line}: {message}", path.display())]
    Malformed {
        path: PathBuf,
        line: u64,
        message: String,
    },
    #[error("{}: {message}", path.display())]
    Invalid { path: PathBuf, message: String },
    /// Writing CSV text failed (no file involved yet).
    #[error("could not write CSV: {message}")]
    Encode { message: String },
    #[error(transparent)]
    Artifact(#[from] crowdfit_artifact::Error),
}
