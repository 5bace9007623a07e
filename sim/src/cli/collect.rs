//! `gmlmpc-sim collect --out DIR [--seed S] [--robot mobile_iiwa14|mobile_panda]
//! [--residual] [--engine builtin|mujoco]`: the training data of Table I on the iiwa14, or of the mobile Panda's task
//! models at its hardware-in-the-loop settings (see `gmlmpc_sim::experiment::collect` and
//! `training::models_for`); with `--residual`, each variation run under every held fraction
//! of `collect::RESIDUAL_ALPHAS`, labelled with the residuals. Exit code 0 when every run was written, 2 on a bad `--robot`, 1
//! otherwise (one line on stderr).

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Args;
use gmlmpc_sim::closed_loop::PlantProfile;
use gmlmpc_sim::experiment::collect::{CollectSettings, RESIDUAL_ALPHAS, collect};
use gmlmpc_sim::experiment::training::models_for;
use gmlmpc_sim::plant::Engine;
use gmlmpc_sim::tasks::Robot;

/// Run every task under every training variation of Table I and write the datasets.
#[derive(Args, Debug)]
pub struct Collect {
    /// The folder to write `carry.csv`, `push.csv`, `door.csv` and `models.csv` into.
    #[arg(long)]
    out: PathBuf,
    /// Seed of the sensor noise of the runs; the same seed gives the same files.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// The robot: `mobile_iiwa14` (Table I) or `mobile_panda`.
    #[arg(long, default_value = "mobile_iiwa14")]
    robot: String,
    /// Run each variation with the controller holding α ∈ {0, 0.25, …, 1.25, 1.5, 2} of the true
    /// `a` (and the true b, κ), and label the rows with the residuals `r_* = a − α a`
    /// (the training data of eq. (8)'s integral); default: standardMPC only (α = 0).
    #[arg(long)]
    residual: bool,
    /// The plant's physics engine: `builtin` or `mujoco` (needs the cargo feature `mujoco`).
    #[arg(long, default_value = "builtin")]
    engine: Engine,
    /// The plant's imperfections, drawn anew for every run: `ideal`, `realistic` or `harsh`.
    #[arg(long, default_value = "ideal")]
    plant: String,
}

impl Collect {
    /// Runs the command.
    pub fn run(self) -> ExitCode {
        let robot: Robot = match self.robot.parse() {
            Ok(r) => r,
            Err(e) => {
                eprintln!("error: {e}");
                return ExitCode::from(2);
            }
        };
        let Some(profile) = PlantProfile::from_name(&self.plant) else {
            eprintln!("error: --plant: unknown profile `{}`", self.plant);
            return ExitCode::from(2);
        };
        let models = models_for(robot);
        let standard = CollectSettings::new(self.seed);
        let settings = CollectSettings {
            robot,
            alphas: if self.residual {
                &RESIDUAL_ALPHAS
            } else {
                standard.alphas
            },
            engine: self.engine,
            profile,
            ..standard
        };
        let bar = super::progress::runs_bar("collect");
        let result = collect(&models, &settings, &bar).and_then(|c| c.write(&self.out).map(|()| c));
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
