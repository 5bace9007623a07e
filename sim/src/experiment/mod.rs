//! The paper's experiments (section III): the environment tables, the compared controllers and
//! the two simulated experiments.

pub mod calibrate;
pub mod collect;
mod error;
pub mod output;
pub mod runs;
pub mod tables;
pub mod training;

pub use error::ExperimentError;

use serde::{Deserialize, Serialize};
use std::path::Path;

/// Creates the folder `dir` and its parents.
pub(crate) fn create_dir(dir: &Path) -> Result<(), ExperimentError> {
    std::fs::create_dir_all(dir).map_err(|source| ExperimentError::Io {
        path: dir.to_path_buf(),
        source,
    })
}

/// The simulated experiments of the paper's section III.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Experiment {
    /// Experiment 1, task variability (section III-A, Fig. 3): carry, push, door, with models
    /// of all tasks.
    Exp1,
    /// Experiment 2, increasing task complexity (section III-B, Fig. 4, Table II): five unseen
    /// push and five unseen door environments, models of the respective task only.
    Exp2,
}

impl Experiment {
    /// The experiment's name in files and tables (`exp1`, `exp2`).
    pub fn name(self) -> &'static str {
        match self {
            Experiment::Exp1 => "exp1",
            Experiment::Exp2 => "exp2",
        }
    }
}
