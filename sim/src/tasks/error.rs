//! Errors of building and scoring a task.

use gmlmpc_core::algorithms;

use crate::plant::PlantError;

/// Why a task could not be built or scored, one line each.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
pub enum TaskError {
    /// A task parameter is out of range (the message names it).
    #[error("invalid task parameter: {0}")]
    InvalidParameter(&'static str),
    /// The environment is not one the task runs in (e.g. a door for the carry task).
    #[error("the {task} task cannot run with this environment")]
    WrongEnvironment {
        /// The task's name.
        task: &'static str,
    },
    /// The inverse kinematics of the task's path met a singular or non-finite Jacobian.
    #[error("inverse kinematics of the task's path failed (singular or non-finite)")]
    InverseKinematics,
    /// A kinematics algorithm failed.
    #[error("kinematics failed: {0}")]
    Dynamics(algorithms::Error),
    /// The plant refused the task's setup.
    #[error("{0}")]
    Plant(PlantError),
}

impl From<algorithms::Error> for TaskError {
    fn from(e: algorithms::Error) -> Self {
        TaskError::Dynamics(e)
    }
}

impl From<PlantError> for TaskError {
    fn from(e: PlantError) -> Self {
        TaskError::Plant(e)
    }
}
