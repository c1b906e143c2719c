//! The migration path (issue 38, item 1): the input's first byte picks schema 8 or 9, the
//! rest is taken as a graph payload of that schema behind a valid header (magic, versions,
//! length, checksum), so the old layout's decoder, the migration to the current schema and
//! the consistency check are all reached. A graph that loads is stepped for a few frames.
//! Seed it with the payloads of `fixtures/graphs/tiny-v8.bin` and `tiny-v9.bin` behind a
//! byte 0 or 1 (`just fuzz-seed-migration`).
#![no_main]

mod common;

use crowdfit_runtime::build::GraphBody;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Some((&pick, payload)) = data.split_first() else {
        return;
    };
    let version: u32 = if pick & 1 == 0 { 8 } else { 9 };
    let mut bytes = crowdfit_artifact::with_header::<GraphBody>(payload);
    bytes[8..12].copy_from_slice(&version.to_le_bytes());
    common::load_and_step(&bytes);
});
