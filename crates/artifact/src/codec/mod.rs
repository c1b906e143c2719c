//! The header and the bincode payload codec.
//!
//! Header layout, version 1 (32 bytes, little-endian):
//!
//! | offset | size | field |
//! |---|---|---|
//! | 0 | 4 | magic, one per artifact kind (ASCII) |
//! | 4 | 2 | header layout version (1) |
//! | 6 | 2 | codec id (1 = bincode 2.0.1, standard config) |
//! | 8 | 4 | schema version of the payload (exact match required, or one of the kind's `Body::READS_OLDER`) |
//! | 12 | 8 | payload length in bytes |
//! | 20 | 8 | FNV-1a 64 checksum of the payload |
//! | 28 | 4 | reserved, zero |

use std::path::Path;

use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};

use crate::digest::digest_bytes;
use crate::{CROWDFIT_VERSION, Digest, Error, write_atomic};

/// Size of the fixed header in bytes.
pub const HEADER_LEN: usize = 32;
/// The header layout this crate writes and reads.
pub const HEADER_LAYOUT_VERSION: u16 = 1;
/// Codec id for bincode 2.0.1 with its standard configuration (varint, little-endian).
pub const CODEC_BINCODE2_STANDARD: u16 = 1;
/// Payloads larger than this are refused unless [`read_with_limit`] says otherwise.
pub const DEFAULT_SIZE_LIMIT: u64 = 2 << 30;

/// Kinds known to the workspace, for tools that inspect any artifact: (magic, name).
pub const ARTIFACT_KINDS: &[([u8; 4], &str)] = &[
    (*b"CFSC", "scene"),
    (*b"CFEX", "examples"),
    (*b"CFMP", "maps"),
    (*b"CFCL", "clusters"),
    (*b"CFGR", "graph"),
];

/// What identifies one kind of artifact on disk.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ArtifactKind {
    /// Four ASCII bytes at the start of the file.
    pub magic: [u8; 4],
    /// Human name, used in messages.
    pub name: &'static str,
    /// Schema version of the payload; a reader accepts only this exact version.
    pub schema_version: u32,
    /// The command that remakes a file of this kind, quoted in error messages.
    pub remake: &'static str,
}

/// A payload type that can be stored as an artifact.
pub trait Body: Serialize + DeserializeOwned {
    /// The kind this body is stored as.
    const KIND: ArtifactKind;
    /// Earlier schema versions whose payloads decode into this type unchanged, for
    /// [`decode_versioned`]: the caller then migrates what the version changed. Empty (the
    /// default): only [`ArtifactKind::schema_version`] is read.
    const READS_OLDER: &'static [u32] = &[];
}

/// Where an artifact came from: the stage, its parameters and the digests of its inputs.
///
/// Two provenances are equal exactly when rerunning the stage would reproduce the artifact,
/// which is how a stage decides it is up to date.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Provenance {
    /// crowdfit version that wrote the artifact.
    pub crowdfit_version: String,
    /// Stage name, e.g. `extract`.
    pub stage: String,
    /// Parameters as (name, value) pairs, in a fixed order.
    pub params: Vec<(String, String)>,
    /// Inputs as (name, digest) pairs, in a fixed order.
    pub inputs: Vec<(String, Digest)>,
}

impl Provenance {
    /// A provenance for `stage` of the running crowdfit version.
    pub fn new(stage: &str) -> Self {
        Self {
            crowdfit_version: CROWDFIT_VERSION.to_owned(),
            stage: stage.to_owned(),
            params: Vec::new(),
            inputs: Vec::new(),
        }
    }

    /// Adds a parameter (its `Display` form is recorded).
    pub fn param(mut self, name: &str, value: impl std::fmt::Display) -> Self {
        self.params.push((name.to_owned(), value.to_string()));
        self
    }

    /// Adds an input digest.
    pub fn input(mut self, name: &str, digest: Digest) -> Self {
        self.inputs.push((name.to_owned(), digest));
        self
    }
}

/// A payload with its provenance.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Artifact<T> {
    pub provenance: Provenance,
    pub body: T,
}

/// The decoded fixed header of an artifact file.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Header {
    pub magic: [u8; 4],
    pub header_version: u16,
    pub codec_id: u16,
    pub schema_version: u32,
    pub payload_len: u64,
    pub checksum: u64,
}

impl Header {
    /// The header bytes, little-endian.
    pub fn to_bytes(&self) -> [u8; HEADER_LEN] {
        let mut b = [0u8; HEADER_LEN];
        b[0..4].copy_from_slice(&self.magic);
        b[4..6].copy_from_slice(&self.header_version.to_le_bytes());
        b[6..8].copy_from_slice(&self.codec_id.to_le_bytes());
        b[8..12].copy_from_slice(&self.schema_version.to_le_bytes());
        b[12..20].copy_from_slice(&self.payload_len.to_le_bytes());
        b[20..28].copy_from_slice(&self.checksum.to_le_bytes());
        b
    }

    /// Parses a header from exactly [`HEADER_LEN`] bytes.
    pub fn from_bytes(b: &[u8; HEADER_LEN]) -> Self {
        let u16_at = |i: usize| u16::from_le_bytes([b[i], b[i + 1]]);
        let u32_at = |i: usize| u32::from_le_bytes([b[i], b[i + 1], b[i + 2], b[i + 3]]);
        let u64_at = |i: usize| {
            let mut a = [0u8; 8];
            a.copy_from_slice(&b[i..i + 8]);
            u64::from_le_bytes(a)
        };
        Self {
            magic: [b[0], b[1], b[2], b[3]],
            header_version: u16_at(4),
            codec_id: u16_at(6),
            schema_version: u32_at(8),
            payload_len: u64_at(12),
            checksum: u64_at(20),
        }
    }

    /// The kind name for this header's magic, if it is one of the workspace's kinds.
    pub fn kind_name(&self) -> Option<&'static str> {
        ARTIFACT_KINDS
            .iter()
            .find(|(m, _)| *m == self.magic)
            .map(|(_, n)| *n)
    }
}

fn bincode_config() -> impl bincode::config::Config {
    bincode::config::standard().with_limit::<{ DEFAULT_SIZE_LIMIT as usize }>()
}

/// Encodes an artifact into its file bytes (header + payload).
pub fn encode<T: Body>(artifact: &Artifact<T>) -> Result<Vec<u8>, Error> {
    let payload =
        bincode::serde::encode_to_vec(artifact, bincode::config::standard()).map_err(|e| {
            Error::Encode {
                kind: T::KIND.name,
                message: e.to_string(),
            }
        })?;
    // What a reader refuses is not written either.
    if payload.len() as u64 > DEFAULT_SIZE_LIMIT {
        return Err(Error::Encode {
            kind: T::KIND.name,
            message: format!(
                "the payload is {} bytes; readers accept at most {DEFAULT_SIZE_LIMIT}",
                payload.len()
            ),
        });
    }
    Ok(with_header::<T>(&payload))
}

/// File bytes for an already encoded payload of kind `T`: the header (with its length and
/// checksum) in front. Fuzzers use it to reach the payload decoder with any bytes.
pub fn with_header<T: Body>(payload: &[u8]) -> Vec<u8> {
    let header = Header {
        magic: T::KIND.magic,
        header_version: HEADER_LAYOUT_VERSION,
        codec_id: CODEC_BINCODE2_STANDARD,
        schema_version: T::KIND.schema_version,
        payload_len: payload.len() as u64,
        checksum: digest_bytes(payload),
    };
    let mut out = Vec::with_capacity(HEADER_LEN + payload.len());
    out.extend_from_slice(&header.to_bytes());
    out.extend_from_slice(payload);
    out
}

/// Checks the header and returns the verified payload slice.
fn checked_payload<'a, T: Body>(
    path: &Path,
    bytes: &'a [u8],
    limit: u64,
) -> Result<(Header, &'a [u8]), Error> {
    checked_payload_of::<T>(path, bytes, limit, &[])
}

/// [`checked_payload`], accepting also the schema versions in `older`.
fn checked_payload_of<'a, T: Body>(
    path: &Path,
    bytes: &'a [u8],
    limit: u64,
    older: &'static [u32],
) -> Result<(Header, &'a [u8]), Error> {
    let kind = T::KIND;
    let found_len = bytes.len() as u64;
    if bytes.len() < 4 || bytes[0..4] != kind.magic {
        return Err(Error::BadMagic {
            path: path.to_path_buf(),
            kind: kind.name,
            expected: String::from_utf8_lossy(&kind.magic).into_owned(),
            found: String::from_utf8_lossy(&bytes[..bytes.len().min(4)]).into_owned(),
            remake: kind.remake,
        });
    }
    let Some(head) = bytes.first_chunk::<HEADER_LEN>() else {
        return Err(Error::Truncated {
            path: path.to_path_buf(),
            kind: kind.name,
            expected: HEADER_LEN as u64,
            found: found_len,
            remake: kind.remake,
        });
    };
    let header = Header::from_bytes(head);
    if head[28..32] != [0; 4] {
        return Err(Error::Decode {
            path: path.to_path_buf(),
            kind: kind.name,
            message: format!(
                "header bytes 28..32 are reserved and must be zero, found {:?}",
                &head[28..32]
            ),
            remake: kind.remake,
        });
    }
    if header.header_version != HEADER_LAYOUT_VERSION {
        return Err(Error::HeaderVersion {
            path: path.to_path_buf(),
            expected: HEADER_LAYOUT_VERSION,
            found: header.header_version,
            remake: kind.remake,
        });
    }
    if header.codec_id != CODEC_BINCODE2_STANDARD {
        return Err(Error::Codec {
            path: path.to_path_buf(),
            expected: CODEC_BINCODE2_STANDARD,
            found: header.codec_id,
            remake: kind.remake,
        });
    }
    if header.schema_version != kind.schema_version && !older.contains(&header.schema_version) {
        return Err(Error::SchemaVersion {
            path: path.to_path_buf(),
            kind: kind.name,
            expected: kind.schema_version,
            older,
            found: header.schema_version,
            remake: kind.remake,
        });
    }
    if header.payload_len > limit {
        return Err(Error::TooLarge {
            path: path.to_path_buf(),
            kind: kind.name,
            limit,
            found: header.payload_len,
        });
    }
    let expected_len = HEADER_LEN as u64 + header.payload_len;
    if found_len < expected_len {
        return Err(Error::Truncated {
            path: path.to_path_buf(),
            kind: kind.name,
            expected: expected_len,
            found: found_len,
            remake: kind.remake,
        });
    }
    if found_len > expected_len {
        return Err(Error::TrailingBytes {
            path: path.to_path_buf(),
            kind: kind.name,
            expected: expected_len,
            found: found_len,
            remake: kind.remake,
        });
    }
    let payload = &bytes[HEADER_LEN..];
    let sum = digest_bytes(payload);
    if sum != header.checksum {
        return Err(Error::Checksum {
            path: path.to_path_buf(),
            kind: kind.name,
            expected: header.checksum,
            found: sum,
            remake: kind.remake,
        });
    }
    Ok((header, payload))
}

/// The digest of a value's payload encoding (what identifies, say, the graph a fitter
/// snapshot was taken against).
pub fn digest_of<T: Serialize>(value: &T) -> Result<Digest, Error> {
    let bytes = bincode::serde::encode_to_vec(value, bincode::config::standard()).map_err(|e| {
        Error::Encode {
            kind: "value",
            message: e.to_string(),
        }
    })?;
    Ok(digest_bytes(&bytes))
}

/// Decodes file bytes; `path` only names the source in errors.
pub fn decode<T: Body>(path: &Path, bytes: &[u8], limit: u64) -> Result<Artifact<T>, Error> {
    let (_, payload) = checked_payload::<T>(path, bytes, limit)?;
    decode_payload(path, payload)
}

/// [`decode`] that also accepts the earlier schema versions of [`Body::READS_OLDER`];
/// returns the artifact and the version it was written with, so the caller can migrate.
pub fn decode_versioned<T: Body>(
    path: &Path,
    bytes: &[u8],
    limit: u64,
) -> Result<(Artifact<T>, u32), Error> {
    let (header, payload) = checked_payload_of::<T>(path, bytes, limit, T::READS_OLDER)?;
    Ok((decode_payload(path, payload)?, header.schema_version))
}

/// [`read`] through [`decode_versioned`].
pub fn read_versioned<T: Body>(path: &Path) -> Result<(Artifact<T>, u32), Error> {
    let bytes = read_bytes_of::<T>(path, DEFAULT_SIZE_LIMIT, T::READS_OLDER)?;
    decode_versioned(path, &bytes, DEFAULT_SIZE_LIMIT)
}

/// [`decode_versioned`] for a kind whose older versions have another layout: a payload of
/// a version in [`Body::READS_OLDER`] decodes as `Artifact<O>` (the old layout) and
/// `upgrade` brings its body up to `T`; the current version decodes as `T`.
pub fn decode_upgrading<T: Body, O: DeserializeOwned>(
    path: &Path,
    bytes: &[u8],
    limit: u64,
    upgrade: impl FnOnce(O, u32) -> T,
) -> Result<(Artifact<T>, u32), Error> {
    let (header, payload) = checked_payload_of::<T>(path, bytes, limit, T::READS_OLDER)?;
    let version = header.schema_version;
    if version == T::KIND.schema_version {
        return Ok((decode_payload(path, payload)?, version));
    }
    let old: Artifact<O> = decode_payload_as::<T, O>(path, payload)?;
    Ok((
        Artifact {
            provenance: old.provenance,
            body: upgrade(old.body, version),
        },
        version,
    ))
}

/// [`read`] through [`decode_upgrading`].
pub fn read_upgrading<T: Body, O: DeserializeOwned>(
    path: &Path,
    upgrade: impl FnOnce(O, u32) -> T,
) -> Result<(Artifact<T>, u32), Error> {
    let bytes = read_bytes_of::<T>(path, DEFAULT_SIZE_LIMIT, T::READS_OLDER)?;
    decode_upgrading(path, &bytes, DEFAULT_SIZE_LIMIT, upgrade)
}

fn decode_payload<T: Body>(path: &Path, payload: &[u8]) -> Result<Artifact<T>, Error> {
    decode_payload_as::<T, T>(path, payload)
}

/// Decodes a payload of kind `T` as `Artifact<O>` (`O` is `T`, or an older layout of it).
fn decode_payload_as<T: Body, O: DeserializeOwned>(
    path: &Path,
    payload: &[u8],
) -> Result<Artifact<O>, Error> {
    let kind = T::KIND;
    let decode_err = |message: String| Error::Decode {
        path: path.to_path_buf(),
        kind: kind.name,
        message,
        remake: kind.remake,
    };
    let (artifact, used): (Artifact<O>, usize) =
        bincode::serde::decode_from_slice(payload, bincode_config())
            .map_err(|e| decode_err(e.to_string()))?;
    if used != payload.len() {
        return Err(decode_err(format!(
            "payload decoded from {used} of its {} bytes",
            payload.len()
        )));
    }
    Ok(artifact)
}

/// Writes an artifact atomically (temporary file, then rename). Returns its payload
/// checksum, which later stages record as this artifact's digest.
pub fn write<T: Body>(path: &Path, artifact: &Artifact<T>) -> Result<Digest, Error> {
    let bytes = encode(artifact)?;
    let head = bytes
        .first_chunk::<HEADER_LEN>()
        .map(Header::from_bytes)
        .map(|h| h.checksum)
        .unwrap_or_default();
    write_atomic(path, &bytes)?;
    Ok(head)
}

/// The bytes of an artifact of kind `T`: the header first, checked (magic, versions, the
/// size limit), then exactly its payload and one byte more (so trailing bytes show).
/// `/dev/zero` or a huge sparse file is refused at its header, never read whole.
fn read_bytes<T: Body>(path: &Path, limit: u64) -> Result<Vec<u8>, Error> {
    read_bytes_of::<T>(path, limit, &[])
}

/// [`read_bytes`], accepting also the schema versions in `older`.
fn read_bytes_of<T: Body>(
    path: &Path,
    limit: u64,
    older: &'static [u32],
) -> Result<Vec<u8>, Error> {
    use std::io::Read;
    let io = |source| Error::Io {
        path: path.to_path_buf(),
        source,
    };
    let mut file = std::fs::File::open(path).map_err(io)?;
    let mut bytes = Vec::with_capacity(HEADER_LEN);
    (&mut file)
        .take(HEADER_LEN as u64)
        .read_to_end(&mut bytes)
        .map_err(io)?;
    if bytes.len() == HEADER_LEN {
        match checked_payload_of::<T>(path, &bytes, limit, older) {
            Err(Error::Truncated { .. }) | Ok(_) => {}
            Err(e) => return Err(e),
        }
        let head: [u8; HEADER_LEN] = bytes[..HEADER_LEN].try_into().unwrap_or([0; HEADER_LEN]);
        let len = Header::from_bytes(&head).payload_len;
        file.take(len.saturating_add(1))
            .read_to_end(&mut bytes)
            .map_err(io)?;
    }
    Ok(bytes)
}

/// Reads and fully verifies an artifact with the default size limit.
pub fn read<T: Body>(path: &Path) -> Result<Artifact<T>, Error> {
    read_with_limit(path, DEFAULT_SIZE_LIMIT)
}

/// Reads and fully verifies an artifact whose payload may be at most `limit` bytes.
pub fn read_with_limit<T: Body>(path: &Path, limit: u64) -> Result<Artifact<T>, Error> {
    let bytes = read_bytes::<T>(path, limit)?;
    decode(path, &bytes, limit)
}

/// Reads only the header of any artifact, whatever its kind. The returned header is not
/// validated beyond its length.
pub fn read_header(path: &Path) -> Result<Header, Error> {
    use std::io::Read;
    let mut file = std::fs::File::open(path).map_err(|source| Error::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let mut head = [0u8; HEADER_LEN];
    let mut got = 0;
    while got < HEADER_LEN {
        let n = file.read(&mut head[got..]).map_err(|source| Error::Io {
            path: path.to_path_buf(),
            source,
        })?;
        if n == 0 {
            return Err(Error::Truncated {
                path: path.to_path_buf(),
                kind: "any",
                expected: HEADER_LEN as u64,
                found: got as u64,
                remake: "the command that made it",
            });
        }
        got += n;
    }
    Ok(Header::from_bytes(&head))
}

/// Reads the verified provenance of an artifact of kind `T` without decoding its body.
/// Used by stages to decide whether an existing output is up to date.
pub fn read_provenance<T: Body>(path: &Path) -> Result<(Header, Provenance), Error> {
    let bytes = read_bytes::<T>(path, DEFAULT_SIZE_LIMIT)?;
    let (header, payload) = checked_payload::<T>(path, &bytes, DEFAULT_SIZE_LIMIT)?;
    let (prov, _): (Provenance, usize) =
        bincode::serde::decode_from_slice(payload, bincode_config()).map_err(|e| {
            Error::Decode {
                path: path.to_path_buf(),
                kind: T::KIND.name,
                message: e.to_string(),
                remake: T::KIND.remake,
            }
        })?;
    Ok((header, prov))
}

#[cfg(test)]
mod tests;
