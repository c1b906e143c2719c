//! The migration path is checked as strictly as the current one: a graph of schema 8 or 9
//! with a valid checksum but inconsistent parts is refused with an error, never a panic
//! (issue 38: a schema-7 graph with three bytes set to `FB FF FF` panicked in the box
//! tree's rebuild before its parts were checked).

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::PathBuf;

use crowdfit_artifact::{HEADER_LEN, digest_bytes};
use crowdfit_runtime::Graph;

fn fixture(name: &str) -> Vec<u8> {
    std::fs::read(
        PathBuf::from(env!("CARGO_MANIFEST_DIR"))
            .join("../../fixtures/graphs")
            .join(name),
    )
    .unwrap()
}

/// `bytes` with `patch` written at payload offset `at` and the checksum made valid again.
fn patched(bytes: &[u8], at: usize, patch: &[u8]) -> Vec<u8> {
    let mut b = bytes.to_vec();
    let end = (HEADER_LEN + at + patch.len()).min(b.len());
    b[HEADER_LEN + at..end].copy_from_slice(&patch[..end - HEADER_LEN - at]);
    let sum = digest_bytes(&b[HEADER_LEN..]);
    b[20..28].copy_from_slice(&sum.to_le_bytes());
    b
}

/// Loads every patched copy; returns the offsets that panicked.
fn panics(name: &str, patch: &[u8], stride: usize) -> Vec<usize> {
    let bytes = fixture(name);
    let mut bad = Vec::new();
    // Offsets that panicked before the fix (representatives' lengths in tiny-v8.bin),
    // tried whatever the stride.
    let known = [12021, 12358, 14088, 14701, 14967];
    let hook = std::panic::take_hook();
    std::panic::set_hook(Box::new(|_| {}));
    let swept = (0..bytes.len() - HEADER_LEN).step_by(stride.max(1));
    for at in known.into_iter().chain(swept) {
        let b = patched(&bytes, at, patch);
        if catch_unwind(AssertUnwindSafe(|| Graph::from_bytes(&b))).is_err() {
            bad.push(at);
        }
    }
    std::panic::set_hook(hook);
    bad
}

#[test]
fn a_migrated_graph_whose_parts_disagree_is_an_error_not_a_panic() {
    // Every 97th payload offset in the suite (a few seconds); `CROWDFIT_MIGRATION_STRIDE=1`
    // tries them all (docs/reliability.md records that run).
    let stride: usize = std::env::var("CROWDFIT_MIGRATION_STRIDE")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(97);
    for name in ["tiny-v8.bin", "tiny-v9.bin"] {
        for patch in [&[0xFB, 0xFF, 0xFF][..], &[0xFF; 1], &[0x00; 1]] {
            let bad = panics(name, patch, stride);
            assert!(
                bad.is_empty(),
                "{name}, {patch:02X?}: panicked at payload offsets {bad:?}"
            );
        }
    }
}
