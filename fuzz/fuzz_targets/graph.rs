//! The graph decoder and its consistency check: the input is taken as a graph payload, and
//! a valid header (magic, versions, length, checksum) is put in front of it so the payload
//! decoder is reached. A graph that loads is stepped for a few frames.
#![no_main]

mod common;

use crowdfit_runtime::build::GraphBody;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let bytes = crowdfit_artifact::with_header::<GraphBody>(data);
    common::load_and_step(&bytes);
});
