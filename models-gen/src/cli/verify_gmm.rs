//! `models-gen verify-gmm --fixtures FILE.json`: evaluates an evaluator fixture with the same
//! code as the baked mixtures and prints the largest error of every quantity; fails over the
//! fixture README's tolerances.

use clap::Args;
use gmlmpc_models_gen::gmm_fixture::{EvalFixture, RuntimeEvaluator, check};
use std::path::PathBuf;

/// Arguments of `verify-gmm`.
#[derive(Args, Debug)]
pub struct VerifyGmm {
    /// Evaluator fixture(s) in the `gmm-eval-fixture/1` format.
    #[arg(long, required = true, num_args = 1..)]
    pub fixtures: Vec<PathBuf>,
}

impl VerifyGmm {
    /// Checks every fixture; `Err` with one line when a fixture cannot be read or evaluated or a
    /// quantity is over its tolerance.
    pub fn run(&self) -> Result<(), String> {
        let mut failed = Vec::new();
        for path in &self.fixtures {
            let fixture = EvalFixture::load(path)?;
            let evaluator =
                RuntimeEvaluator::new(&fixture).map_err(|e| format!("{}: {e}", path.display()))?;
            let report =
                check(&fixture, &evaluator).map_err(|e| format!("{}: {e}", path.display()))?;
            println!(
                "{} (d = {}, K = {}, {} queries)\n{report}",
                path.display(),
                fixture.d,
                fixture.k,
                fixture.queries.len()
            );
            if !report.passes() {
                failed.push(path.display().to_string());
            }
        }
        if failed.is_empty() {
            Ok(())
        } else {
            Err(format!("over tolerance: {}", failed.join(", ")))
        }
    }
}
