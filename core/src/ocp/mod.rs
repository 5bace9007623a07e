//! The optimal-control problem: action models (running and terminal nodes) and the shooting
//! problem of fixed horizon that the solvers of [`crate::solver`] work on.

mod action;
mod lq;
mod problem;

pub use action::{
    ActionDerivatives, ActionModel, ControlBounds, ModelError, TerminalDerivatives, TerminalModel,
};
pub use lq::{ActionModelLq, TerminalCostLq};
pub use problem::{Problem, ProblemError};
