//! The mixtures baked into `static` data at build time by `gmlmpc-codegen` from the model files
//! in `models/gmm/` (or `$GMLMPC_MODELS_DIR/gmm/`): for each task a GMM_A over [e_x, a] for the
//! GMR update of eq. (8), a GMM_B over e_x for the task score of eq. (6), and the task's known
//! damping and stiffness for eq. (7); plus the single mixtures of the lgmmMPC baseline (the
//! all-task one, and any trained on one task only).
//! With no model files the bank is empty. The generated source names everything by full path, so
//! other crates can bake and `include!` mixtures of their own the same way (the tests do).
//!
//! [`EX_DIM`] and [`A_DIM`] are the sizes every baked mixture shares (24 and 7 when none is
//! baked); each static keeps its own number of components, so the bank holds trait objects.

use super::{Mixture, Regression};

/// A task's known environment, used by eq. (7).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct KnownEnvironment {
    /// Damping b (kg/s).
    pub damping: f64,
    /// Stiffness κ (kg/s²).
    pub stiffness: f64,
}

/// One known task's models, over `EX` task errors with `DA` GMR outputs: this build's
/// [`EX_DIM`] and [`A_DIM`] by default (another crate that bakes mixtures of its own with
/// the same codegen names its own sizes).
#[derive(Clone, Copy)]
pub struct TaskModels<const EX: usize = EX_DIM, const DA: usize = A_DIM> {
    /// Task name, from the model files.
    pub task: &'static str,
    /// GMM_A: E[a | e_x] by GMR (eq. 8).
    pub gmm_a: &'static dyn Regression<EX, DA>,
    /// GMM_B: ln p(e_x) for the task score (eq. 6).
    pub gmm_b: &'static dyn Mixture<EX>,
    /// The task's known damping and stiffness (eq. 7).
    pub known: KnownEnvironment,
}

/// A single mixture of the lgmmMPC baseline, over `EX` task errors with `DA` GMR outputs.
#[derive(Clone, Copy)]
pub struct SingleModel<const EX: usize = EX_DIM, const DA: usize = A_DIM> {
    /// `all` for the all-task mixture, else the task it is trained on (e.g. `push`, `doorf`).
    pub task: &'static str,
    /// E[a | e_x] by GMR.
    pub regression: &'static dyn Regression<EX, DA>,
}

include!(concat!(env!("OUT_DIR"), "/gmm_baked.rs"));
