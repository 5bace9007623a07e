//! `models-gen`: the offline tools of gmL-MPC.

mod cli;

use clap::{Parser, Subcommand};

/// Offline tools of gmL-MPC.
#[derive(Parser, Debug)]
#[command(name = "models-gen", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Check the mixture evaluator against evaluator fixtures (gmm-eval-fixture/1).
    VerifyGmm(cli::verify_gmm::VerifyGmm),
}

fn main() {
    let result = match Cli::parse().command {
        Command::VerifyGmm(args) => args.run(),
    };
    if let Err(e) = result {
        eprintln!("error: {e}");
        std::process::exit(1);
    }
}
