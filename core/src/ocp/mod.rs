//! The optimal-control problem: action models (running and terminal nodes) and the shooting
//! problem of fixed horizon that the solvers of [`crate::solver`] work on; cost terms and the
//! robot's forward-dynamics action model.

mod action;
mod cost;
mod frame_costs;
mod free_fwd;
mod lq;
mod problem;
mod reaching;

pub use action::{
    ActionDerivatives, ActionModel, ControlBounds, ModelError, TerminalDerivatives, TerminalModel,
};
pub use cost::{
    ControlRegularisation, Cost, CostInput, FrameKinematics, FrameTranslation, StateBounds,
    StateRegularisation,
};
pub use frame_costs::{FramePlacement, FrameVelocity};
pub use free_fwd::{FreeFwdData, FreeFwdEuler, Integrator, NodeContact, TerminalCosts};
pub use lq::{ActionModelLq, TerminalCostLq};
pub use problem::{InvalidHorizon, Problem, ProblemError};
pub use reaching::{Reaching, ReachingCosts, ReachingTerminalCosts};

#[cfg(test)]
mod fd_tests;
