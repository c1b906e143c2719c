//! A minimal game loop: load a graph, move a few agents, print their tags. Its only
//! crowdfit dependency is `crowdfit_runtime` (`tools/game-loop` builds it as a crate of its
//! own, outside the workspace, to prove that).
//!
//!     cargo run --release -p crowdfit_runtime --example game_loop -- out/demo/graph/graph.bin

use std::sync::Arc;

use crowdfit_runtime::{AgentInput, Fitter, FitterParams, Graph, PoiInput, TargetId, Vec2};

/// Runs the loop on the graph named by the first argument.
pub fn main() -> Result<(), Box<dyn std::error::Error>> {
    let Some(path) = std::env::args().nth(1) else {
        eprintln!("usage: game_loop GRAPH.bin   (make one with `crowdfit demo --out out/demo`)");
        std::process::exit(2);
    };
    // A game would read the bytes from its packed assets.
    // One graph serves every fitter of the game: share it.
    let graph = Arc::new(Graph::from_bytes(&std::fs::read(&path)?)?);
    let mut fitter = Fitter::new(graph.clone(), FitterParams::default().with_seed(7))?;
    // Two friends walking east side by side, a stranger walking west, a shop window.
    let window = [PoiInput {
        id: 100,
        pos: Vec2::new(10.0, 4.0),
    }];
    let mut last = std::collections::HashMap::new();
    for frame in 0..500i64 {
        let t = frame as f64 / 25.0;
        let agents = [
            AgentInput {
                id: 1,
                pos: Vec2::new(1.3 * t, 2.0),
                heading: None,
            },
            AgentInput {
                id: 2,
                pos: Vec2::new(1.3 * t, 2.75),
                heading: None,
            },
            AgentInput {
                id: 3,
                pos: Vec2::new(20.0 - 1.2 * t, 3.3),
                heading: None,
            },
        ];
        for (id, tag) in fitter.step(frame, &agents, &window)?.tags {
            let shown = (tag.action, tag.target);
            if last.get(id) != Some(&shown) {
                let target = match tag.target {
                    Some(TargetId::Agent(a)) => format!(" -> agent {a}"),
                    Some(TargetId::Poi(p)) => format!(" -> poi {p}"),
                    None => String::new(),
                };
                println!(
                    "frame {frame:4}: agent {id} {}{target}",
                    graph.action_name(tag.action)
                );
                last.insert(*id, shown);
            }
        }
    }
    println!("{:?}", fitter.stats());
    Ok(())
}
