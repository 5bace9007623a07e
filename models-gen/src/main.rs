//! `models-gen`: the offline tools of gmL-MPC.

use std::process::ExitCode;

use clap::{Parser, Subcommand};

mod cli;

/// Offline tools of gmL-MPC: robot models, dynamics verification, mixture training.
#[derive(Parser, Debug)]
#[command(name = "models-gen", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

// Parsed once per run: the size difference between the variants does not matter.
#[allow(clippy::large_enum_variant)]
#[derive(Subcommand, Debug)]
enum Command {
    /// Check a robot's dynamics against a reference fixture file.
    VerifyDynamics(cli::verify_dynamics::VerifyDynamics),
    /// Fit a Gaussian mixture to CSV columns by EM and write a model file.
    #[command(long_about = cli::train::ABOUT)]
    Train(cli::train::TrainArgs),
    /// Train a robot's whole bank from the recipe of its bank.toml (collect, then train).
    TrainBank(gmlmpc_models_gen::train_bank::TrainBankArgs),
    /// Check the mixture evaluator against evaluator fixtures (gmm-eval-fixture/1).
    VerifyGmm(cli::verify_gmm::VerifyGmm),
}

fn main() -> ExitCode {
    let result = match Cli::parse().command {
        Command::VerifyDynamics(cmd) => return cmd.run(),
        Command::Train(args) => cli::train::run(&args),
        Command::TrainBank(args) => gmlmpc_models_gen::train_bank::run(&args),
        Command::VerifyGmm(args) => args.run(),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}
