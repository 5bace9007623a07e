//! An [`Evaluator`] over core's const-generic [`Gmm`] and [`Gmr`], copied from codegen's
//! factorisations at run time, so the fixture checks exercise the types the build bakes.

use gmlmpc_codegen::gmm_factor::{FactorisedGmm, FactorisedGmr};
use gmlmpc_core::gmm::{Gmm, GmmError, Gmr};
use gmlmpc_models_gen::gmm_fixture::{
    Evaluator, InverseForm, PointEval, mixture_ref, regression_ref,
};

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
        let inverse = InverseForm::new(regression)?;
        Ok(Self {
            gmm: Box::new(Gmm::from_mixture_ref(&mixture_ref(mixture)?)?),
            gmr: Box::new(Gmr::from_regression_ref(&regression_ref(
                regression, &inverse,
            )?)?),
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
