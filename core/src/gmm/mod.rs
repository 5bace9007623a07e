//! Gaussian mixtures at run time: the evaluator of gmL-MPC's task selection and parameter
//! prediction (Rakovitis & Mronga, section II-B to II-D).
//!
//! - [`Gmm`] — a full-covariance mixture p(x) = Σ_k π_k N(x; μ_k, Σ_k) (eq. 5): log-density by
//!   log-sum-exp, per-component log-densities, Mahalanobis distances and responsibilities;
//! - [`Gmr`] — Gaussian mixture regression of an output block given the input block: the
//!   conditional mean E[a | e_x] of eq. (8), its covariance, the GMR weights and the input
//!   marginal's log-density;
//! - [`LoglikWindow`] — the mean log-likelihood over the last N samples of eq. (6);
//! - [`baked`] — the mixtures baked into `static` data at build time, one GMM_A and one GMM_B per
//!   task with the task's known damping and stiffness (eq. 7);
//! - [`kernel`] — the slice-based evaluation that all of the above run on (and that host tools
//!   call for mixtures whose size is known only at run time).
//!
//! Every mixture is built from data precomputed by `gmlmpc-codegen`: log-weights, means, the
//! lower Cholesky factors of the covariances (as columns) with the reciprocals of their diagonals,
//! the log normalisers, and the per-feature scaling z = (x − offset) / scale. Callers pass raw
//! units; the densities are densities of x (they include −Σ ln scale). A [`Gmr`] turns its
//! Cholesky form into products with fixed matrices when it is built (the inverse input factors
//! L_k,in⁻¹ and the regression matrices A_k, at compile time for a baked `static`), so nothing
//! is inverted at run time. Nothing here allocates or panics on run-time input: non-finite input
//! is an error.

pub mod baked;
mod error;
mod gmr;
pub mod kernel;
mod mixture;
mod window;

pub use error::GmmError;
pub use gmr::{Conditional, Gmr, GmrParts, Prediction};
pub use mixture::{Gmm, GmmParts, Posterior};
pub use window::LoglikWindow;

/// A mixture over `D` dimensions whose number of components is erased, so mixtures of different
/// K can sit in one `static` bank (GMM_B of eq. 6).
pub trait Mixture<const D: usize>: Sync {
    /// Number of components K.
    fn components(&self) -> usize;
    /// log p(x) of a raw point (eq. 5).
    fn log_density(&self, x: &[f64; D]) -> Result<f64, GmmError>;
}

/// A mixture regression from `DI` inputs to `DO` outputs with K erased (GMM_A of eq. 8).
pub trait Regression<const DI: usize, const DO: usize>: Sync {
    /// Number of components K.
    fn components(&self) -> usize;
    /// log p(x_in) under the input marginal.
    fn marginal_log_density(&self, x_in: &[f64; DI]) -> Result<f64, GmmError>;
    /// E[y | x_in] and Cov[y | x_in] of the conditional mixture (eq. 8), in raw units.
    fn predict(&self, x_in: &[f64; DI]) -> Result<Prediction<DO>, GmmError>;
    /// E[y | x_in] alone, the same as [`predict`](Self::predict)'s mean (what eq. 8 uses).
    fn predict_mean(&self, x_in: &[f64; DI]) -> Result<[f64; DO], GmmError>;
}
