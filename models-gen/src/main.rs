//! `models-gen`: the offline tools of gmL-MPC.

use std::process::ExitCode;

use clap::{Parser, Subcommand};

mod cli;

/// Offline tools of gmL-MPC: robot models, dynamics verification, mixture training.
#[derive(Parser, Debug)]
#[command(version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Check a robot's dynamics against a reference fixture file.
    VerifyDynamics(cli::verify_dynamics::VerifyDynamics),
}

fn main() -> ExitCode {
    match Cli::parse().command {
        Command::VerifyDynamics(cmd) => cmd.run(),
    }
}
