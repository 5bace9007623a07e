//! The `gmlmpc-vdrives-collect` command line: a bank's training runs over the in-process bus
//! against the virtual drives, one recording per run, for `models-gen train-bank`.
//!
//! ```text
//! gmlmpc-vdrives-collect --bank models/gmm/mobile_panda/bank.toml --config configs/mobile_panda_gml.toml [--set KEY=VALUE]... [--plant ideal|realistic|harsh] [--seed S] --out DIR
//! ```
//!
//! Runs the recipe's episodes ([`episodes`]) with standard MPC at the bank profile's rate,
//! horizon and node step (the configuration must run at that rate), following each task's
//! reference, and writes `DIR/<model>-<n>.csv` per episode `n` (`gmlmpc run --record`'s
//! format, labelled). A bank whose recipe says `engine = "bus"` is collected by this program
//! when `models-gen train-bank` trains it. Exits 0 when every run was recorded, 2 on a bad
//! bank, configuration or argument, 1 when a run failed.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Parser;
use gmlmpc_adapter_linux::cli::run_command;
use gmlmpc_adapter_linux::config::Config;
use gmlmpc_codegen::bank_toml::BankToml;
use gmlmpc_sim::closed_loop::PlantProfile;

use crate::collect::{BankTiming, Episode, episodes, record, standard_for_bank};
use crate::panda_task_waypoints;

/// A bank's training runs over the in-process bus.
#[derive(Parser, Debug)]
#[command(name = "gmlmpc-vdrives-collect", version, about)]
pub struct Cli {
    /// The bank's `bank.toml`: its recipe's task models and its profile's timing.
    #[arg(long)]
    pub bank: PathBuf,
    /// The robot's gmL-MPC configuration (TOML): its drives, rate and controller.
    #[arg(long)]
    pub config: PathBuf,
    /// Override a key of the configuration (as `gmlmpc run --set`); repeatable.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
    /// The plant profile each run's friction and inertial mismatch are drawn from.
    #[arg(long, default_value = "ideal")]
    pub plant: String,
    /// Seed of the draws; the same seed draws the same plants.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Where the recordings go.
    #[arg(long)]
    pub out: PathBuf,
}

/// Runs the command line; the exit status.
pub fn main() -> ExitCode {
    let cli = Cli::parse();
    run_command("gmlmpc-vdrives-collect", move || execute(&cli))
}

fn execute(cli: &Cli) -> Result<u8, (u8, String)> {
    let usage = |m: String| (2u8, m);
    let bank = BankToml::load(&cli.bank).map_err(|e| usage(e.to_string()))?;
    let config = Config::load_with(&cli.config, &cli.set).map_err(|e| usage(e.to_string()))?;
    if config.robot != "mobile_panda" {
        return Err(usage(format!(
            "{}: robot `{}`; the virtual drives' plant is the mobile Panda's",
            cli.config.display(),
            config.robot
        )));
    }
    let plant = PlantProfile::from_name(&cli.plant)
        .ok_or_else(|| usage(format!("--plant: unknown profile `{}`", cli.plant)))?;
    let runs = episodes(&bank.recipe, plant, cli.seed).map_err(usage)?;
    std::fs::create_dir_all(&cli.out).map_err(|e| usage(format!("{}: {e}", cli.out.display())))?;
    let timing = BankTiming::from(&bank.profile);
    standard_for_bank(&config, timing).map_err(usage)?;
    for (n, episode) in runs.iter().enumerate() {
        let path = cli.out.join(format!("{}-{n}.csv", episode.model));
        let report = record_one(&config, timing, episode, &path)?;
        eprintln!(
            "[{}/{}] {} {:?}: {}",
            n + 1,
            runs.len(),
            episode.model,
            episode.environment,
            report
        );
    }
    Ok(0)
}

/// Records `episode` into `path`; its loop's timing line.
fn record_one(
    config: &Config,
    timing: BankTiming,
    episode: &Episode,
    path: &std::path::Path,
) -> Result<String, (u8, String)> {
    let waypoints = panda_task_waypoints(episode.kind).map_err(|e| (2, e))?;
    let report = record(config, timing, episode, waypoints, path)
        .map_err(|e| (1, format!("{}: {e}", path.display())))?;
    Ok(report.latency.to_string())
}
