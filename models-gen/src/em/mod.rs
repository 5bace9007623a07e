//! EM training of full-covariance Gaussian mixtures (paper eq. 5) with K chosen on a grid.
//!
//! Pipeline ([`train::train`]): load the selected CSV columns ([`data`], [`columns`]),
//! standardise them ([`scaling`]), lay them out for streaming ([`samples`]), then for every K
//! and restart: an initialisation (k-means++ and Lloyd, [`kmeans`], or random samples,
//! [`fit::Start`]), an initial M-step, and E/M iterations
//! ([`estep`], [`mstep`], [`fit`]) until the mean log-likelihood changes by less than `tol`;
//! keep the best restart, score it in raw units and choose K by BIC or held-out likelihood
//! ([`grid`]).
//!
//! Semantics match scikit-learn's `GaussianMixture(covariance_type='full')`: `reg_covar` is
//! added in **raw units** to every covariance diagonal in every M-step (the initial one too),
//! `tol` bounds the change of the mean per-sample lower bound. Fitting happens in the
//! standardised space with the equivalent per-feature regularisation `reg / s_j²`
//! ([`scaling`]); only the initialisation differs (k-means also on standardised features, not
//! only on raw ones, and restarts cycling through three kinds of initialisation, [`fit::Init`]).

pub mod columns;
pub mod data;
pub mod error;
pub mod estep;
pub mod fit;
pub mod grid;
pub mod kernel;
pub mod kmeans;
pub mod linalg;
pub mod mixture;
pub mod mstep;
pub mod samples;
pub mod scaling;
pub mod train;

pub use error::TrainError;
