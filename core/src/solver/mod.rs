//! Feasibility-driven DDP solvers: FDDP (Mastalli et al., "Crocoddyl: An Efficient and
//! Versatile Framework for Multi-Contact Optimal Control", ICRA 2020, arXiv:1909.04947) and
//! BoxFDDP with a projected-Newton box QP for control limits (Mastalli et al., "A
//! Feasibility-Driven Approach to Control-Limited DDP", Autonomous Robots 2022,
//! arXiv:2010.00411), step for step as Crocoddyl 3.x does them.
//!
//! One [`Solver`] owns every array it needs, sized by const generics, so it is built once and
//! reused every control tick (box it on a host: at `NX = 20`, `NU = 10`, `H = 50` it is about
//! a megabyte). `H` is a capacity: the solver solves a [`Problem`](crate::ocp::Problem) of any
//! horizon `1 ≤ T ≤ H` (the problem's [`horizon`](crate::ocp::Problem::horizon)), from a
//! guess of the same horizon ([`Trajectory::constant_over`]), and every loop of a solve runs
//! over the `T` nodes, so a solve at `T` costs the same whatever the capacity. A solve performs at most `max_iter` iterations, each with at most one
//! derivative evaluation, a bounded number of backward passes (regularisation retries) and
//! at most ten forward passes.
//!
//! ```
//! use gmlmpc_core::ocp::{ActionModelLq, Problem, TerminalCostLq};
//! use gmlmpc_core::solver::{Fddp, Trajectory};
//! use nalgebra::{SMatrix, SVector};
//!
//! // A double integrator driven to the origin.
//! let node = ActionModelLq::<2, 1> {
//!     a: SMatrix::<f64, 2, 2>::new(1.0, 0.1, 0.0, 1.0),
//!     b: SMatrix::<f64, 2, 1>::new(0.0, 0.1),
//!     c: SVector::zeros(),
//!     q: SMatrix::identity(),
//!     r: SMatrix::identity() * 0.1,
//!     n: SMatrix::zeros(),
//!     q_lin: SVector::zeros(),
//!     r_lin: SVector::zeros(),
//!     bounds: None,
//! };
//! let terminal = TerminalCostLq { q: SMatrix::identity() * 10.0, q_lin: SVector::zeros() };
//! let x0 = SVector::<f64, 2>::new(1.0, 0.0);
//! let mut problem = Problem::<_, _, 2, 1, 20>::new(x0, [node; 20], terminal).unwrap();
//! let mut solver = Fddp::<2, 1, 20>::new();
//! solver.set_trajectory(&Trajectory::constant(x0, SVector::zeros()));
//! let stats = solver.solve(&mut problem, false).unwrap();
//! assert!(stats.converged());
//! ```

mod backward;
mod box_fddp;
mod box_qp;
mod dense;
mod fddp;
mod q_function;
mod trajectory;

pub use box_fddp::{BoxFddp, BoxFddpVariant};
pub use box_qp::{BoxQpSettings, BoxQpSolution, NotPositiveDefinite, box_qp};
pub use fddp::{Fddp, FddpVariant, Solver, Variant};
pub use trajectory::Trajectory;

use crate::ocp::{ModelError, ProblemError};

/// Why a solve failed. The trajectory held by the solver is left at its last accepted iterate.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SolverError {
    /// The problem is ill-posed (non-finite `x0`, disordered control bounds).
    Problem(ProblemError),
    /// The initial guess has a NaN or infinite entry.
    NonFiniteGuess,
    /// The initial guess's horizon is not the problem's.
    Horizon {
        /// The problem's horizon.
        problem: usize,
        /// The guess's.
        guess: usize,
    },
    /// The settings are inconsistent (see [`Settings::is_valid`]).
    InvalidSettings,
    /// An action model failed at the initial guess or while computing derivatives.
    Model(ModelError),
    /// The backward pass failed (Cholesky of `Quu` or a non-finite value function) even at
    /// the maximum regularisation.
    NotPositiveDefinite,
}

impl From<ProblemError> for SolverError {
    fn from(e: ProblemError) -> Self {
        SolverError::Problem(e)
    }
}

impl From<ModelError> for SolverError {
    fn from(e: ModelError) -> Self {
        SolverError::Model(e)
    }
}

impl core::fmt::Display for SolverError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            SolverError::Problem(e) => write!(f, "ill-posed problem: {e}"),
            SolverError::NonFiniteGuess => f.write_str("the initial guess has a non-finite entry"),
            SolverError::Horizon { problem, guess } => write!(
                f,
                "the initial guess has {guess} nodes, the problem {problem}"
            ),
            SolverError::InvalidSettings => f.write_str("inconsistent solver settings"),
            SolverError::Model(e) => write!(f, "action model failed: {e}"),
            SolverError::NotPositiveDefinite => {
                f.write_str("backward pass failed at the maximum regularisation")
            }
        }
    }
}

/// Solver settings; the defaults are Crocoddyl's (`Settings::fddp`, `Settings::box_fddp`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Settings {
    /// Iteration bound of one solve (iterations = backward passes that succeeded).
    pub max_iter: usize,
    /// Convergence threshold on `|d₁ + ½d₂|` (the expected decrease of a full step).
    pub th_stop: f64,
    /// A step is accepted regardless of the decrease when `|d₁| < th_grad`.
    pub th_grad: f64,
    /// Armijo fraction of the expected decrease a step must achieve.
    pub th_acceptstep: f64,
    /// Fraction of a predicted ascent tolerated while infeasible.
    pub th_acceptnegstep: f64,
    /// Line-search step lengths are `1, ½, …, 2^−(line_search_steps−1)`, at most 10.
    pub line_search_steps: usize,
    /// Lower bound and starting value of the regularisation (unless `init_reg` is set).
    pub reg_min: f64,
    /// Upper bound of the regularisation; reaching it ends the solve.
    pub reg_max: f64,
    /// Factor of each regularisation increase and decrease.
    pub reg_factor: f64,
    /// Regularisation at the start of a solve (`None`: `reg_min`).
    pub init_reg: Option<f64>,
    /// A step longer than this decreases the regularisation.
    pub th_stepdec: f64,
    /// A step not longer than this increases the regularisation.
    pub th_stepinc: f64,
    /// Settings of the box QP of BoxFDDP.
    pub qp: BoxQpSettings,
}

impl Settings {
    /// Crocoddyl's `SolverFDDP` defaults (th_stop 1e-9).
    pub const fn fddp() -> Self {
        Settings {
            max_iter: 100,
            th_stop: 1e-9,
            th_grad: 1e-12,
            th_acceptstep: 0.1,
            th_acceptnegstep: 2.0,
            line_search_steps: 10,
            reg_min: 1e-9,
            reg_max: 1e9,
            reg_factor: 10.0,
            init_reg: None,
            th_stepdec: 0.5,
            th_stepinc: 0.01,
            qp: BoxQpSettings {
                max_iter: 100,
                th_acceptstep: 0.1,
                th_grad: 1e-5,
                reg: 0.0,
            },
        }
    }

    /// Crocoddyl's `SolverBoxFDDP` defaults (th_stop 5e-5, otherwise as FDDP).
    pub const fn box_fddp() -> Self {
        let mut s = Self::fddp();
        s.th_stop = 5e-5;
        s
    }

    /// Whether the settings make a bounded, meaningful solve: positive `reg_min ≤ reg_max`,
    /// `reg_factor > 1`, 1 to 10 line-search steps, finite positive thresholds.
    pub fn is_valid(&self) -> bool {
        let positive = |v: f64| v.is_finite() && v > 0.0;
        positive(self.reg_min)
            && positive(self.reg_max)
            && self.reg_min <= self.reg_max
            && self.reg_factor.is_finite()
            && self.reg_factor > 1.0
            && self
                .init_reg
                .is_none_or(|r| positive(r) && r <= self.reg_max)
            && (1..=10).contains(&self.line_search_steps)
            && self.th_stop.is_finite()
            && self.th_stop >= 0.0
            && self.th_grad.is_finite()
            && self.th_acceptstep.is_finite()
            && self.th_acceptnegstep.is_finite()
            && self.th_stepdec.is_finite()
            && self.th_stepinc.is_finite()
            && self.qp.th_grad.is_finite()
            && self.qp.th_acceptstep.is_finite()
            && self.qp.reg.is_finite()
            && self.qp.reg >= 0.0
    }
}

/// Why a solve ended without an error.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Termination {
    /// The iterate is feasible and `|d₁ + ½d₂| < th_stop`.
    Converged,
    /// `max_iter` iterations were performed.
    IterationLimit,
    /// The line search kept failing until the regularisation reached `reg_max`.
    RegularisationLimit,
}

/// Time spent in each phase of a solve, in nanoseconds of the supplied [`Clock`] (zero
/// without one).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct PhaseTimes {
    /// Derivatives of every node (`calc_diff`) and the gaps.
    pub derivatives_ns: u64,
    /// Backward passes, regularisation retries included.
    pub backward_ns: u64,
    /// Forward passes of the line search.
    pub forward_ns: u64,
    /// The whole solve.
    pub total_ns: u64,
}

/// What a solve did.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Stats {
    /// Why it ended.
    pub termination: Termination,
    /// Iterations performed (backward passes that succeeded; Crocoddyl's `iter` + 1 on
    /// convergence).
    pub iterations: usize,
    /// Iterations whose line search accepted a step (`iterations − accepted` kept their
    /// iterate).
    pub accepted: usize,
    /// Cost of the initial guess.
    pub initial_cost: f64,
    /// Cost of the returned trajectory.
    pub cost: f64,
    /// `|d₁ + ½d₂|` of the last iteration.
    pub stop: f64,
    /// ∞-norm of the gaps of the returned trajectory.
    pub gap_norm: f64,
    /// Whether the returned trajectory is marked feasible (a full rollout from `x0`).
    pub feasible: bool,
    /// Regularisation at the end.
    pub reg: f64,
    /// Step length of the last iteration.
    pub step: f64,
    /// Time per phase.
    pub time: PhaseTimes,
}

impl Stats {
    /// Whether the solve met the stopping rule.
    pub fn converged(&self) -> bool {
        self.termination == Termination::Converged
    }
}

/// One iteration, as reported to an observer of [`Solver::solve_with`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IterationInfo {
    /// Iteration index, from 0.
    pub iteration: usize,
    /// Cost after the iteration (unchanged if the step was rejected).
    pub cost: f64,
    /// `|d₁ + ½d₂|` of this iteration's direction.
    pub stop: f64,
    /// The accepted step length, or the last one tried if none was accepted.
    pub step: f64,
    /// Decrease the local model predicts for that step, `α (d₁ + ½ α d₂)`.
    pub expected_decrease: f64,
    /// Whether a step was accepted.
    pub accepted: bool,
    /// Regularisation after the iteration's update.
    pub reg: f64,
    /// ∞-norm of the gaps of the iterate the direction was computed at.
    pub gap_norm: f64,
    /// Whether the iterate the direction was computed at was marked feasible.
    pub was_feasible: bool,
}

/// A monotonic clock the host supplies to time the phases of a solve.
pub trait Clock {
    /// Nanoseconds since an arbitrary origin.
    fn now_ns(&self) -> u64;
}

/// No clock: every phase time is zero.
#[derive(Clone, Copy, Debug, Default)]
pub struct NoClock;

impl Clock for NoClock {
    fn now_ns(&self) -> u64 {
        0
    }
}

#[cfg(test)]
mod tests;
