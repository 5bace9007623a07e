//! `Gmr<DI, DO, K>`: Gaussian mixture regression of DO outputs given DI inputs (eq. 8).

use super::kernel::{ComponentsRef, ConditionTerms, RegressionRef, copy, inverse_form};
use super::{GmmError, GmmParts, Regression};

/// The Cholesky form of a [`Gmr`], as `gmlmpc-codegen` emits it (scaled space; see
/// [`RegressionRef`] for what `cross` and `cond_cov` are); [`Gmr::new`] turns it into the
/// inverse form it evaluates.
#[derive(Clone, Debug, PartialEq)]
pub struct GmrParts<const DI: usize, const DO: usize, const K: usize> {
    /// The input marginal: the inputs' block of every component (its Cholesky factor is the
    /// leading block of the joint one).
    pub input: GmmParts<DI, K>,
    /// μ_k,out.
    pub out_means: [[f64; DO]; K],
    /// B_k = Σ_k,out,in L_k,inᵀ⁻¹ (the joint factor's lower-left block), by columns:
    /// `cross[k][i][o]` = B_k,oi.
    pub cross: [[[f64; DO]; DI]; K],
    /// C_k = Σ_k,out,out − Σ_k,out,in Σ_k,in,in⁻¹ Σ_k,in,out, row-major.
    pub cond_cov: [[[f64; DO]; DO]; K],
    /// Output offsets (raw units).
    pub out_offset: [f64; DO],
    /// Output scales (> 0).
    pub out_scale: [f64; DO],
}

/// E[y | x_in] and Cov[y | x_in] in raw units.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Prediction<const DO: usize> {
    /// E[y | x_in] = Σ_k h_k m_k (eq. 8's E(a)).
    pub mean: [f64; DO],
    /// Σ_k h_k (C_k + (m_k − m)(m_k − m)ᵀ).
    pub cov: [[f64; DO]; DO],
}

/// Everything conditioning yields: the prediction, the GMR weights and the input marginal.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Conditional<const DO: usize, const K: usize> {
    /// Mean and covariance of the conditional mixture.
    pub prediction: Prediction<DO>,
    /// ln h_k(x_in) = ln π_k N(x_in; μ_k,in, Σ_k,in,in) − ln p(x_in).
    pub log_weights: [f64; K],
    /// ln p(x_in).
    pub marginal_log_density: f64,
}

impl<const DO: usize, const K: usize> Conditional<DO, K> {
    /// The GMR weights h_k(x_in), summing to 1.
    pub fn weights(&self) -> [f64; K] {
        self.log_weights.map(libm::exp)
    }
}

/// Gaussian mixture regression p(y | x_in) of a mixture over [x_in, y] (eq. 8), with every
/// factor that does not depend on x_in computed when it is built: the inverse form of
/// [`RegressionRef`] (the columns of L_k,in⁻¹ and of the regression matrix
/// A_k = Σ_k,out,in Σ_k,in,in⁻¹), so that conditioning is matrix–vector products.
#[derive(Clone, Debug, PartialEq)]
pub struct Gmr<const DI: usize, const DO: usize, const K: usize> {
    log_weights: [f64; K],
    log_norms: [f64; K],
    in_means: [[f64; DI]; K],
    inv_factor: [[[f64; DI]; DI]; K],
    regression: [[[f64; DO]; DI]; K],
    offset: [f64; DI],
    inv_scale: [f64; DI],
    out_means: [[f64; DO]; K],
    cond_cov: [[[f64; DO]; DO]; K],
    out_offset: [f64; DO],
    out_scale: [f64; DO],
}

impl<const DI: usize, const DO: usize, const K: usize> Gmr<DI, DO, K> {
    /// Builds a regression from its Cholesky form (usable in a `static` initialiser, where
    /// the inverse form is computed at compile time); `Err(InvalidModel)` on a non-finite entry,
    /// a positive log-weight, a non-positive scale or a non-positive factor diagonal
    /// (finiteness is checked first, so the comparisons see no NaN).
    pub const fn new(parts: GmrParts<DI, DO, K>) -> Result<Self, GmmError> {
        const {
            assert!(
                DI > 0 && DO > 0 && K > 0,
                "a regression needs an input, an output and a component"
            )
        };
        let GmrParts {
            input,
            out_means,
            cross,
            cond_cov,
            out_offset,
            out_scale,
        } = parts;
        let mut inv_factor = [[[0.0; DI]; DI]; K];
        let mut regression = [[[0.0; DO]; DI]; K];
        let mut k = 0;
        while k < K {
            if let Err(e) = inverse_form(
                DI,
                DO,
                input.chol_columns[k].as_flattened(),
                cross[k].as_flattened(),
                inv_factor[k].as_flattened_mut(),
                regression[k].as_flattened_mut(),
            ) {
                return Err(e);
            }
            k += 1;
        }
        Self {
            log_weights: input.log_weights,
            log_norms: input.log_norms,
            in_means: input.means,
            inv_factor,
            regression,
            offset: input.offset,
            inv_scale: input.inv_scale,
            out_means,
            cond_cov,
            out_offset,
            out_scale,
        }
        .validated()
    }

    /// `Ok(self)` when every entry is finite, the log-weights ≤ 0, the inverse factors'
    /// diagonals and the scales > 0, else `Err(InvalidModel)`.
    const fn validated(self) -> Result<Self, GmmError> {
        let finite = all_finite(&self.log_weights)
            && all_finite(&self.log_norms)
            && all_finite(self.in_means.as_flattened())
            && all_finite(self.inv_factor.as_flattened().as_flattened())
            && all_finite(self.regression.as_flattened().as_flattened())
            && all_finite(&self.offset)
            && all_finite(&self.inv_scale)
            && all_finite(self.out_means.as_flattened())
            && all_finite(self.cond_cov.as_flattened().as_flattened())
            && all_finite(&self.out_offset)
            && all_finite(&self.out_scale);
        if !finite {
            return Err(GmmError::InvalidModel);
        }
        let mut k = 0;
        while k < K {
            if self.log_weights[k] > 0.0 {
                return Err(GmmError::InvalidModel);
            }
            let mut j = 0;
            while j < DI {
                if self.inv_factor[k][j][j] <= 0.0 {
                    return Err(GmmError::InvalidModel);
                }
                j += 1;
            }
            k += 1;
        }
        let mut i = 0;
        while i < DI {
            if self.inv_scale[i] <= 0.0 {
                return Err(GmmError::InvalidModel);
            }
            i += 1;
        }
        let mut o = 0;
        while o < DO {
            if self.out_scale[o] <= 0.0 {
                return Err(GmmError::InvalidModel);
            }
            o += 1;
        }
        Ok(self)
    }

    /// Copies a slice view of the same sizes into a regression (e.g. one factorised at run time
    /// by a host tool); `Err(Shape)` when a size differs, `Err(InvalidModel)` as [`Gmr::new`].
    pub fn from_regression_ref(r: &RegressionRef<'_>) -> Result<Self, GmmError> {
        if r.in_dim() != DI || r.out_dim != DO || r.components() != K {
            return Err(GmmError::Shape);
        }
        let mut g = Self {
            log_weights: [0.0; K],
            log_norms: [0.0; K],
            in_means: [[0.0; DI]; K],
            inv_factor: [[[0.0; DI]; DI]; K],
            regression: [[[0.0; DO]; DI]; K],
            offset: [0.0; DI],
            inv_scale: [0.0; DI],
            out_means: [[0.0; DO]; K],
            cond_cov: [[[0.0; DO]; DO]; K],
            out_offset: [0.0; DO],
            out_scale: [0.0; DO],
        };
        r.input.copy_to(
            &mut g.log_weights,
            &mut g.log_norms,
            g.in_means.as_flattened_mut(),
            &mut g.offset,
            &mut g.inv_scale,
        );
        copy(
            r.inv_factor,
            g.inv_factor.as_flattened_mut().as_flattened_mut(),
        );
        copy(
            r.regression,
            g.regression.as_flattened_mut().as_flattened_mut(),
        );
        copy(r.out_means, g.out_means.as_flattened_mut());
        copy(r.cond_cov, g.cond_cov.as_flattened_mut().as_flattened_mut());
        copy(r.out_offset, &mut g.out_offset);
        copy(r.out_scale, &mut g.out_scale);
        g.validated()
    }

    /// The conditional covariance C_k = Σ_k,out,out − Σ_k,out,in Σ_k,in,in⁻¹ Σ_k,in,out of every
    /// component, in raw units (it does not depend on x_in).
    pub fn conditional_covariances(&self) -> [[[f64; DO]; DO]; K] {
        let s = self.out_scale;
        self.cond_cov
            .map(|c| core::array::from_fn(|a| core::array::from_fn(|b| c[a][b] * s[a] * s[b])))
    }

    /// The slice view every evaluation runs on.
    pub fn as_regression_ref(&self) -> RegressionRef<'_> {
        RegressionRef {
            input: ComponentsRef {
                dim: DI,
                log_weights: &self.log_weights,
                log_norms: &self.log_norms,
                means: self.in_means.as_flattened(),
                offset: &self.offset,
                inv_scale: &self.inv_scale,
            },
            out_dim: DO,
            inv_factor: self.inv_factor.as_flattened().as_flattened(),
            regression: self.regression.as_flattened().as_flattened(),
            out_means: self.out_means.as_flattened(),
            cond_cov: self.cond_cov.as_flattened().as_flattened(),
            out_offset: &self.out_offset,
            out_scale: &self.out_scale,
        }
    }

    /// Conditions on the raw input: prediction, GMR weights and marginal log-density.
    pub fn condition(&self, x_in: &[f64; DI]) -> Result<Conditional<DO, K>, GmmError> {
        let mut cov = [[0.0; DO]; DO];
        let (mean, log_weights, marginal_log_density) =
            self.conditioned(x_in, Some(cov.as_flattened_mut()))?;
        Ok(Conditional {
            prediction: Prediction { mean, cov },
            log_weights,
            marginal_log_density,
        })
    }

    /// E[y | x_in] and Cov[y | x_in] (eq. 8).
    pub fn predict(&self, x_in: &[f64; DI]) -> Result<Prediction<DO>, GmmError> {
        self.condition(x_in).map(|c| c.prediction)
    }

    /// E[y | x_in] alone (eq. 8's E(a)): the same mean as [`predict`](Self::predict)'s,
    /// without the covariance's K·DO² terms.
    pub fn predict_mean(&self, x_in: &[f64; DI]) -> Result<[f64; DO], GmmError> {
        self.conditioned(x_in, None).map(|(mean, _, _)| mean)
    }

    /// The kernel's conditioning on its stack workspace: the mean, the log-weights and the
    /// marginal log-density, and the covariance into `cov` when given.
    fn conditioned(
        &self,
        x_in: &[f64; DI],
        cov: Option<&mut [f64]>,
    ) -> Result<([f64; DO], [f64; K], f64), GmmError> {
        let (mut point, mut whitened) = ([0.0; DI], [[0.0; DI]; K]);
        let (mut log_weights, mut weights) = ([0.0; K], [0.0; K]);
        let mut comp_means = [[0.0; DO]; K];
        let mut mean = [0.0; DO];
        let terms = ConditionTerms {
            point: &mut point,
            whitened: whitened.as_flattened_mut(),
            log_weights: &mut log_weights,
            weights: &mut weights,
            comp_means: comp_means.as_flattened_mut(),
        };
        let marginal_log_density = self
            .as_regression_ref()
            .condition(x_in, terms, &mut mean, cov)?;
        Ok((mean, log_weights, marginal_log_density))
    }
}

const fn all_finite(values: &[f64]) -> bool {
    let mut i = 0;
    while i < values.len() {
        if !values[i].is_finite() {
            return false;
        }
        i += 1;
    }
    true
}

impl<const DI: usize, const DO: usize, const K: usize> Regression<DI, DO> for Gmr<DI, DO, K> {
    fn components(&self) -> usize {
        K
    }

    fn marginal_log_density(&self, x_in: &[f64; DI]) -> Result<f64, GmmError> {
        self.conditioned(x_in, None).map(|(_, _, log_p)| log_p)
    }

    fn predict(&self, x_in: &[f64; DI]) -> Result<Prediction<DO>, GmmError> {
        Gmr::predict(self, x_in)
    }

    fn predict_mean(&self, x_in: &[f64; DI]) -> Result<[f64; DO], GmmError> {
        Gmr::predict_mean(self, x_in)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::gmm::kernel::LN_2PI;

    /// One component over [x, y] with Σ = [[4, 2], [2, 3]], μ = (1, −1), no scaling:
    /// E[y | x] = −1 + (2/4)(x − 1), Var = 3 − 1 = 2.
    fn one_component() -> Gmr<1, 1, 1> {
        Gmr::new(GmrParts {
            input: GmmParts {
                log_weights: [0.0],
                log_norms: [-0.5 * (LN_2PI + 4.0_f64.ln())],
                means: [[1.0]],
                chol_columns: [[[2.0]]],
                inv_diag: [[0.5]],
                offset: [0.0],
                inv_scale: [1.0],
            },
            out_means: [[-1.0]],
            cross: [[[1.0]]], // B = Σ_yx / L_x = 2 / 2
            cond_cov: [[[2.0]]],
            out_offset: [0.0],
            out_scale: [1.0],
        })
        .unwrap()
    }

    #[test]
    fn one_component_conditional_is_the_gaussian_formula() {
        let c = one_component().condition(&[5.0]).unwrap();
        assert!((c.prediction.mean[0] - 1.0).abs() < 1e-15);
        assert!((c.prediction.cov[0][0] - 2.0).abs() < 1e-15);
        assert_eq!(c.weights(), [1.0]);
    }

    #[test]
    fn the_mean_alone_is_the_predictions_mean() {
        // Two components over 2 inputs (the mixture tests' scaled pair) and 2 scaled outputs.
        let g = Gmr::<2, 2, 2>::new(GmrParts {
            input: crate::gmm::mixture::tests::two_component().parts().clone(),
            out_means: [[0.5, 1.0], [-1.0, 2.0]],
            cross: [[[0.3, -0.1], [0.1, 0.2]], [[-0.2, 0.0], [0.4, 0.5]]],
            cond_cov: [[[2.0, 0.1], [0.1, 1.0]], [[0.5, 0.0], [0.0, 0.25]]],
            out_offset: [1.0, -1.0],
            out_scale: [2.0, 0.5],
        })
        .unwrap();
        for x in [[1.0, -2.0], [4.0, -2.2], [7.0, -2.5], [2.0, -1.0]] {
            let c = g.condition(&x).unwrap();
            assert!(
                c.weights().iter().all(|&h| h > 1e-6),
                "{x:?}: weights not mixed"
            );
            assert_eq!(g.predict_mean(&x).unwrap(), c.prediction.mean);
        }
        assert_eq!(g.predict_mean(&[f64::NAN, 0.0]), Err(GmmError::NonFinite));
    }

    /// A zero pivot of the input factor makes L_in⁻¹ infinite: rejected, not evaluated.
    #[test]
    fn a_singular_input_factor_is_an_invalid_model() {
        let mut parts = crate::gmm::mixture::tests::two_component().parts().clone();
        parts.chol_columns[1][1][1] = 0.0;
        let g = Gmr::<2, 1, 2>::new(GmrParts {
            input: parts,
            out_means: [[0.0]; 2],
            cross: [[[0.0]; 2]; 2],
            cond_cov: [[[1.0]]; 2],
            out_offset: [0.0],
            out_scale: [1.0],
        });
        assert_eq!(g.err(), Some(GmmError::InvalidModel));
    }

    #[test]
    fn non_finite_input_is_an_error() {
        assert_eq!(
            one_component().predict(&[f64::NAN]),
            Err(GmmError::NonFinite)
        );
    }
}
