//! Builds the runtime's `game_loop` example as a crate of its own (see Cargo.toml).

#[path = "../../../crates/runtime/examples/game_loop.rs"]
mod game_loop;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    game_loop::main()
}
