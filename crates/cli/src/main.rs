//! `crowdfit`: the command line over the pipeline.
//!
//! Each `cmd_*` module turns its clap arguments into one call of `crowdfit_pipeline` and
//! prints what it returns; no command calls another, and no algorithm lives here. anyhow,
//! clap and indicatif live here and in tools only.

use std::process::ExitCode;

use clap::{Parser, Subcommand};

mod cmd_annotate;
mod cmd_bench;
mod cmd_calibration;
mod cmd_demo;
mod cmd_eval;
mod cmd_fit;
mod cmd_import;
mod cmd_inspect;
mod cmd_render;
mod cmd_simulate;
mod cmd_stages;
mod cmd_tune;
mod flags;
mod progress;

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
    Annotate(cmd_annotate::Args),
    Inspect(cmd_inspect::Args),
    Simulate(cmd_simulate::Args),
    Extract(cmd_stages::ExtractArgs),
    Maps(cmd_stages::MapsArgs),
    Cluster(cmd_stages::ClusterArgs),
    Graph(cmd_stages::GraphArgs),
    Preprocess(cmd_stages::PreprocessArgs),
    Tune(cmd_tune::Args),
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
        Command::Annotate(a) => cmd_annotate::run(a),
        Command::Inspect(a) => cmd_inspect::run(a),
        Command::Simulate(a) => cmd_simulate::run(a),
        Command::Extract(a) => cmd_stages::run_extract(a),
        Command::Maps(a) => cmd_stages::run_maps(a),
        Command::Cluster(a) => cmd_stages::run_cluster(a),
        Command::Graph(a) => cmd_stages::run_graph(a),
        Command::Preprocess(a) => cmd_stages::run_preprocess(a),
        Command::Tune(a) => cmd_tune::run(a),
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
