//! `gmlmpc-sim collect --out DIR [--seed S]`: the training data of Table I (see
//! `gmlmpc_sim::experiment::collect`). Exit code 0 when every run was written, 1 otherwise
//! (one line on stderr).

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Args;
use gmlmpc_sim::experiment::collect::{CollectSettings, collect};
use gmlmpc_sim::experiment::training::models;

/// Run every task under every training variation of Table I and write the datasets.
#[derive(Args, Debug)]
pub struct Collect {
    /// The folder to write `carry.csv`, `push.csv`, `door.csv` and `models.csv` into.
    #[arg(long)]
    out: PathBuf,
    /// Seed of the sensor noise of the runs; the same seed gives the same files.
    #[arg(long, default_value_t = 0)]
    seed: u64,
}

impl Collect {
    /// Runs the command.
    pub fn run(self) -> ExitCode {
        let models = models();
        let bar = super::progress::runs_bar("collect");
        let result = collect(&models, &CollectSettings::new(self.seed), &bar)
            .and_then(|c| c.write(&self.out).map(|()| c));
        bar.finish_and_clear();
        match result {
            Ok(c) => {
                for (task, table) in &c.datasets {
                    println!("{task}: {} rows", table.rows().len());
                }
                println!(
                    "{} task models, written to {}",
                    c.manifest.len(),
                    self.out.display()
                );
                ExitCode::SUCCESS
            }
            Err(e) => {
                eprintln!("error: {e}");
                ExitCode::FAILURE
            }
        }
    }
}
