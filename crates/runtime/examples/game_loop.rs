//! A minimal game loop: load a graph, move a few agents, print their tags.
//!
//!     cargo run --release -p crowdfit_runtime --example game_loop -- out/demo/graph.bin

use crowdfit_runtime::{AgentInput, Fitter, FitterParams, Graph, PoiInput, TargetId};
use crowdfit_traj::Vec2;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let Some(path) = std::env::args().nth(1) else {
        eprintln!("usage: game_loop GRAPH.bin   (make one with `crowdfit demo --out out/demo`)");
        std::process::exit(2);
    };
    let graph = Graph::load(std::path::Path::new(&path))?;
    let names = graph.actions.clone();
    let mut fitter = Fitter::new(
        graph,
        FitterParams {
            seed: 7,
            ..FitterParams::default()
        },
    )?;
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
        for (id, tag) in fitter.step(frame, &agents, &window) {
            let shown = (tag.action, tag.target);
            if last.get(id) != Some(&shown) {
                let target = match tag.target {
                    Some(TargetId::Agent(a)) => format!(" -> agent {a}"),
                    Some(TargetId::Poi(p)) => format!(" -> poi {p}"),
                    None => String::new(),
                };
                println!(
                    "frame {frame:4}: agent {id} {}{target}",
                    names.name(tag.action)
                );
                last.insert(*id, shown);
            }
        }
    }
    println!("{:?}", fitter.stats());
    Ok(())
}
