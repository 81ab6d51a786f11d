//! `hsome`: run the paper's experiments, train HSOME on recorded demonstrations, replay a
//! trained hierarchy, and measure speed.

use clap::{Parser, Subcommand};
use std::process::ExitCode;

#[derive(Debug, Parser)]
#[command(
    name = "hsome",
    version,
    about = "HSOME on MuJoCo: learning robot control by demonstration"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Run one of the paper's experiments from a scenario file (double-tap, single-tap, swim).
    Experiment {
        /// A scenario name from scenarios/ or a path to a scenario TOML file.
        scenario: String,
    },
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Experiment { scenario } => Err(anyhow::anyhow!(
            "`hsome experiment {scenario}`: experiments are not implemented yet"
        )),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(err) => {
            eprintln!("hsome: error: {err:#}");
            ExitCode::FAILURE
        }
    }
}
