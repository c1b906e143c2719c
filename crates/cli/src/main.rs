//! `crowdfit`: the command line over the pipeline stages.
//!
//! Every command reads and writes the stage artifacts of the library crates; this crate
//! holds no algorithm of its own. anyhow, clap and indicatif live here and in tools only.

use std::process::ExitCode;

use clap::{Parser, Subcommand};

mod cmd_bench;
mod cmd_calibration;
mod cmd_cluster;
mod cmd_demo;
mod cmd_eval;
mod cmd_extract;
mod cmd_fit;
mod cmd_import;
mod cmd_inspect;
mod cmd_maps;
mod cmd_preprocess;
mod cmd_render;
mod cmd_simulate;
mod eval;
mod example_crowd;
mod font;
mod inputs;
mod paper;
mod plot;
mod raster;
mod stage;

/// Fit behaviours (talk, look, phone, ...) to pedestrian crowds from annotated examples.
///
/// A reference implementation of Lerner, Fitusi, Chrysanthou and Cohen-Or, "Fitting
/// Behaviors to Pedestrian Simulations" (SCA 2009). Each stage writes a versioned
/// artifact; `crowdfit inspect FILE` shows what any artifact holds.
#[derive(Debug, Parser)]
#[command(name = "crowdfit", version, about, long_about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    Demo(cmd_demo::Args),
    Import(cmd_import::Args),
    Inspect(cmd_inspect::Args),
    Simulate(cmd_simulate::Args),
    Extract(cmd_extract::Args),
    Maps(cmd_maps::Args),
    Cluster(cmd_cluster::Args),
    Graph(cmd_preprocess::GraphArgs),
    Preprocess(cmd_preprocess::Args),
    Fit(cmd_fit::Args),
    Eval(cmd_eval::Args),
    Calibration(cmd_calibration::Args),
    Bench(cmd_bench::Args),
    Render(cmd_render::Args),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Demo(a) => cmd_demo::run(a),
        Command::Import(a) => cmd_import::run(a),
        Command::Inspect(a) => cmd_inspect::run(a),
        Command::Simulate(a) => cmd_simulate::run(a),
        Command::Extract(a) => cmd_extract::run(a),
        Command::Maps(a) => cmd_maps::run(a),
        Command::Cluster(a) => cmd_cluster::run(a),
        Command::Graph(a) => cmd_preprocess::run_graph(a),
        Command::Preprocess(a) => cmd_preprocess::run(a),
        Command::Fit(a) => cmd_fit::run(a),
        Command::Eval(a) => cmd_eval::run(a),
        Command::Calibration(a) => cmd_calibration::run(a),
        Command::Bench(a) => cmd_bench::run(a),
        Command::Render(a) => cmd_render::run(a),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}
