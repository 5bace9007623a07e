//! `models-gen`: the offline tools of gmL-MPC.

mod cli;

use clap::{Parser, Subcommand};

/// The offline tools of gmL-MPC.
#[derive(Parser, Debug)]
#[command(name = "models-gen", version)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Fit a Gaussian mixture to CSV columns by EM and write a model file.
    #[command(long_about = cli::train::ABOUT)]
    Train(cli::train::TrainArgs),
}

fn main() -> std::process::ExitCode {
    let result = match Cli::parse().command {
        Command::Train(args) => cli::train::run(&args),
    };
    match result {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            std::process::ExitCode::FAILURE
        }
    }
}
