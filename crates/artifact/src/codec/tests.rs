//! Tests of the header layout, the checks on read and the round trip.

use super::*;
use std::path::PathBuf;

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
struct Demo {
    values: Vec<u32>,
    name: String,
}

impl Body for Demo {
    const KIND: ArtifactKind = ArtifactKind {
        magic: *b"CFDM",
        name: "demo",
        schema_version: 7,
        remake: "crowdfit demo-remake",
    };
}

fn sample() -> Artifact<Demo> {
    Artifact {
        provenance: Provenance::new("demo")
            .param("k", 3)
            .input("in.csv", 0xabcd),
        body: Demo {
            values: vec![1, 2, 300],
            name: "x".into(),
        },
    }
}

fn path() -> PathBuf {
    PathBuf::from("demo.bin")
}

#[test]
fn header_bytes_are_pinned() {
    let mut a = sample();
    a.provenance.crowdfit_version = "0.0.0".into();
    let bytes = encode(&a).unwrap();
    let hex: String = bytes.iter().map(|b| format!("{b:02x}")).collect();
    // magic "CFDM", layout 1, codec 1, schema 7, payload length 35, checksum, reserved 0;
    // then the bincode payload. A deliberate format change updates this one string.
    let expected = [
        "4346444d",
        "0100",
        "0100",
        "07000000",
        "2300000000000000",
        PINNED_SUM,
        "00000000",
        PINNED_PAYLOAD,
    ]
    .concat();
    assert_eq!(hex, expected);
}

const PINNED_SUM: &str = "20cdae6f07ee147b";
const PINNED_PAYLOAD: &str =
    "05302e302e300464656d6f01016b01330106696e2e637376fbcdab030102fb2c010178";

#[test]
fn round_trip() {
    let a = sample();
    let bytes = encode(&a).unwrap();
    let b: Artifact<Demo> = decode(&path(), &bytes, DEFAULT_SIZE_LIMIT).unwrap();
    assert_eq!(a.body, b.body);
    assert_eq!(a.provenance, b.provenance);
}

fn err_of(bytes: &[u8]) -> String {
    decode::<Demo>(&path(), bytes, DEFAULT_SIZE_LIMIT)
        .unwrap_err()
        .to_string()
}

#[test]
fn wrong_magic_is_named() {
    let mut bytes = encode(&sample()).unwrap();
    bytes[0..4].copy_from_slice(b"XXXX");
    let e = err_of(&bytes);
    assert!(e.contains("demo.bin"), "{e}");
    assert!(e.contains("expected magic \"CFDM\", found \"XXXX\""), "{e}");
    assert!(e.contains("crowdfit demo-remake"), "{e}");
}

#[test]
fn other_schema_version_is_refused() {
    let mut bytes = encode(&sample()).unwrap();
    bytes[8..12].copy_from_slice(&8u32.to_le_bytes());
    let e = err_of(&bytes);
    assert!(e.contains("schema version 8"), "{e}");
    assert!(e.contains("exactly version 7"), "{e}");
}

#[test]
fn other_header_layout_is_refused() {
    let mut bytes = encode(&sample()).unwrap();
    bytes[4..6].copy_from_slice(&2u16.to_le_bytes());
    let e = err_of(&bytes);
    assert!(e.contains("header layout version 2"), "{e}");
}

#[test]
fn other_codec_is_refused() {
    let mut bytes = encode(&sample()).unwrap();
    bytes[6..8].copy_from_slice(&9u16.to_le_bytes());
    assert!(err_of(&bytes).contains("codec id 9"));
}

#[test]
fn truncation_is_detected() {
    let bytes = encode(&sample()).unwrap();
    let e = err_of(&bytes[..bytes.len() - 3]);
    assert!(e.contains("truncated"), "{e}");
    assert!(
        e.contains(&format!("expected {} bytes", bytes.len())),
        "{e}"
    );
    // Truncated inside the header.
    let e = err_of(&bytes[..10]);
    assert!(e.contains("truncated") && e.contains("found 10"), "{e}");
}

#[test]
fn trailing_bytes_are_detected() {
    let mut bytes = encode(&sample()).unwrap();
    bytes.push(0);
    let e = err_of(&bytes);
    assert!(e.contains("trailing bytes"), "{e}");
}

#[test]
fn wrong_length_field_is_detected() {
    let mut bytes = encode(&sample()).unwrap();
    let len = (bytes.len() - HEADER_LEN) as u64;
    bytes[12..20].copy_from_slice(&(len - 1).to_le_bytes());
    assert!(err_of(&bytes).contains("trailing bytes"));
    bytes[12..20].copy_from_slice(&(len + 1).to_le_bytes());
    assert!(err_of(&bytes).contains("truncated"));
}

#[test]
fn flipped_payload_byte_fails_checksum() {
    let mut bytes = encode(&sample()).unwrap();
    let last = bytes.len() - 1;
    bytes[last] ^= 0x40;
    let e = err_of(&bytes);
    assert!(e.contains("checksum mismatch"), "{e}");
}

#[test]
fn size_limit_is_enforced() {
    let bytes = encode(&sample()).unwrap();
    let e = decode::<Demo>(&path(), &bytes, 8).unwrap_err().to_string();
    assert!(e.contains("exceeds the read limit of 8 bytes"), "{e}");
}

#[test]
fn garbage_payload_with_valid_checksum_is_an_error() {
    let mut bytes = encode(&sample()).unwrap();
    // Claim an enormous vector length inside the payload, then fix the checksum.
    let payload = &mut bytes[HEADER_LEN..];
    for b in payload.iter_mut().skip(6).take(8) {
        *b = 0xff;
    }
    let sum = digest_bytes(&bytes[HEADER_LEN..]);
    bytes[20..28].copy_from_slice(&sum.to_le_bytes());
    let e = err_of(&bytes);
    assert!(e.contains("does not decode"), "{e}");
}

#[test]
fn provenance_reads_without_body_and_file_round_trips() {
    let dir = std::env::temp_dir().join(format!("crowdfit-codec-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join("a.bin");
    let digest = write(&p, &sample()).unwrap();
    let (header, prov) = read_provenance::<Demo>(&p).unwrap();
    assert_eq!(header.checksum, digest);
    assert_eq!(prov, sample().provenance);
    assert_eq!(read_header(&p).unwrap(), header);
    let back: Artifact<Demo> = read(&p).unwrap();
    assert_eq!(back.body, sample().body);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_nonzero_reserved_header_field_is_an_error() {
    let mut bytes = encode(&sample()).unwrap();
    bytes[30] = 7;
    let e = err_of(&bytes);
    assert!(e.contains("reserved and must be zero"), "{e}");
}
