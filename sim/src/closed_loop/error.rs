//! Why a closed-loop run could not start.

use gmlmpc_core::{adapt, controller};

use super::HORIZON_CAPACITY;
use crate::plant::PlantError;
use crate::tasks::TaskError;

/// A run refused before its first tick, one line each. (Once running, failures are recorded
/// in the samples: a faulted tick gives the safe command, a diverged plant ends the run.)
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// A run setting is out of range (the message names it).
    #[error("invalid run setting: {0}")]
    InvalidConfig(&'static str),
    /// The horizon is 0 or longer than the controller's capacity.
    #[error("horizon {0} is not in 1..={HORIZON_CAPACITY} (the controller's capacity)")]
    Horizon(usize),
    /// The controller refused its configuration.
    #[error("controller configuration: {0}")]
    Controller(controller::ConfigError),
    /// The estimator refused its configuration.
    #[error("estimator configuration: {0}")]
    Estimator(adapt::Error),
    /// lgmmMPC or gmL-MPC was asked for with no trained mixtures.
    #[error(
        "the {0} controller needs trained mixtures, and none are baked into this build \
         (train them with `scripts/train-models`, then rebuild)"
    )]
    NoMixtures(&'static str),
    /// The task could not be set up or scored.
    #[error("{0}")]
    Task(#[from] TaskError),
    /// The plant refused its setup.
    #[error("{0}")]
    Plant(#[from] PlantError),
    /// The run's thread could not be started or panicked.
    #[error("closed-loop thread: {0}")]
    Thread(String),
}
