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

// Parsed once per run: the size difference between the variants does not matter.
#[allow(clippy::large_enum_variant)]
#[derive(Subcommand, Debug)]
enum Command {
    /// Fit a Gaussian mixture to CSV columns by EM and write a model file.
    Train(cli::train::TrainArgs),
    /// Check the mixture evaluator against evaluator fixtures (gmm-eval-fixture/1).
    VerifyGmm(cli::verify_gmm::VerifyGmm),
}

fn main() -> std::process::ExitCode {
    let result = match Cli::parse().command {
        Command::Train(args) => cli::train::run(&args).map_err(|e| e.to_string()),
        Command::VerifyGmm(args) => args.run(),
    };
    match result {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            std::process::ExitCode::FAILURE
        }
    }
}
