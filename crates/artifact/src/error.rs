//! The artifact crate's error: every failure names the file, what was expected and found,
//! and the command that remakes the artifact.

use std::path::PathBuf;

/// Everything that can go wrong reading or writing an artifact.
///
/// Every variant names the file; those about content say what was expected, what was
/// found, and which command remakes the file.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    #[error("{}", path.display())]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error(
        "{}: not a crowdfit {kind} artifact: expected magic {expected:?}, found {found:?}; remake it with `{remake}`",
        path.display()
    )]
    BadMagic {
        path: PathBuf,
        kind: &'static str,
        expected: String,
        found: String,
        remake: &'static str,
    },
    #[error(
        "{}: artifact header layout version {found}, this crowdfit reads version {expected}; remake it with `{remake}`",
        path.display()
    )]
    HeaderVersion {
        path: PathBuf,
        expected: u16,
        found: u16,
        remake: &'static str,
    },
    #[error(
        "{}: artifact codec id {found}, this crowdfit reads codec {expected}; remake it with `{remake}`",
        path.display()
    )]
    Codec {
        path: PathBuf,
        expected: u16,
        found: u16,
        remake: &'static str,
    },
    #[error(
        "{}: {kind} schema version {found}, this crowdfit reads {}; remake it with `{remake}`",
        path.display(),
        versions(*expected, older)
    )]
    SchemaVersion {
        path: PathBuf,
        kind: &'static str,
        expected: u32,
        /// The earlier versions it also reads (migrated on load).
        older: &'static [u32],
        found: u32,
        remake: &'static str,
    },
    #[error(
        "{}: truncated {kind} artifact: expected {expected} bytes, found {found}; remake it with `{remake}`",
        path.display()
    )]
    Truncated {
        path: PathBuf,
        kind: &'static str,
        expected: u64,
        found: u64,
        remake: &'static str,
    },
    #[error(
        "{}: {kind} artifact has trailing bytes: expected {expected} bytes, found {found}; remake it with `{remake}`",
        path.display()
    )]
    TrailingBytes {
        path: PathBuf,
        kind: &'static str,
        expected: u64,
        found: u64,
        remake: &'static str,
    },
    #[error(
        "{}: {kind} artifact checksum mismatch: header says {expected:016x}, payload hashes to {found:016x}; remake it with `{remake}`",
        path.display()
    )]
    Checksum {
        path: PathBuf,
        kind: &'static str,
        expected: u64,
        found: u64,
        remake: &'static str,
    },
    #[error(
        "{}: {kind} artifact payload of {found} bytes exceeds the read limit of {limit} bytes",
        path.display()
    )]
    TooLarge {
        path: PathBuf,
        kind: &'static str,
        limit: u64,
        found: u64,
    },
    #[error(
        "{}: {kind} artifact payload does not decode ({message}); remake it with `{remake}`",
        path.display()
    )]
    Decode {
        path: PathBuf,
        kind: &'static str,
        message: String,
        remake: &'static str,
    },
    #[error("cannot encode {kind} artifact: {message}")]
    Encode { kind: &'static str, message: String },
}

/// "exactly version 10", or "versions 8, 9 and 10" when older ones are read too.
fn versions(current: u32, older: &[u32]) -> String {
    match older {
        [] => format!("exactly version {current}"),
        _ => {
            let list: Vec<String> = older.iter().map(u32::to_string).collect();
            format!("versions {} and {current}", list.join(", "))
        }
    }
}
