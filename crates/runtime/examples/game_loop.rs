//! A minimal game loop: load a graph, move a few agents at 60 Hz, print the actions that
//! start and end. Its only crowdfit dependency is `crowdfit_runtime` (`tools/game-loop`
//! builds it as a crate of its own, outside the workspace, to prove that).
//!
//!     cargo run --release -p crowdfit_runtime --example game_loop -- out/demo/graph/graph.bin

use std::sync::Arc;

use crowdfit_runtime::{
    AgentInput, EventKind, Fitter, FitterParams, Graph, PoiInput, TargetId, Vec2,
};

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
    // The friends are one group: each other's companions, whom they may talk with.
    fitter.set_group(1, Some(7));
    fitter.set_group(2, Some(7));
    let window = [PoiInput {
        id: 100,
        pos: Vec2::new(10.0, 4.0),
    }];
    // The game ticks at 60 Hz; the fitter follows the graph's own clock in seconds.
    let dt = 1.0 / 60.0;
    for tick in 0..1200 {
        let t = f64::from(tick) * dt;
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
        if tick == 600 {
            // The player saves: the crowd goes into the save file, and loading the game
            // restores it (over the same graph) where it stood.
            let save = fitter.snapshot();
            fitter = Fitter::restore(graph.clone(), &save)?;
            println!(
                "t {t:6.2} s: saved and restored the crowd ({} bytes)",
                save.len()
            );
        }
        let step = fitter.advance(dt, &agents, &window)?;
        for e in step.events {
            let target = match e.target {
                Some(TargetId::Agent(a)) => format!(" -> agent {a}"),
                Some(TargetId::Poi(p)) => format!(" -> poi {p}"),
                None => String::new(),
            };
            let verb = match e.kind {
                EventKind::Started => "starts",
                EventKind::Ended => "ends",
                EventKind::Answered => "is answered in",
            };
            println!(
                "t {t:6.2} s: agent {} {verb} {}{target}",
                e.agent,
                graph.action_name(e.action)
            );
        }
    }
    // What the action does to walking: a game slows talkers or stops phoners, by
    // multiplying the agent's preferred speed by its speed factor.
    if let Some(f) = fitter.speed_factor(1) {
        println!("agent 1 walks at x{f:.2} of its speed");
    }
    println!("{:?}", fitter.stats());
    Ok(())
}
