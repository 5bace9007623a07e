//! `models-gen verify-dynamics --urdf FILE --fixtures FILE.json`: the check a user runs after
//! adding a robot. Prints the maximum relative error of every quantity as a table; the exit
//! code is 0 when all are within [`TOLERANCE`], 1 when one is not, 2 when the input is bad.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Args;
use gmlmpc_models_gen::dynamics_fixture::{TOLERANCE, verify_dynamics};

/// Compare the dynamics of a URDF robot with a reference fixture file (e.g. from Pinocchio).
#[derive(Args, Debug)]
pub struct VerifyDynamics {
    /// The robot description.
    #[arg(long)]
    urdf: PathBuf,
    /// The reference fixture (format of tests/fixtures/dynamics/README.md).
    #[arg(long)]
    fixtures: PathBuf,
}

impl VerifyDynamics {
    /// Runs the check and prints its table.
    pub fn run(&self) -> ExitCode {
        let report = match verify_dynamics(&self.urdf, &self.fixtures) {
            Ok(report) => report,
            Err(e) => {
                eprintln!("error: {e}");
                return ExitCode::from(2);
            }
        };
        println!(
            "{} against {} ({} samples), tolerance {TOLERANCE:e}:",
            report.robot,
            self.fixtures.display(),
            report.samples
        );
        println!("{:<20} {:>14}", "quantity", "max rel. error");
        for (quantity, error) in &report.errors {
            let verdict = if error.is_nan() || *error > TOLERANCE {
                "FAIL"
            } else {
                "ok"
            };
            println!("{quantity:<20} {error:>14.3e}  {verdict}");
        }
        let failures = report.failures(TOLERANCE);
        if failures.is_empty() {
            println!(
                "all {} quantities within {TOLERANCE:e}",
                report.errors.len()
            );
            ExitCode::SUCCESS
        } else {
            eprintln!(
                "error: {} exceed{} the tolerance {TOLERANCE:e}: {}",
                failures.len(),
                if failures.len() == 1 { "s" } else { "" },
                failures.join(", ")
            );
            ExitCode::FAILURE
        }
    }
}
