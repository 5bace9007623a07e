//! Core's const-generic [`Gmm`] and [`Gmr`] built from codegen's factorisations at run time, and
//! an [`Evaluator`] over them, so the fixture checks exercise the types the build bakes.

use gmlmpc_codegen::gmm_factor::{FactorisedGmm, FactorisedGmr};
use gmlmpc_core::gmm::{Gmm, GmmError, GmmParts, Gmr, GmrParts};
use gmlmpc_models_gen::gmm_fixture::{Evaluator, PointEval};

fn arr<const N: usize>(v: &[f64]) -> [f64; N] {
    v.try_into().expect("length matches the const size")
}

fn arr2<const A: usize, const B: usize>(v: &[f64]) -> [[f64; B]; A] {
    assert_eq!(v.len(), A * B);
    core::array::from_fn(|i| arr(&v[i * B..(i + 1) * B]))
}

fn arr3<const A: usize, const B: usize, const C: usize>(v: &[f64]) -> [[[f64; C]; B]; A] {
    assert_eq!(v.len(), A * B * C);
    core::array::from_fn(|i| arr2(&v[i * B * C..(i + 1) * B * C]))
}

/// [`GmmParts`] of a factorised mixture; panics when D or K do not match.
pub fn gmm_parts<const D: usize, const K: usize>(g: &FactorisedGmm) -> GmmParts<D, K> {
    assert_eq!((g.dim, g.components()), (D, K));
    GmmParts {
        log_weights: arr(&g.log_weights),
        log_norms: arr(&g.log_norms),
        means: arr2(&g.means),
        chol_columns: arr3(&g.chol_columns),
        inv_diag: arr2(&g.inv_diag),
        offset: arr(&g.offset),
        inv_scale: arr(&g.inv_scale),
    }
}

/// [`GmrParts`] of a factorised regression; panics when the sizes do not match.
pub fn gmr_parts<const DI: usize, const DO: usize, const K: usize>(
    r: &FactorisedGmr,
) -> GmrParts<DI, DO, K> {
    assert_eq!(r.out_dim, DO);
    GmrParts {
        input: gmm_parts(&r.input),
        out_means: arr2(&r.out_means),
        cross: arr3(&r.cross),
        cond_cov: arr3(&r.cond_cov),
        out_offset: arr(&r.out_offset),
        out_scale: arr(&r.out_scale),
    }
}

/// A fixture evaluator over core's const-generic types: a mixture over D = DI + DO dimensions
/// and its regression of the last DO on the first DI.
pub struct ConstEvaluator<const D: usize, const DI: usize, const DO: usize, const K: usize> {
    /// The whole mixture.
    pub gmm: Box<Gmm<D, K>>,
    /// The regression.
    pub gmr: Box<Gmr<DI, DO, K>>,
}

impl<const D: usize, const DI: usize, const DO: usize, const K: usize>
    ConstEvaluator<D, DI, DO, K>
{
    /// Builds both from codegen's factorisations (inputs must be the leading DI dimensions).
    pub fn new(mixture: &FactorisedGmm, regression: &FactorisedGmr) -> Result<Self, GmmError> {
        const { assert!(D == DI + DO) };
        Ok(Self {
            gmm: Box::new(Gmm::new(gmm_parts(mixture))?),
            gmr: Box::new(Gmr::new(gmr_parts(regression))?),
        })
    }
}

impl<const D: usize, const DI: usize, const DO: usize, const K: usize> Evaluator
    for ConstEvaluator<D, DI, DO, K>
{
    fn point(&self, x: &[f64]) -> Result<PointEval, GmmError> {
        let x: &[f64; D] = x.try_into().map_err(|_| GmmError::Shape)?;
        let x_in: &[f64; DI] = x[..DI].try_into().map_err(|_| GmmError::Shape)?;
        let posterior = self.gmm.posterior(x)?;
        let conditional = self.gmr.condition(x_in)?;
        Ok(PointEval {
            loglik: posterior.log_density,
            component_loglik: self.gmm.component_log_densities(x)?.to_vec(),
            mahalanobis_sq: self.gmm.mahalanobis_sq(x)?.to_vec(),
            log_resp: posterior.log_responsibilities.to_vec(),
            marginal_loglik: conditional.marginal_log_density,
            gmr_log_weights: conditional.log_weights.to_vec(),
            gmr_mean: conditional.prediction.mean.to_vec(),
            gmr_cov: conditional.prediction.cov.as_flattened().to_vec(),
        })
    }

    fn component_cond_cov(&self) -> Vec<Vec<f64>> {
        self.gmr
            .conditional_covariances()
            .iter()
            .map(|c| c.as_flattened().to_vec())
            .collect()
    }
}
