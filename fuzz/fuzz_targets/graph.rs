//! The graph decoder and its consistency check: the input is taken as a graph payload, and
//! a valid header (magic, versions, length, checksum) is put in front of it so the payload
//! decoder is reached. A graph that loads is stepped for a few frames.
#![no_main]

use crowdfit_runtime::build::GraphBody;
use crowdfit_runtime::{AgentInput, Fitter, FitterParams, Graph, Vec2};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let bytes = crowdfit_artifact::with_header::<GraphBody>(data);
    let Ok(graph) = Graph::from_bytes(&bytes) else {
        return;
    };
    let Ok(mut fitter) = Fitter::new(graph, FitterParams::default()) else {
        return;
    };
    for f in 0..30 {
        let agents = [
            AgentInput {
                id: 1,
                pos: Vec2::new(0.05 * f as f64, 0.0),
                heading: None,
            },
            AgentInput {
                id: 2,
                pos: Vec2::new(0.05 * f as f64, 0.8),
                heading: None,
            },
        ];
        let _ = fitter.step(f, &agents, &[]);
    }
});
