//! `Gmm<D, K>`: a full-covariance Gaussian mixture with precomputed Cholesky factors (eq. 5).

use super::kernel::{ComponentsRef, MixtureRef};
use super::{GmmError, Mixture};

/// The precomputed data of a [`Gmm`], as `gmlmpc-codegen` emits them (scaled space
/// z = (x − offset) ⊙ inv_scale; layout as in [`kernel`](super::kernel)).
#[derive(Clone, Debug, PartialEq)]
pub struct GmmParts<const D: usize, const K: usize> {
    /// ln π_k.
    pub log_weights: [f64; K],
    /// −½(D ln 2π + ln det Σ_k) − Σ_i ln scale_i: the log normaliser of component k for raw x.
    pub log_norms: [f64; K],
    /// μ_k in the scaled space.
    pub means: [[f64; D]; K],
    /// `chol_columns[k][j][i]` = L_k,ij (i ≥ j), the lower Cholesky factor of Σ_k by columns.
    pub chol_columns: [[[f64; D]; D]; K],
    /// `inv_diag[k][j]` = 1 / L_k,jj.
    pub inv_diag: [[f64; D]; K],
    /// Per-feature offset (raw units).
    pub offset: [f64; D],
    /// Per-feature 1 / scale.
    pub inv_scale: [f64; D],
}

impl<const D: usize, const K: usize> GmmParts<D, K> {
    /// Whether every entry is finite, the log-weights are ≤ 0 and the reciprocal diagonals and
    /// inverse scales are > 0.
    const fn is_valid(&self) -> bool {
        let mut k = 0;
        while k < K {
            if !self.log_weights[k].is_finite()
                || self.log_weights[k] > 0.0
                || !self.log_norms[k].is_finite()
            {
                return false;
            }
            let mut j = 0;
            while j < D {
                if !self.means[k][j].is_finite()
                    || !self.inv_diag[k][j].is_finite()
                    || self.inv_diag[k][j] <= 0.0
                {
                    return false;
                }
                let mut i = 0;
                while i < D {
                    if !self.chol_columns[k][j][i].is_finite() {
                        return false;
                    }
                    i += 1;
                }
                j += 1;
            }
            k += 1;
        }
        let mut i = 0;
        while i < D {
            if !self.offset[i].is_finite()
                || !self.inv_scale[i].is_finite()
                || self.inv_scale[i] <= 0.0
            {
                return false;
            }
            i += 1;
        }
        true
    }
}

/// A Gaussian mixture p(x) = Σ_k π_k N(x; μ_k, Σ_k) over D features (eq. 5), evaluated in raw
/// units through its per-feature scaling.
///
/// ```
/// use gmlmpc_core::gmm::{Gmm, GmmParts};
/// // One standard normal in 1-D, no scaling.
/// let log_norm = -0.5 * gmlmpc_core::gmm::kernel::LN_2PI;
/// let gmm: Gmm<1, 1> = Gmm::new(GmmParts {
///     log_weights: [0.0],
///     log_norms: [log_norm],
///     means: [[0.0]],
///     chol_columns: [[[1.0]]],
///     inv_diag: [[1.0]],
///     offset: [0.0],
///     inv_scale: [1.0],
/// })
/// .unwrap();
/// let far = gmm.log_density(&[1.0e3]).unwrap(); // exp would underflow; the log does not
/// assert!((far - (log_norm - 0.5e6)).abs() < 1e-9);
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct Gmm<const D: usize, const K: usize> {
    parts: GmmParts<D, K>,
}

/// A point's log-density and log-responsibilities under a [`Gmm`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Posterior<const K: usize> {
    /// ln p(x).
    pub log_density: f64,
    /// ln γ_k(x) = ln π_k N_k(x) − ln p(x).
    pub log_responsibilities: [f64; K],
}

impl<const K: usize> Posterior<K> {
    /// The responsibilities γ_k(x), summing to 1 (exactly 0 where ln γ_k underflows).
    pub fn responsibilities(&self) -> [f64; K] {
        self.log_responsibilities.map(libm::exp)
    }
}

impl<const D: usize, const K: usize> Gmm<D, K> {
    /// Builds a mixture from precomputed data (usable in a `static` initialiser);
    /// `Err(InvalidModel)` when an entry is non-finite, a log-weight positive, or a reciprocal
    /// diagonal or inverse scale not positive.
    pub const fn new(parts: GmmParts<D, K>) -> Result<Self, GmmError> {
        const {
            assert!(
                D > 0 && K > 0,
                "a mixture needs at least one dimension and one component"
            )
        };
        if parts.is_valid() {
            Ok(Self { parts })
        } else {
            Err(GmmError::InvalidModel)
        }
    }

    /// Copies a slice view of the same D and K into a mixture (e.g. one factorised at run time
    /// by a host tool); `Err(Shape)` when the sizes differ, `Err(InvalidModel)` as [`Gmm::new`].
    pub fn from_mixture_ref(m: &MixtureRef<'_>) -> Result<Self, GmmError> {
        let mut parts = GmmParts {
            log_weights: [0.0; K],
            log_norms: [0.0; K],
            means: [[0.0; D]; K],
            chol_columns: [[[0.0; D]; D]; K],
            inv_diag: [[0.0; D]; K],
            offset: [0.0; D],
            inv_scale: [0.0; D],
        };
        m.copy_to(&mut parts)?;
        Self::new(parts)
    }

    /// The precomputed data.
    pub fn parts(&self) -> &GmmParts<D, K> {
        &self.parts
    }

    /// The slice view every evaluation runs on.
    pub fn as_mixture_ref(&self) -> MixtureRef<'_> {
        let p = &self.parts;
        MixtureRef {
            parts: ComponentsRef {
                dim: D,
                log_weights: &p.log_weights,
                log_norms: &p.log_norms,
                means: p.means.as_flattened(),
                offset: &p.offset,
                inv_scale: &p.inv_scale,
            },
            chol: p.chol_columns.as_flattened().as_flattened(),
            inv_diag: p.inv_diag.as_flattened(),
        }
    }

    /// ln p(x) by log-sum-exp over the components (eq. 5).
    pub fn log_density(&self, x: &[f64; D]) -> Result<f64, GmmError> {
        let (mut point, mut whitened) = ([0.0; D], [[0.0; D]; K]);
        let mut terms = [0.0; K];
        self.as_mixture_ref()
            .log_density(x, &mut point, whitened.as_flattened_mut(), &mut terms)
    }

    /// ln p(x) and the log-responsibilities of every component.
    pub fn posterior(&self, x: &[f64; D]) -> Result<Posterior<K>, GmmError> {
        let (mut point, mut whitened) = ([0.0; D], [[0.0; D]; K]);
        let mut log_responsibilities = [0.0; K];
        let log_density = self.as_mixture_ref().log_responsibilities(
            x,
            &mut point,
            whitened.as_flattened_mut(),
            &mut log_responsibilities,
        )?;
        Ok(Posterior {
            log_density,
            log_responsibilities,
        })
    }

    /// ln N(x; μ_k, Σ_k) of every component, without the weights.
    pub fn component_log_densities(&self, x: &[f64; D]) -> Result<[f64; K], GmmError> {
        let mut out = [0.0; K];
        self.for_each(x, |c| out[c.index] = c.log_density)?;
        Ok(out)
    }

    /// Squared Mahalanobis distance of the scaled point to every component.
    pub fn mahalanobis_sq(&self, x: &[f64; D]) -> Result<[f64; K], GmmError> {
        let mut out = [0.0; K];
        self.for_each(x, |c| out[c.index] = c.mahalanobis_sq)?;
        Ok(out)
    }

    fn for_each(
        &self,
        x: &[f64; D],
        f: impl FnMut(super::kernel::Component<'_>),
    ) -> Result<(), GmmError> {
        let (mut point, mut whitened) = ([0.0; D], [[0.0; D]; K]);
        self.as_mixture_ref()
            .for_each_component(x, &mut point, whitened.as_flattened_mut(), f)
    }
}

impl<const D: usize, const K: usize> Mixture<D> for Gmm<D, K> {
    fn components(&self) -> usize {
        K
    }

    fn log_density(&self, x: &[f64; D]) -> Result<f64, GmmError> {
        Gmm::log_density(self, x)
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::gmm::kernel::LN_2PI;

    /// Two components in 2-D with scaling: N([0,0], diag(1,4)) and N([3,−1], [[2,1],[1,2]]),
    /// π = (0.25, 0.75), x = offset + scale ⊙ z with offset (1, −2), scale (2, 0.5).
    pub(crate) fn two_component() -> Gmm<2, 2> {
        let ln_scale = 2.0_f64.ln() + 0.5_f64.ln();
        let l2 = [
            [2.0_f64.sqrt(), 1.0 / 2.0_f64.sqrt()],
            [0.0, 1.5_f64.sqrt()],
        ];
        let logdet = [4.0_f64.ln(), 3.0_f64.ln()];
        Gmm::new(GmmParts {
            log_weights: [0.25_f64.ln(), 0.75_f64.ln()],
            log_norms: logdet.map(|ld| -0.5 * (2.0 * LN_2PI + ld) - ln_scale),
            means: [[0.0, 0.0], [3.0, -1.0]],
            chol_columns: [[[1.0, 0.0], [0.0, 2.0]], l2],
            inv_diag: [[1.0, 0.5], [1.0 / l2[0][0], 1.0 / l2[1][1]]],
            offset: [1.0, -2.0],
            inv_scale: [0.5, 2.0],
        })
        .unwrap()
    }

    /// The same density written out directly with the 2×2 inverse.
    fn direct(x: [f64; 2]) -> f64 {
        let z = [(x[0] - 1.0) / 2.0, (x[1] + 2.0) / 0.5];
        let n1 =
            (-0.5 * (z[0] * z[0] + z[1] * z[1] / 4.0)).exp() / (2.0 * core::f64::consts::PI * 2.0);
        let u = [z[0] - 3.0, z[1] + 1.0];
        let q = (2.0 * u[0] * u[0] - 2.0 * u[0] * u[1] + 2.0 * u[1] * u[1]) / 3.0;
        let n2 = (-0.5 * q).exp() / (2.0 * core::f64::consts::PI * 3.0_f64.sqrt());
        ((0.25 * n1 + 0.75 * n2) / (2.0 * 0.5)).ln()
    }

    #[test]
    fn log_density_matches_the_direct_formula() {
        let g = two_component();
        for x in [[1.0, -2.0], [7.0, -2.5], [0.0, 0.0], [3.3, -1.1]] {
            let got = g.log_density(&x).unwrap();
            assert!(
                (got - direct(x)).abs() < 1e-12,
                "{x:?}: {got} vs {}",
                direct(x)
            );
        }
    }

    #[test]
    fn responsibilities_sum_to_one_and_match_components() {
        let g = two_component();
        let x = [4.0, -2.2];
        let post = g.posterior(&x).unwrap();
        let r = post.responsibilities();
        assert!((r[0] + r[1] - 1.0).abs() < 1e-15);
        let c = g.component_log_densities(&x).unwrap();
        let lr0 = 0.25_f64.ln() + c[0] - post.log_density;
        assert!((lr0 - post.log_responsibilities[0]).abs() < 1e-12);
        let m = g.mahalanobis_sq(&x).unwrap();
        assert!(m.iter().all(|v| *v >= 0.0));
    }

    #[test]
    fn non_finite_input_is_an_error() {
        let g = two_component();
        assert_eq!(g.log_density(&[f64::NAN, 0.0]), Err(GmmError::NonFinite));
        assert_eq!(
            g.posterior(&[0.0, f64::INFINITY]).err(),
            Some(GmmError::NonFinite)
        );
        assert_eq!(g.log_density(&[1e300, 0.0]), Err(GmmError::Overflow));
    }

    #[test]
    fn invalid_parts_are_rejected() {
        let mut parts = two_component().parts().clone();
        parts.inv_diag[1][0] = 0.0;
        assert_eq!(Gmm::new(parts).err(), Some(GmmError::InvalidModel));
        let mut parts = two_component().parts().clone();
        parts.log_weights[0] = 0.1;
        assert_eq!(Gmm::new(parts).err(), Some(GmmError::InvalidModel));
    }
}
