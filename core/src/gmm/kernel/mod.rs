//! The slice-based evaluation that every mixture type runs on.
//!
//! [`MixtureRef`] and [`RegressionRef`] borrow a mixture's precomputed data as flat slices; the
//! const-generic [`Gmm`](super::Gmm) and [`Gmr`](super::Gmr) lend theirs, and host tools build
//! them over mixtures whose size is known only at run time (the fixture verifier), so both run
//! the same arithmetic. The caller provides the scratch space, so nothing allocates. The
//! evaluations are `#[inline(always)]` so that the const-generic callers get them with their
//! sizes as constants (out of line, they would run with a run-time d).
//!
//! Layout, for K components over d dimensions (all in the scaled space z = (x − offset)/scale):
//! - `log_weights[k]` = ln π_k, `log_norms[k]` = −½(d ln 2π + ln det Σ_k) − Σ_i ln scale_i;
//! - `means[k·d + i]` = μ_k,i;
//! - `chol[k·d·d + j·d + i]` = L_k,ij for i ≥ j: column j of the lower Cholesky factor
//!   Σ_k = L_k L_kᵀ (entries above the diagonal are not read); `inv_diag[k·d + j]` = 1 / L_k,jj.

use super::GmmError;

mod regression;
pub use regression::{ConditionTerms, RegressionRef, inverse_form};

/// ln(2π).
pub const LN_2PI: f64 = 1.837_877_066_409_345_5;

/// What every borrowed mixture has: K components over d (input) dimensions in the scaled space
/// z = (x − offset) ⊙ inv_scale, laid out as in the [module](self). The mixture that borrows it
/// ([`MixtureRef::new`], [`RegressionRef::new`]) checks that the lengths fit.
#[derive(Clone, Copy, Debug)]
pub struct ComponentsRef<'a> {
    /// d ≥ 1.
    pub dim: usize,
    /// ln π_k (K ≥ 1).
    pub log_weights: &'a [f64],
    /// The log-normaliser of component k for raw x (K).
    pub log_norms: &'a [f64],
    /// μ_k in the scaled space (K·d).
    pub means: &'a [f64],
    /// Per-feature offset, raw units (d).
    pub offset: &'a [f64],
    /// Per-feature 1 / scale (d).
    pub inv_scale: &'a [f64],
}

/// A borrowed mixture of any size: its components and their Cholesky factors; see the
/// [module](self) for the layout.
#[derive(Clone, Copy, Debug)]
pub struct MixtureRef<'a> {
    pub(crate) parts: ComponentsRef<'a>,
    pub(crate) chol: &'a [f64],
    pub(crate) inv_diag: &'a [f64],
}

/// One component's terms at a point, handed to [`MixtureRef::for_each_component`]'s callback.
#[derive(Clone, Copy, Debug)]
pub struct Component<'s> {
    /// Component index k.
    pub index: usize,
    /// ln π_k.
    pub log_weight: f64,
    /// ln N(x; μ_k, Σ_k) in raw units (without the weight).
    pub log_density: f64,
    /// Squared Mahalanobis distance (z − μ_k)ᵀ Σ_k⁻¹ (z − μ_k).
    pub mahalanobis_sq: f64,
    /// The whitened residual w = L_k⁻¹ (z − μ_k).
    pub whitened: &'s [f64],
}

impl<'a> ComponentsRef<'a> {
    /// Whether the lengths describe `log_weights.len() ≥ 1` components over `dim ≥ 1`
    /// dimensions.
    pub(crate) fn fits(&self) -> bool {
        let (k, d) = (self.components(), self.dim);
        d > 0
            && k > 0
            && self.log_norms.len() == k
            && self.means.len() == k * d
            && self.offset.len() == d
            && self.inv_scale.len() == d
    }

    /// Number of components K.
    pub fn components(&self) -> usize {
        self.log_weights.len()
    }

    /// Dimension d.
    pub fn dim(&self) -> usize {
        self.dim
    }

    /// Copies the data into fixed-size storage of the same sizes (`means` K·d, `offset` and
    /// `inv_scale` d; the caller has checked d and K).
    pub(crate) fn copy_to(
        &self,
        log_weights: &mut [f64],
        log_norms: &mut [f64],
        means: &mut [f64],
        offset: &mut [f64],
        inv_scale: &mut [f64],
    ) {
        copy(self.log_weights, log_weights);
        copy(self.log_norms, log_norms);
        copy(self.means, means);
        copy(self.offset, offset);
        copy(self.inv_scale, inv_scale);
    }

    /// z = (x − offset) ⊙ inv_scale into `point` (both of length d by the callers' checks);
    /// `Err(NonFinite)` when `x` has a NaN or infinity.
    #[inline(always)]
    fn scale(&self, x: &[f64], point: &mut [f64]) -> Result<(), GmmError> {
        let scaling = self.offset.iter().zip(self.inv_scale);
        for ((zi, &xi), (&o, &s)) in point.iter_mut().zip(x).zip(scaling) {
            if !xi.is_finite() {
                return Err(GmmError::NonFinite);
            }
            *zi = (xi - o) * s;
        }
        Ok(())
    }

    /// Calls `f` with every component's terms from its whitened residual w_k (`whitened`, K
    /// chunks of d): ‖w_k‖² is the squared Mahalanobis distance. `Err(Overflow)` at the first
    /// distance that overflows (`f` has been called for the components before it).
    #[inline(always)]
    fn emit<F>(&self, whitened: &[f64], mut f: F) -> Result<(), GmmError>
    where
        F: FnMut(Component<'_>),
    {
        let components = self
            .log_weights
            .iter()
            .zip(self.log_norms)
            .zip(whitened.chunks_exact(self.dim));
        for (index, ((&log_weight, &log_norm), w)) in components.enumerate() {
            let mahalanobis_sq = norm_sq(w);
            if !mahalanobis_sq.is_finite() {
                return Err(GmmError::Overflow);
            }
            f(Component {
                index,
                log_weight,
                log_density: log_norm - 0.5 * mahalanobis_sq,
                mahalanobis_sq,
                whitened: w,
            });
        }
        Ok(())
    }

    /// Writes every component's ln π_k + ln N_k (raw units) into `log_terms` (K) from its
    /// whitened residual (as [`emit`](Self::emit)); `Err(Overflow)` at the first distance that
    /// overflows.
    #[inline(always)]
    fn write_log_terms(&self, whitened: &[f64], log_terms: &mut [f64]) -> Result<(), GmmError> {
        self.emit(whitened, |c| {
            if let Some(t) = log_terms.get_mut(c.index) {
                *t = c.log_weight + c.log_density;
            }
        })
    }
}

impl<'a> MixtureRef<'a> {
    /// Borrows a mixture of `parts` with the Cholesky factors `chol` (K·d·d) and their
    /// reciprocal diagonals `inv_diag` (K·d) laid out as in the [module](self); `Err(Shape)`
    /// when the lengths do not describe K ≥ 1 components over d ≥ 1 dimensions.
    pub fn new(
        parts: ComponentsRef<'a>,
        chol: &'a [f64],
        inv_diag: &'a [f64],
    ) -> Result<Self, GmmError> {
        let (k, d) = (parts.components(), parts.dim);
        if parts.fits() && chol.len() == k * d * d && inv_diag.len() == k * d {
            Ok(Self {
                parts,
                chol,
                inv_diag,
            })
        } else {
            Err(GmmError::Shape)
        }
    }

    /// Dimension d.
    pub fn dim(&self) -> usize {
        self.parts.dim
    }

    /// Copies the data into fixed-size storage of the same sizes (of [`Gmm`](super::Gmm)'s
    /// parts); `Err(Shape)` when d or K differ.
    pub(crate) fn copy_to<const D: usize, const K: usize>(
        &self,
        p: &mut super::GmmParts<D, K>,
    ) -> Result<(), GmmError> {
        if self.dim() != D || self.components() != K {
            return Err(GmmError::Shape);
        }
        self.parts.copy_to(
            &mut p.log_weights,
            &mut p.log_norms,
            p.means.as_flattened_mut(),
            &mut p.offset,
            &mut p.inv_scale,
        );
        copy(
            self.chol,
            p.chol_columns.as_flattened_mut().as_flattened_mut(),
        );
        copy(self.inv_diag, p.inv_diag.as_flattened_mut());
        Ok(())
    }

    /// Number of components K.
    pub fn components(&self) -> usize {
        self.parts.components()
    }

    /// Scales the raw point `x` and calls `f` with every component's terms in turn: one forward
    /// triangular solve L_k w_k = z − μ_k per component ([`whiten`](Self::whiten)), ‖w_k‖² its
    /// squared Mahalanobis distance.
    ///
    /// `point` holds d values and `whitened` K·d (the w_k, left there). `Err(NonFinite)` when
    /// `x` has a NaN or infinity (`f` is not called then), `Err(Overflow)` when a distance
    /// overflows (`f` has been called for the components before it; their terms are to be
    /// discarded with the error).
    #[inline(always)]
    pub fn for_each_component<F>(
        &self,
        x: &[f64],
        point: &mut [f64],
        whitened: &mut [f64],
        f: F,
    ) -> Result<(), GmmError>
    where
        F: FnMut(Component<'_>),
    {
        self.whiten(x, point, whitened)?;
        self.parts.emit(whitened, f)
    }

    /// The K whitened residuals w_k = L_k⁻¹ (z − μ_k) of the raw point `x` into `whitened`
    /// (K·d; the scaled z into `point`, d), by forward substitution: the K solves run
    /// interleaved, column by column, so that their dependency chains (each column needs the
    /// previous one's result) overlap. `Err(NonFinite)` when `x` has a NaN or infinity.
    #[inline(always)]
    fn whiten(&self, x: &[f64], point: &mut [f64], whitened: &mut [f64]) -> Result<(), GmmError> {
        let d = self.dim();
        if x.len() != d || point.len() != d || whitened.len() != self.components() * d {
            return Err(GmmError::Shape);
        }
        self.parts.scale(x, point)?;
        let means = self.parts.means.chunks_exact(d);
        for (r, mean) in whitened.chunks_exact_mut(d).zip(means) {
            for ((ri, &zi), &mi) in r.iter_mut().zip(point.iter()).zip(mean) {
                *ri = zi - mi;
            }
        }
        for j in 0..d {
            let solves = whitened
                .chunks_exact_mut(d)
                .zip(self.chol.chunks_exact(d * d))
                .zip(self.inv_diag.chunks_exact(d));
            for ((r, chol), inv_diag) in solves {
                forward_solve_column(j, chol, inv_diag, r);
            }
        }
        Ok(())
    }

    /// Writes ln π_k + ln N(x; μ_k, Σ_k) into `log_terms` (length K; `point` and `whitened` as
    /// for [`for_each_component`](Self::for_each_component)) and returns
    /// ln p(x) = logsumexp_k of them (eq. 5), finite however far `x` is in the tails.
    #[inline(always)]
    pub fn log_density(
        &self,
        x: &[f64],
        point: &mut [f64],
        whitened: &mut [f64],
        log_terms: &mut [f64],
    ) -> Result<f64, GmmError> {
        if log_terms.len() != self.components() {
            return Err(GmmError::Shape);
        }
        self.whiten(x, point, whitened)?;
        self.parts.write_log_terms(whitened, log_terms)?;
        Ok(log_sum_exp(log_terms))
    }

    /// Writes the log-responsibilities ln γ_k(x) = ln π_k N_k(x) − ln p(x) into `log_resp`
    /// (length K) and returns ln p(x).
    #[inline(always)]
    pub fn log_responsibilities(
        &self,
        x: &[f64],
        point: &mut [f64],
        whitened: &mut [f64],
        log_resp: &mut [f64],
    ) -> Result<f64, GmmError> {
        let log_p = self.log_density(x, point, whitened, log_resp)?;
        log_resp.iter_mut().for_each(|l| *l -= log_p);
        Ok(log_p)
    }
}

/// Copies `src` into `dst` (equal lengths by construction).
pub(crate) fn copy(src: &[f64], dst: &mut [f64]) {
    dst.iter_mut().zip(src).for_each(|(d, &s)| *d = s);
}

/// Step j of the forward substitution L w = r in place: w_j = r_j / L_jj, then
/// r_i −= L_ij w_j below it. `chol` holds the d columns of L, `inv_diag` the reciprocals of its
/// diagonal. The column form makes the inner loop an axpy, which vectorises without
/// reassociating sums; after steps 0..d, `r` holds w.
#[inline(always)]
fn forward_solve_column(j: usize, chol: &[f64], inv_diag: &[f64], r: &mut [f64]) {
    let d = r.len();
    let (Some((head, tail)), Some(column), Some(&inv)) = (
        r.split_at_mut_checked(j + 1),
        chol.get(j * d + j + 1..(j + 1) * d),
        inv_diag.get(j),
    ) else {
        return;
    };
    let Some(rj) = head.last_mut() else {
        return;
    };
    let w = *rj * inv;
    *rj = w;
    for (ri, &lij) in tail.iter_mut().zip(column) {
        *ri -= lij * w;
    }
}

/// ‖w‖².
#[inline(always)]
fn norm_sq(w: &[f64]) -> f64 {
    w.iter().map(|v| v * v).sum()
}

/// ln Σ_k exp(v_k) without overflow or underflow: the largest term is factored out and the
/// rest summed with `log1p`. Returns −∞ for an empty slice or all-−∞ terms.
#[inline(always)]
pub fn log_sum_exp(values: &[f64]) -> f64 {
    let (max, rest) = exp_terms(values, |_, _| ());
    log_total(max, rest)
}

/// ln(e^m (1 + rest)) = m + ln(1 + rest) from [`exp_terms`]' largest value m and its sum of the
/// other terms; m itself when it is not finite.
#[inline(always)]
fn log_total(max: f64, rest: f64) -> f64 {
    if max.is_finite() {
        max + libm::log1p(rest)
    } else {
        max
    }
}

/// The largest value m of `values` and Σ_{k ≠ argmax} exp(v_k − m), handing every term
/// exp(v_k − m) to `term` (1 for the largest) so that normalised weights need no second `exp`.
/// When m is not finite, no term is computed and the sum is 0.
#[inline(always)]
fn exp_terms(values: &[f64], mut term: impl FnMut(usize, f64)) -> (f64, f64) {
    let (arg, max) =
        values
            .iter()
            .copied()
            .enumerate()
            .fold((0, f64::NEG_INFINITY), |best, (k, v)| {
                if v > best.1 { (k, v) } else { best }
            });
    if !max.is_finite() {
        return (max, 0.0);
    }
    let mut rest = 0.0;
    for (k, &v) in values.iter().enumerate() {
        if k == arg {
            term(k, 1.0);
        } else {
            let e = libm::exp(v - max);
            term(k, e);
            rest += e;
        }
    }
    (max, rest)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn log_sum_exp_is_finite_where_exp_underflows() {
        let v = [-1.0e6, -1.0e6 - 2.0_f64.ln()];
        let expected = -1.0e6 + 1.5_f64.ln();
        assert!((log_sum_exp(&v) - expected).abs() < 1e-9);
        assert_eq!(log_sum_exp(&[]), f64::NEG_INFINITY);
        assert_eq!(log_sum_exp(&[f64::NEG_INFINITY; 2]), f64::NEG_INFINITY);
    }

    #[test]
    fn forward_solve_matches_a_hand_solve() {
        // L = [[2, 0], [1, 4]] stored by columns; L w = [2, 9] gives w = [1, 2].
        let chol = [2.0, 1.0, 0.0, 4.0];
        let inv = [0.5, 0.25];
        let mut r = [2.0, 9.0];
        for j in 0..2 {
            forward_solve_column(j, &chol, &inv, &mut r);
        }
        assert_eq!(r, [1.0, 2.0]);
        assert_eq!(norm_sq(&r), 5.0);
    }

    #[test]
    fn shapes_are_checked() {
        let one = [0.0];
        let parts = ComponentsRef {
            dim: 1,
            log_weights: &one,
            log_norms: &one,
            means: &one,
            offset: &one,
            inv_scale: &[1.0],
        };
        let two_means = ComponentsRef {
            means: &[0.0, 0.0],
            ..parts
        };
        assert_eq!(
            MixtureRef::new(two_means, &[1.0], &[1.0]).err(),
            Some(GmmError::Shape)
        );
        assert_eq!(
            MixtureRef::new(parts, &[1.0, 0.0], &[1.0]).err(),
            Some(GmmError::Shape)
        );
        let m = MixtureRef::new(parts, &[1.0], &[1.0]).unwrap();
        let (mut z, mut w) = ([0.0], [0.0]);
        assert_eq!(
            m.log_density(&[0.0, 1.0], &mut z, &mut w, &mut [0.0]),
            Err(GmmError::Shape)
        );
        assert_eq!(
            m.log_density(&[f64::NAN], &mut z, &mut w, &mut [0.0]),
            Err(GmmError::NonFinite)
        );
    }
}
