//! `gmlmpc-sim`: the simulated experiments of gmL-MPC, one subcommand each.

use std::process::ExitCode;

use clap::{Parser, Subcommand};

mod cli;

/// Simulated experiments of gmL-MPC.
#[derive(Parser, Debug)]
#[command(version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Solve the reaching optimal-control problem of a file for a URDF robot (cold, and
    /// optionally as a warm-started MPC over the file's moving target).
    Ocp(cli::ocp::Ocp),
    /// Run every task under every training variation of Table I with standardMPC and write
    /// the datasets (e_x and the known environment) and the task models' manifest.
    Collect(cli::collect::Collect),
    /// Run the paper's experiments (exp1, exp2 or all) with the four controllers and write
    /// time series, plots, the RMSE table and summary.json.
    Experiment(cli::experiment::ExperimentCmd),
    /// Run one task (carry, push, door) in closed loop with one controller (standard, acmpc,
    /// lgmm, gml, oracle) and print its error metric.
    Run(cli::run::Run),
    /// Calibrate gmL-MPC's selection margins (eq. 6's commit and switch) on a held-out
    /// collection and report the rule's behaviour on it.
    Calibrate(cli::calibrate::Calibrate),
}

fn main() -> ExitCode {
    match Cli::parse().command {
        Command::Ocp(cmd) => cmd.run(),
        Command::Collect(cmd) => cmd.run(),
        Command::Experiment(cmd) => cmd.run(),
        Command::Run(cmd) => cmd.run(),
        Command::Calibrate(cmd) => cmd.run(),
    }
}
