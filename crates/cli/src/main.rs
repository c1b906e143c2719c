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
mod cmd_companions;
mod cmd_demo;
mod cmd_eval;
mod cmd_fit;
mod cmd_import;
mod cmd_inspect;
mod cmd_render;
mod cmd_simulate;
mod cmd_stages;
mod cmd_tune;
mod cmd_upgrade;
mod flags;
mod messages;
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
    /// Print only errors and warnings: no progress, no summaries.
    #[arg(short, long, global = true, conflicts_with = "verbose")]
    quiet: bool,
    /// Print more: every note of long work as a line, not only on the progress bar.
    #[arg(short, long, global = true)]
    verbose: bool,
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
    Upgrade(cmd_upgrade::Args),
    Companions(cmd_companions::Args),
    Completions(CompletionsArgs),
    Man(ManArgs),
}

/// Print a shell completion script to stdout.
///
/// For example `crowdfit completions bash > ~/.local/share/bash-completion/completions/crowdfit`
/// or `crowdfit completions zsh > ~/.zfunc/_crowdfit`.
#[derive(Debug, clap::Args)]
struct CompletionsArgs {
    /// The shell to complete for.
    #[arg(value_enum)]
    shell: clap_complete::Shell,
}

/// Write the man page (crowdfit.1, and one per command) into a folder, or crowdfit.1 to
/// stdout.
#[derive(Debug, clap::Args)]
struct ManArgs {
    /// Folder to write crowdfit.1 and crowdfit-COMMAND.1 into (default: crowdfit.1 to
    /// stdout).
    #[arg(long)]
    out: Option<std::path::PathBuf>,
}

fn completions(a: &CompletionsArgs) -> anyhow::Result<()> {
    let mut cmd = <Cli as clap::CommandFactory>::command();
    clap_complete::generate(a.shell, &mut cmd, "crowdfit", &mut std::io::stdout());
    Ok(())
}

fn man(a: &ManArgs) -> anyhow::Result<()> {
    let cmd = <Cli as clap::CommandFactory>::command();
    match &a.out {
        None => clap_mangen::Man::new(cmd).render(&mut std::io::stdout())?,
        Some(dir) => {
            use anyhow::Context;
            if dir.exists() && !dir.is_dir() {
                anyhow::bail!(
                    "{}: is a file; --out takes a folder for crowdfit.1 and one page per command",
                    dir.display()
                );
            }
            std::fs::create_dir_all(dir)
                .with_context(|| format!("creating the folder {}", dir.display()))?;
            clap_mangen::generate_to(cmd, dir)
                .with_context(|| format!("writing the man pages into {}", dir.display()))?;
            say!("wrote the man pages to {}", dir.display());
        }
    }
    Ok(())
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    messages::set(cli.quiet, cli.verbose);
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
        Command::Upgrade(a) => cmd_upgrade::run(a),
        Command::Companions(a) => cmd_companions::run(a),
        Command::Eval(a) => cmd_eval::run(a),
        Command::Calibration(a) => cmd_calibration::run(a),
        Command::Bench(a) => cmd_bench::run(a),
        Command::Render(a) => cmd_render::run(a),
        Command::Completions(a) => completions(&a),
        Command::Man(a) => man(&a),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        // `crowdfit man | head`: the reader left; that is not the writer's error.
        Err(e)
            if e.chain().any(|c| {
                c.downcast_ref::<std::io::Error>()
                    .is_some_and(|io| io.kind() == std::io::ErrorKind::BrokenPipe)
            }) =>
        {
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}

#[cfg(test)]
mod tests {
    use clap::CommandFactory;

    /// Every flag and argument of every command says what it is for.
    #[test]
    fn every_flag_has_help() {
        fn walk(cmd: &clap::Command, path: &str, missing: &mut Vec<String>) {
            let here = format!("{path} {}", cmd.get_name());
            if cmd.get_about().is_none() && cmd.get_long_about().is_none() {
                missing.push(format!("{here} (the command)"));
            }
            for a in cmd.get_arguments() {
                let id = a.get_id().as_str();
                if id == "help" || id == "version" {
                    continue;
                }
                if a.get_help().is_none() && a.get_long_help().is_none() {
                    missing.push(format!("{here} --{id}"));
                }
            }
            for sub in cmd.get_subcommands() {
                walk(sub, &here, missing);
            }
        }
        let mut missing = Vec::new();
        walk(&super::Cli::command(), "", &mut missing);
        assert!(missing.is_empty(), "no help text: {missing:#?}");
    }
}
