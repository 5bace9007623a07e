//! A full-covariance Gaussian mixture (paper eq. 5) in the standardised space, with the
//! precision Cholesky factors the E-step uses.

use super::linalg::{cholesky, precision_cholesky};

/// Weights, means and covariances of `k` components in `d` dimensions, plus `U_k = L_k⁻ᵀ` and
/// `log det U_k = −½ log det Σ_k`.
#[derive(Clone, Debug, PartialEq)]
pub struct Mixture {
    /// Dimension.
    pub d: usize,
    /// Number of components.
    pub k: usize,
    /// `[k]`, summing to 1.
    pub weights: Vec<f64>,
    /// `[k][d]`, flattened.
    pub means: Vec<f64>,
    /// `[k][d][d]`, flattened row-major, symmetric.
    pub covariances: Vec<f64>,
    /// `[k][d][d]` upper-triangular precision Cholesky factors, flattened row-major.
    pub prec_chol: Vec<f64>,
    /// `[k]`: `Σ_j log U_k,jj`.
    pub log_det_prec_chol: Vec<f64>,
}

impl Mixture {
    /// Builds the mixture and its factors; `None` when a covariance is not positive definite.
    pub fn new(
        d: usize,
        weights: Vec<f64>,
        means: Vec<f64>,
        covariances: Vec<f64>,
    ) -> Option<Self> {
        let k = weights.len();
        let mut prec_chol = Vec::with_capacity(k * d * d);
        let mut log_det_prec_chol = Vec::with_capacity(k);
        for c in covariances.chunks(d * d) {
            let u = precision_cholesky(&cholesky(c, d)?, d);
            log_det_prec_chol.push((0..d).map(|j| u[j * d + j].ln()).sum());
            prec_chol.extend(u);
        }
        Some(Self {
            d,
            k,
            weights,
            means,
            covariances,
            prec_chol,
            log_det_prec_chol,
        })
    }

    /// Mean of component `c`.
    pub fn mean(&self, c: usize) -> &[f64] {
        &self.means[c * self.d..][..self.d]
    }

    /// Covariance of component `c`, row-major.
    pub fn covariance(&self, c: usize) -> &[f64] {
        &self.covariances[c * self.d * self.d..][..self.d * self.d]
    }
}
