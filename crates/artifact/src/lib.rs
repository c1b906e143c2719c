//! Versioned artifact files: the one codec every crowdfit stage writes and reads.
//!
//! An artifact is a fixed 32-byte little-endian header written by hand, followed by a
//! bincode payload. The header carries a magic per artifact kind, the header layout
//! version, the codec id, the schema version (an exact match is required), the payload
//! length and a checksum of the payload. The payload starts with the [`Provenance`]: the
//! parameters and input digests that made it, so a stage can tell whether it is up to date
//! without recomputing.
//!
//! This crate knows nothing of scenes, examples or graphs: each stage crate defines its own
//! plain-data body type and an [`ArtifactKind`] for it. bincode is used only here, so the
//! codec can be swapped without touching any stage.

mod codec;
mod digest;
mod error;
mod fsio;

pub use codec::{
    ARTIFACT_KINDS, Artifact, ArtifactKind, Body, CODEC_BINCODE2_STANDARD, DEFAULT_SIZE_LIMIT,
    HEADER_LAYOUT_VERSION, HEADER_LEN, Header, Provenance, decode, decode_upgrading,
    decode_versioned, digest_of, encode, read, read_header, read_provenance, read_upgrading,
    read_versioned, read_with_limit, with_header, write,
};
pub use digest::{Digest, digest_bytes, digest_file};
pub use error::Error;
pub use fsio::{
    Destination, destination, process_alive, remove_stale_temps, temp_path, write_atomic,
    write_special,
};

/// The crowdfit version recorded in every artifact's provenance.
pub const CROWDFIT_VERSION: &str = env!("CARGO_PKG_VERSION");
