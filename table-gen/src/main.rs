//! `table-gen`: simulate the bearing local-fault model, and build, inspect and plot the
//! calibration tables the estimator uses.

use std::process::ExitCode;

use clap::{Parser, Subcommand};

mod cmd;

/// The bearing local-fault model and its calibration tables.
#[derive(Parser, Debug)]
#[command(name = "table-gen", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Simulate one operating point: a passage window or a full record; print, write, plot.
    // Negative numbers are values (`--size-mm -1`), so that the range check names them.
    #[command(allow_negative_numbers = true)]
    Simulate(Box<cmd::simulate::Args>),
    /// Sweep each bearing's grid into `<name>.tbl` (on all cores).
    Build(cmd::build::BuildArgs),
    /// Join shard files from `build --shard K/N` into one table.
    Merge(cmd::build::MergeArgs),
    /// Show a table's header, axes, size, CRC and detection limits.
    Inspect(cmd::inspect::InspectArgs),
    /// Draw a table's interval against load for several sizes.
    Plot(cmd::inspect::PlotArgs),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("table-gen: error: {e}");
            for cause in e.chain().skip(1) {
                eprintln!("  caused by: {cause}");
            }
            ExitCode::FAILURE
        }
    }
}

fn run(cli: Cli) -> anyhow::Result<()> {
    match cli.command {
        Command::Simulate(a) => cmd::simulate::run(&a),
        Command::Build(a) => cmd::build::run(&a),
        Command::Merge(a) => cmd::build::merge(&a),
        Command::Inspect(a) => cmd::inspect::inspect(&a),
        Command::Plot(a) => cmd::inspect::plot(&a),
    }
}
