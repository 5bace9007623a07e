//! The numbers that define a controller: cost weights, the PD gains of eq. (4), torque limits,
//! time steps, iteration bounds, measurement plausibility limits and the task-error columns the
//! estimator observes.

use core::fmt;

use nalgebra::{SVector, Vector6};

use super::latency::MAX_LATENCY_PERIODS;
use super::measurement::JumpLimits;
use super::task_errors::ErrorColumns;
use crate::contact::PdGains;
use crate::multibody::Model;
use crate::ocp::{ControlBounds, InvalidHorizon, ProblemError};
use crate::solver::Settings;
use crate::zero::vector;

/// Weights of the tracking costs (each `weight · ½ Σ_j w_j r_j²`; running terms are scaled by
/// the node's `dt`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Weights<const NV: usize> {
    /// Weight of the running state regularisation toward `x_d`.
    pub state: f64,
    /// Activation weights of the state regularisation on `q` (running and terminal).
    pub state_q: SVector<f64, NV>,
    /// Activation weights of the state regularisation on `v` (running and terminal).
    pub state_v: SVector<f64, NV>,
    /// Weight of the control regularisation toward the torque that holds the reference at rest
    /// against gravity and the estimated environment.
    pub control: f64,
    /// Weight of the running end-effector placement cost (log6 error to the reference).
    pub ee_placement: f64,
    /// Activation weights of the placement cost (linear, then angular; running and terminal).
    pub ee_activation: Vector6<f64>,
    /// Weight of the terminal state regularisation.
    pub terminal_state: f64,
    /// Weight of the terminal end-effector placement cost.
    pub terminal_ee_placement: f64,
}

impl<const NV: usize> Default for Weights<NV> {
    /// A starting point for a mobile manipulator tracking its end effector: state
    /// regularisation 1 (activations 10 on `q`, 1 on `v`), control 10⁻³, end-effector placement
    /// 100 (10 and 1000 terminal), every placement axis alike.
    fn default() -> Self {
        Weights {
            state: 1.0,
            state_q: SVector::repeat(10.0),
            state_v: SVector::repeat(1.0),
            control: 1e-3,
            ee_placement: 100.0,
            ee_activation: Vector6::repeat(1.0),
            terminal_state: 10.0,
            terminal_ee_placement: 1000.0,
        }
    }
}

impl<const NV: usize> Weights<NV> {
    fn is_valid(&self) -> bool {
        let ok = |w: &f64| w.is_finite() && *w >= 0.0;
        [
            self.state,
            self.control,
            self.ee_placement,
            self.terminal_state,
            self.terminal_ee_placement,
        ]
        .iter()
        .chain(self.state_q.iter())
        .chain(self.state_v.iter())
        .chain(self.ee_activation.iter())
        .all(ok)
            // The control term makes every Quu positive definite.
            && self.control > 0.0
    }
}

/// Everything a [`Controller`](super::Controller) is built from; `EX` is the number of
/// task-error columns the estimator observes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Config<const NV: usize, const EX: usize> {
    /// Cost weights.
    pub weights: Weights<NV>,
    /// Gains of the PD surrogate of eq. (4) in the contact model (and of the acceleration the
    /// estimators see).
    pub gains: PdGains,
    /// Torque limits: BoxFDDP keeps the plan within them and the output is clamped to them.
    pub torque_limits: ControlBounds<NV>,
    /// Running nodes of the horizon, `1 ≤ horizon ≤ H` for a
    /// [`Controller`](super::Controller) of capacity `H`.
    pub horizon: usize,
    /// Time step of the horizon's nodes (s).
    pub node_dt: f64,
    /// Controller period (s), the time step of the estimator's update.
    pub period: f64,
    /// Solver iterations per tick from a warm start (≥ 1).
    pub max_iterations: usize,
    /// Solver iterations of a cold start: the first tick and the first after a fault (≥ 1).
    pub cold_iterations: usize,
    /// Step lengths the line search of a warm tick tries: `1, ½, …, 2^−(n−1)`, `1 ≤ n ≤ 10`
    /// (a cold start tries all 10, as Crocoddyl does). Fewer bound the work of a tick that
    /// accepts nothing (it keeps its warm start), but a search cut short can reject tick after
    /// tick where a shorter step would have been accepted: with one iteration per tick the
    /// regularisation a failed search raises is reset before it is used
    /// ([`Config::LINE_SEARCH_STEPS`]).
    pub line_search_steps: usize,
    /// Plausibility limits between consecutive measurements.
    pub jump: JumpLimits,
    /// The task-error columns the estimator observes.
    pub columns: ErrorColumns<EX>,
    /// The delay from a measurement's sample time to the torque it causes (s), over which the
    /// tick predicts the measured state with its own model before solving (see
    /// [`latency`](super::latency)); 0 turns the prediction off. At most
    /// [`MAX_LATENCY_PERIODS`] periods.
    pub latency: f64,
    /// The share `s_i ∈ [0, 1]` of the contact's generalized force `J_eeᵀ λ_c` (eq. 3 at the
    /// solved state `x₀`) that joint `i`'s torque carries: the output is
    /// `τ = u₀ − (1 − s) ∘ J_eeᵀ λ_c(x₀)` before clamping. 1 keeps the plan's torque, as a
    /// torque-driven joint needs; 0 leaves the contact's load out of a joint whose drive
    /// rejects it itself, as the velocity loop of an admittance-driven base does (section IV
    /// of the paper chooses the payload's effect on the wheels empirically).
    pub contact_share: SVector<f64, NV>,
}

impl<const NV: usize, const EX: usize> Config<NV, EX> {
    /// The warm tick's line-search length the sim, the adapter and the firmware use:
    /// Crocoddyl's ten steps, 1 … 2⁻⁹.
    ///
    /// A search cut shorter can reject tick after tick where a shorter step would have been
    /// accepted (a short horizon after a reference step needs steps of 1/16).
    pub const LINE_SEARCH_STEPS: usize = 10;

    /// What a blank controller holds until it is configured: every number zero (so its safe
    /// command, clamped to zero torque limits, is zero torque); not a valid configuration.
    pub(crate) const BLANK: Self = Config {
        weights: Weights {
            state: 0.0,
            state_q: vector(),
            state_v: vector(),
            control: 0.0,
            ee_placement: 0.0,
            ee_activation: vector(),
            terminal_state: 0.0,
            terminal_ee_placement: 0.0,
        },
        gains: PdGains {
            kp: vector(),
            kd: vector(),
        },
        torque_limits: ControlBounds {
            lower: vector(),
            upper: vector(),
        },
        horizon: 0,
        node_dt: 0.0,
        period: 0.0,
        max_iterations: 0,
        cold_iterations: 0,
        line_search_steps: 0,
        jump: JumpLimits {
            position: 0.0,
            velocity: 0.0,
        },
        columns: ErrorColumns::PLACEHOLDER,
        latency: 0.0,
        contact_share: vector(),
    };

    /// The torque limits `±effort` of the model's joints.
    pub fn effort_limits(model: &Model<NV>) -> ControlBounds<NV> {
        let effort = SVector::<f64, NV>::from_fn(|i, _| model.joints[i].limits.effort);
        ControlBounds {
            lower: -effort,
            upper: effort,
        }
    }

    /// Checks every field; the first problem found.
    pub fn validate(&self) -> Result<(), ConfigError> {
        if !self.weights.is_valid() {
            return Err(ConfigError::Weights);
        }
        PdGains::new(self.gains.kp, self.gains.kd).map_err(|_| ConfigError::Gains)?;
        let b = &self.torque_limits;
        let finite = b.lower.iter().chain(b.upper.iter()).all(|x| x.is_finite());
        if !(b.is_valid() && finite && b.contains(&SVector::zeros())) {
            return Err(ConfigError::TorqueLimits);
        }
        let positive = |x: f64| x.is_finite() && x > 0.0;
        if !(positive(self.node_dt) && positive(self.period)) {
            return Err(ConfigError::TimeStep);
        }
        if self.max_iterations == 0 || self.cold_iterations == 0 {
            return Err(ConfigError::Iterations);
        }
        if !(1..=Settings::box_fddp().line_search_steps).contains(&self.line_search_steps) {
            return Err(ConfigError::LineSearch);
        }
        if !self.jump.is_valid() {
            return Err(ConfigError::JumpLimits);
        }
        let max_latency = MAX_LATENCY_PERIODS as f64 * self.period;
        if !(self.latency.is_finite() && (0.0..=max_latency).contains(&self.latency)) {
            return Err(ConfigError::Latency);
        }
        if !self.contact_share.iter().all(|s| (0.0..=1.0).contains(s)) {
            return Err(ConfigError::ContactShare);
        }
        Ok(())
    }
}

/// Why a controller could not be built.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ConfigError {
    /// A weight is negative or non-finite, or the control weight is not positive.
    Weights,
    /// A PD gain is not finite and positive.
    Gains,
    /// Torque limits are non-finite, disordered, or exclude zero.
    TorqueLimits,
    /// The node step or the period is not finite and positive.
    TimeStep,
    /// An iteration bound is zero.
    Iterations,
    /// The warm tick's line-search length is not in `1..=10`.
    LineSearch,
    /// A jump limit is not positive.
    JumpLimits,
    /// The latency is negative, not finite, or more than [`MAX_LATENCY_PERIODS`] periods.
    Latency,
    /// A contact share is not in `[0, 1]`.
    ContactShare,
    /// The horizon is 0 or more than the controller's capacity.
    Horizon(InvalidHorizon),
    /// The end-effector frame is not one of the model's frames.
    UnknownFrame,
    /// The solver settings are inconsistent.
    SolverSettings,
    /// The optimal-control problem could not be built.
    Problem(ProblemError),
}

impl fmt::Display for ConfigError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ConfigError::Weights => {
                f.write_str("cost weights must be finite and ≥ 0, the control weight > 0")
            }
            ConfigError::Gains => f.write_str("PD gains must be finite and > 0"),
            ConfigError::TorqueLimits => {
                f.write_str("torque limits must be finite, ordered and contain zero")
            }
            ConfigError::TimeStep => f.write_str("node step and period must be finite and > 0"),
            ConfigError::Iterations => f.write_str("iteration bounds must be at least 1"),
            ConfigError::LineSearch => f.write_str("the line search needs 1 to 10 steps"),
            ConfigError::JumpLimits => f.write_str("jump limits must be > 0"),
            ConfigError::Latency => write!(
                f,
                "latency must be finite, ≥ 0 and at most {MAX_LATENCY_PERIODS} periods"
            ),
            ConfigError::ContactShare => f.write_str("contact shares must be in [0, 1]"),
            ConfigError::Horizon(e) => e.fmt(f),
            ConfigError::UnknownFrame => f.write_str("the end-effector frame is not in the model"),
            ConfigError::SolverSettings => f.write_str("inconsistent solver settings"),
            ConfigError::Problem(e) => write!(f, "optimal-control problem: {e}"),
        }
    }
}
