//! What both graph targets do with bytes that load: step a fitter for a few frames.

use crowdfit_runtime::{AgentInput, Fitter, FitterParams, Graph, Vec2};

/// Loads `bytes` as a graph (with the consistency check) and, if it loads, steps two
/// walkers for 30 frames.
pub fn load_and_step(bytes: &[u8]) {
    let Ok(graph) = Graph::from_bytes(bytes) else {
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
}
