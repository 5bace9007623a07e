//! What a tick reports beside the torque: why it fell back to the safe command, if it did; the
//! estimate; the solver's statistics; the task errors; running counters; timings.

use core::fmt;

use super::task_errors::TaskErrors;
use crate::adapt::{Error as EstimatorError, Estimate};
use crate::contact::Error as ContactError;
use crate::solver::{SolverError, Stats};

/// Why a tick gave the safe command.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Fault {
    /// A joint position, velocity or the time is NaN or infinite.
    NonFiniteMeasurement,
    /// The measurement moved farther from the previous one than the jump limits allow.
    MeasurementJump,
    /// The reference has a non-finite entry at some node.
    NonFiniteReference,
    /// The task errors could not be formed (kinematics failed, or the orientation error is at
    /// the singularity of log3).
    TaskErrors(ContactError),
    /// The estimator refused the update.
    Estimator(EstimatorError),
    /// The solver failed.
    Solver(SolverError),
    /// The solved torque is not finite.
    NonFiniteCommand,
    /// The controller is blank: [`Controller::configure`](super::Controller::configure) has not
    /// succeeded yet.
    Unconfigured,
}

impl fmt::Display for Fault {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Fault::NonFiniteMeasurement => f.write_str("non-finite measurement"),
            Fault::MeasurementJump => f.write_str("measurement jumped beyond the limits"),
            Fault::NonFiniteReference => f.write_str("non-finite reference"),
            Fault::TaskErrors(e) => write!(f, "task errors: {e}"),
            Fault::Estimator(e) => write!(f, "estimator: {e}"),
            Fault::Solver(e) => write!(f, "solver: {e}"),
            Fault::NonFiniteCommand => f.write_str("non-finite solved torque"),
            Fault::Unconfigured => f.write_str("controller not configured"),
        }
    }
}

/// Counters since the controller was built.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Counters {
    /// Ticks run.
    pub ticks: u64,
    /// Ticks that gave the safe command (any fault).
    pub faults: u64,
    /// Measurements refused (non-finite or a jump).
    pub rejected_measurements: u64,
    /// Estimator updates refused.
    pub estimator_failures: u64,
    /// Solves that failed (or gave a non-finite torque).
    pub solver_failures: u64,
    /// Estimator predictions rejected as non-finite or beyond the bounds' magnitudes (the estimator's count).
    pub rejected_estimates: u32,
    /// Ticks whose solved torque had to be clamped to the limits.
    pub torque_clamps: u64,
}

impl Default for Counters {
    fn default() -> Self {
        Self::ZERO
    }
}

impl Counters {
    /// Every counter zero.
    pub const ZERO: Counters = Counters {
        ticks: 0,
        faults: 0,
        rejected_measurements: 0,
        estimator_failures: 0,
        solver_failures: 0,
        rejected_estimates: 0,
        torque_clamps: 0,
    };
}

/// Time spent in each part of a tick, in nanoseconds of the supplied clock (zero without one).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct TickTimes {
    /// Checks, kinematics and task errors.
    pub errors_ns: u64,
    /// The estimator's update.
    pub estimator_ns: u64,
    /// References and contact into the nodes, and the solve.
    pub solver_ns: u64,
    /// The whole tick.
    pub total_ns: u64,
}

/// The report of one tick.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Status {
    /// `Some` if the tick gave the safe command, and why.
    pub fault: Option<Fault>,
    /// The estimator's estimate this tick (selected task, weights, parameters); the previous
    /// one if the estimator was not reached.
    pub estimate: Estimate,
    /// The solver's statistics, if it ran and succeeded.
    pub solver: Option<Stats>,
    /// The full task errors (zero if they were not formed).
    pub task_errors: TaskErrors,
    /// Running counters.
    pub counters: Counters,
    /// Timings.
    pub time: TickTimes,
}
