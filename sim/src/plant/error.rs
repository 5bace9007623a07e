//! Errors of the plant: bad configuration, bad input, a diverged state.

use core::fmt;

use gmlmpc_core::algorithms;
use gmlmpc_core::multibody::ModelError;

/// Everything the plant refuses, with a one-line message. After an `Err` from a step the plant
/// keeps the finite state it had before that step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum PlantError {
    /// The robot model does not pass `Model::validate`.
    Model(ModelError),
    /// The robot model has no `ee` frame.
    NoEndEffector,
    /// A configuration or environment parameter is out of range (the message names it).
    InvalidParameter(&'static str),
    /// The initial state has a non-finite entry.
    NonFiniteState,
    /// The commanded torque of this joint is NaN or infinite.
    NonFiniteCommand {
        /// Index of the offending joint.
        joint: usize,
    },
    /// The hold duration is negative, not finite, or more than 10⁹ substeps.
    InvalidDuration,
    /// A dynamics algorithm failed.
    Dynamics(algorithms::Error),
    /// The engine of this name is not in this build (the message names its cargo feature).
    EngineUnavailable(&'static str),
    /// The physics engine refused the model or failed (the message says what).
    Engine(&'static str),
    /// The state became non-finite or exceeded the divergence bound during the step that
    /// would have ended at this time (s); the step was rolled back.
    Diverged {
        /// Simulated time (s) at which the diverged substep ended.
        time: f64,
    },
}

impl fmt::Display for PlantError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            PlantError::Model(e) => write!(f, "invalid robot model: {e}"),
            PlantError::NoEndEffector => write!(f, "the robot model has no `ee` frame"),
            PlantError::InvalidParameter(what) => write!(f, "invalid plant parameter: {what}"),
            PlantError::NonFiniteState => write!(f, "the initial state is not finite"),
            PlantError::NonFiniteCommand { joint } => {
                write!(f, "commanded torque of joint {joint} is not finite")
            }
            PlantError::InvalidDuration => {
                write!(
                    f,
                    "hold duration must be finite, non-negative and at most 1e9 substeps"
                )
            }
            PlantError::Dynamics(e) => write!(f, "dynamics failed: {e}"),
            PlantError::EngineUnavailable(name) => write!(
                f,
                "the {name} engine needs gmlmpc-sim built with `--features {name}`"
            ),
            PlantError::Engine(what) => write!(f, "physics engine: {what}"),
            PlantError::Diverged { time } => {
                write!(
                    f,
                    "plant state diverged at t = {time:.6} s (step rolled back)"
                )
            }
        }
    }
}

impl std::error::Error for PlantError {}

impl From<algorithms::Error> for PlantError {
    fn from(e: algorithms::Error) -> Self {
        PlantError::Dynamics(e)
    }
}
