//! The slice-based evaluation that every mixture type runs on.
//!
//! [`MixtureRef`] and [`RegressionRef`] borrow a mixture's precomputed data as flat slices; the
//! const-generic [`Gmm`](super::Gmm) and [`Gmr`](super::Gmr) lend theirs, and host tools build
//! them over mixtures whose size is known only at run time (the fixture verifier), so both run
//! the same arithmetic. The caller provides the scratch space, so nothing allocates. The
//! evaluations are `#[inline(always)]` so that the const-generic callers get them with their
//! sizes as constants (out of line, the 24-D marginal's log-density ran with a run-time d, at
//! 28 % more instructions).
//!
//! Layout, for K components over d dimensions (all in the scaled space z = (x − offset)/scale):
//! - `log_weights[k]` = ln π_k, `log_norms[k]` = −½(d ln 2π + ln det Σ_k) − Σ_i ln scale_i;
//! - `means[k·d + i]` = μ_k,i;
//! - `chol[k·d·d + j·d + i]` = L_k,ij for i ≥ j: column j of the lower Cholesky factor
//!   Σ_k = L_k L_kᵀ (entries above the diagonal are not read); `inv_diag[k·d + j]` = 1 / L_k,jj.

use super::GmmError;

/// ln(2π).
pub const LN_2PI: f64 = 1.837_877_066_409_345_5;

/// A borrowed mixture of any size; see the [module](self) for the layout.
#[derive(Clone, Copy, Debug)]
pub struct MixtureRef<'a> {
    dim: usize,
    log_weights: &'a [f64],
    log_norms: &'a [f64],
    means: &'a [f64],
    chol: &'a [f64],
    inv_diag: &'a [f64],
    offset: &'a [f64],
    inv_scale: &'a [f64],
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

impl<'a> MixtureRef<'a> {
    /// Borrows a mixture laid out as in the [module](self); `Err(Shape)` when the lengths do not
    /// describe `log_weights.len()` components over `dim ≥ 1` dimensions.
    pub fn new(
        dim: usize,
        log_weights: &'a [f64],
        log_norms: &'a [f64],
        means: &'a [f64],
        chol: &'a [f64],
        inv_diag: &'a [f64],
        offset: &'a [f64],
        inv_scale: &'a [f64],
    ) -> Result<Self, GmmError> {
        let k = log_weights.len();
        let fits = dim > 0
            && k > 0
            && log_norms.len() == k
            && means.len() == k * dim
            && chol.len() == k * dim * dim
            && inv_diag.len() == k * dim
            && offset.len() == dim
            && inv_scale.len() == dim;
        if fits {
            Ok(Self::from_checked(
                dim,
                log_weights,
                log_norms,
                means,
                chol,
                inv_diag,
                offset,
                inv_scale,
            ))
        } else {
            Err(GmmError::Shape)
        }
    }

    /// The constructor for callers whose lengths hold by their types.
    pub(crate) const fn from_checked(
        dim: usize,
        log_weights: &'a [f64],
        log_norms: &'a [f64],
        means: &'a [f64],
        chol: &'a [f64],
        inv_diag: &'a [f64],
        offset: &'a [f64],
        inv_scale: &'a [f64],
    ) -> Self {
        Self {
            dim,
            log_weights,
            log_norms,
            means,
            chol,
            inv_diag,
            offset,
            inv_scale,
        }
    }

    /// Dimension d.
    pub fn dim(&self) -> usize {
        self.dim
    }

    /// Copies the data into fixed-size storage of the same sizes (of [`Gmm`](super::Gmm)'s
    /// parts); `Err(Shape)` when d or K differ.
    pub(crate) fn copy_to<const D: usize, const K: usize>(
        &self,
        p: &mut super::GmmParts<D, K>,
    ) -> Result<(), GmmError> {
        if self.dim != D || self.components() != K {
            return Err(GmmError::Shape);
        }
        copy(self.log_weights, &mut p.log_weights);
        copy(self.log_norms, &mut p.log_norms);
        copy(self.means, p.means.as_flattened_mut());
        copy(
            self.chol,
            p.chol_columns.as_flattened_mut().as_flattened_mut(),
        );
        copy(self.inv_diag, p.inv_diag.as_flattened_mut());
        copy(self.offset, &mut p.offset);
        copy(self.inv_scale, &mut p.inv_scale);
        Ok(())
    }

    /// Number of components K.
    pub fn components(&self) -> usize {
        self.log_weights.len()
    }

    /// Scales the raw point `x` and calls `f` with every component's terms in turn: one forward
    /// triangular solve L_k w_k = z − μ_k per component, ‖w_k‖² its squared Mahalanobis
    /// distance. The K solves run interleaved, column by column, so that their dependency
    /// chains (each column needs the previous one's result) overlap.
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
        mut f: F,
    ) -> Result<(), GmmError>
    where
        F: FnMut(Component<'_>),
    {
        let d = self.dim;
        if x.len() != d || point.len() != d || whitened.len() != self.components() * d {
            return Err(GmmError::Shape);
        }
        for ((zi, &xi), (&o, &s)) in point
            .iter_mut()
            .zip(x)
            .zip(self.offset.iter().zip(self.inv_scale))
        {
            if !xi.is_finite() {
                return Err(GmmError::NonFinite);
            }
            *zi = (xi - o) * s;
        }
        for (r, mean) in whitened.chunks_exact_mut(d).zip(self.means.chunks_exact(d)) {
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
        let components = self
            .log_weights
            .iter()
            .zip(self.log_norms)
            .zip(whitened.chunks_exact(d));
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
        self.for_each_component(x, point, whitened, |c| {
            if let Some(t) = log_terms.get_mut(c.index) {
                *t = c.log_weight + c.log_density;
            }
        })?;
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

/// A borrowed mixture regression (GMR) of an output block given the input block.
///
/// With the inputs ordered first, the joint Cholesky factor of component k is
/// `[[L_in, 0], [B, L_c]]`: `L_in` factors the input marginal Σ_in,in, B = Σ_out,in L_inᵀ⁻¹, and
/// C_k = L_c L_cᵀ = Σ_out,out − Σ_out,in Σ_in,in⁻¹ Σ_in,out is the conditional covariance. The
/// regression matrix A_k = Σ_out,in Σ_in,in⁻¹ = B L_in⁻¹ is applied as B w with the whitened
/// input residual w that the weight's density already computed, so conditioning costs one
/// triangular solve per component.
///
/// Layout (scaled space, as [`MixtureRef`]): `out_means[k·p + o]` = μ_k,out,o; `cross[k·q·p +
/// i·p + o]` = B_k,oi (B by columns, so B w is a sum of scaled columns); `cond_cov[k·p·p + a·p + b]` = C_k,ab; raw outputs are
/// `out_offset + out_scale ⊙ y`, for q inputs and p outputs.
#[derive(Clone, Copy, Debug)]
pub struct RegressionRef<'a> {
    input: MixtureRef<'a>,
    out_dim: usize,
    out_means: &'a [f64],
    cross: &'a [f64],
    cond_cov: &'a [f64],
    out_offset: &'a [f64],
    out_scale: &'a [f64],
}

impl<'a> RegressionRef<'a> {
    /// Borrows a regression; `Err(Shape)` when the lengths do not fit `input`'s K and d and
    /// `out_dim ≥ 1`.
    pub fn new(
        input: MixtureRef<'a>,
        out_dim: usize,
        out_means: &'a [f64],
        cross: &'a [f64],
        cond_cov: &'a [f64],
        out_offset: &'a [f64],
        out_scale: &'a [f64],
    ) -> Result<Self, GmmError> {
        let (k, q, p) = (input.components(), input.dim(), out_dim);
        let fits = p > 0
            && out_means.len() == k * p
            && cross.len() == k * p * q
            && cond_cov.len() == k * p * p
            && out_offset.len() == p
            && out_scale.len() == p;
        if fits {
            Ok(Self::from_checked(
                input, out_dim, out_means, cross, cond_cov, out_offset, out_scale,
            ))
        } else {
            Err(GmmError::Shape)
        }
    }

    /// The constructor for callers whose lengths hold by their types.
    pub(crate) const fn from_checked(
        input: MixtureRef<'a>,
        out_dim: usize,
        out_means: &'a [f64],
        cross: &'a [f64],
        cond_cov: &'a [f64],
        out_offset: &'a [f64],
        out_scale: &'a [f64],
    ) -> Self {
        Self {
            input,
            out_dim,
            out_means,
            cross,
            cond_cov,
            out_offset,
            out_scale,
        }
    }

    /// The input marginal p(x_in) = Σ_k π_k N(x_in; μ_k,in, Σ_k,in,in).
    pub fn input(&self) -> MixtureRef<'a> {
        self.input
    }

    /// Number of outputs p.
    pub fn out_dim(&self) -> usize {
        self.out_dim
    }

    /// Copies the data into fixed-size storage of the same sizes (of [`Gmr`](super::Gmr)'s
    /// parts); `Err(Shape)` when a size differs.
    pub(crate) fn copy_to<const DI: usize, const DO: usize, const K: usize>(
        &self,
        p: &mut super::GmrParts<DI, DO, K>,
    ) -> Result<(), GmmError> {
        self.input.copy_to(&mut p.input)?;
        if self.out_dim != DO {
            return Err(GmmError::Shape);
        }
        copy(self.out_means, p.out_means.as_flattened_mut());
        copy(self.cross, p.cross.as_flattened_mut().as_flattened_mut());
        copy(
            self.cond_cov,
            p.cond_cov.as_flattened_mut().as_flattened_mut(),
        );
        copy(self.out_offset, &mut p.out_offset);
        copy(self.out_scale, &mut p.out_scale);
        Ok(())
    }

    /// Conditions on the raw input `x_in` (eq. 8): writes the GMR log-weights ln h_k(x_in) into
    /// `log_weights` (K), E[y | x_in] into `mean` (p) and, when `cov` is given, the conditional
    /// mixture's covariance Σ_k h_k (C_k + (m_k − m)(m_k − m)ᵀ) row-major into it (p·p), both
    /// in raw units, and returns the marginal ln p(x_in). `point` holds q values, `whitened`
    /// K·q, `weights` K (the weights h_k, left there) and `comp_means` K·p (the per-component
    /// conditional means m_k = μ_k,out + A_k (x_in − μ_k,in), scaled). Without `cov` (all
    /// eq. (8) uses) the K·p² terms of the covariance are skipped; the mean is the same.
    ///
    /// The weights come from the same exponentials as the log-sum-exp of ln p(x_in): K − 1
    /// calls of `exp` and one of `log1p` in all.
    #[inline(always)]
    pub fn condition(
        &self,
        x_in: &[f64],
        point: &mut [f64],
        whitened: &mut [f64],
        log_weights: &mut [f64],
        weights: &mut [f64],
        comp_means: &mut [f64],
        mean: &mut [f64],
        cov: Option<&mut [f64]>,
    ) -> Result<f64, GmmError> {
        let (k, q, p) = (self.input.components(), self.input.dim(), self.out_dim);
        if log_weights.len() != k
            || weights.len() != k
            || comp_means.len() != k * p
            || mean.len() != p
            || cov.as_ref().is_some_and(|c| c.len() != p * p)
        {
            return Err(GmmError::Shape);
        }
        self.input.for_each_component(x_in, point, whitened, |c| {
            if let Some(t) = log_weights.get_mut(c.index) {
                *t = c.log_weight + c.log_density;
            }
            let at = c.index * p..(c.index + 1) * p;
            let columns = c.index * p * q..(c.index + 1) * p * q;
            if let (Some(m), Some(mu), Some(b)) = (
                comp_means.get_mut(at.clone()),
                self.out_means.get(at),
                self.cross.get(columns),
            ) {
                copy(mu, m);
                for (column, &wi) in b.chunks_exact(p).zip(c.whitened) {
                    m.iter_mut()
                        .zip(column)
                        .for_each(|(mo, &bo)| *mo += bo * wi);
                }
            }
        })?;
        // The weights, the scaled m_k and their mixture Σ_k h_k m_k.
        let log_p = mix_means(log_weights, weights, comp_means, mean);
        if let Some(cov) = cov {
            mix_covariances(
                weights,
                comp_means,
                self.cond_cov,
                mean,
                self.out_scale,
                cov,
            );
        }
        self.unscale_mean(mean);
        Ok(log_p)
    }

    /// Scaled to raw outputs: y ← offset + scale ⊙ y.
    #[inline(always)]
    fn unscale_mean(&self, mean: &mut [f64]) {
        for ((y, &o), &s) in mean.iter_mut().zip(self.out_offset).zip(self.out_scale) {
            *y = o + s * *y;
        }
    }
}

/// The weights and mean of every GMR (eq. 8): from each component's ln π_k N_k(x_in) in
/// `log_weights` and its scaled conditional mean m_k in `comp_means` (K·p), turns `log_weights`
/// into ln h_k, writes h_k into `weights` and the scaled E[y | x_in] = Σ_k h_k m_k into `mean`,
/// and returns ln p(x_in). The weights come from the exponentials of the log-sum-exp.
#[inline(always)]
fn mix_means(
    log_weights: &mut [f64],
    weights: &mut [f64],
    comp_means: &[f64],
    mean: &mut [f64],
) -> f64 {
    let p = mean.len();
    weights.fill(0.0);
    let (max, rest) = exp_terms(log_weights, |k, e| {
        if let Some(h) = weights.get_mut(k) {
            *h = e;
        }
    });
    let log_p = if max.is_finite() {
        max + libm::log1p(rest)
    } else {
        max
    };
    log_weights.iter_mut().for_each(|l| *l -= log_p);
    let inv_total = 1.0 / (1.0 + rest);
    weights.iter_mut().for_each(|h| *h *= inv_total);

    mean.fill(0.0);
    for (&h, m) in weights.iter().zip(comp_means.chunks_exact(p)) {
        mean.iter_mut().zip(m).for_each(|(y, &mk)| *y += h * mk);
    }
    log_p
}

/// The covariance of the conditional mixture, Σ_k h_k (C_k + (m_k − m)(m_k − m)ᵀ), into `cov`
/// (row-major, raw units) from the weights, the scaled m_k (`comp_means`, K·p), the scaled
/// mean m and the C_k.
#[inline(always)]
fn mix_covariances(
    weights: &[f64],
    comp_means: &[f64],
    cond_cov: &[f64],
    mean: &[f64],
    out_scale: &[f64],
    cov: &mut [f64],
) {
    let p = mean.len();
    cov.fill(0.0);
    for ((&h, m), c) in weights
        .iter()
        .zip(comp_means.chunks_exact(p))
        .zip(cond_cov.chunks_exact(p * p))
    {
        for (((row, c_row), &ma), &ya) in cov
            .chunks_exact_mut(p)
            .zip(c.chunks_exact(p))
            .zip(m)
            .zip(mean)
        {
            let da = ma - ya;
            for (((v, &cab), &mb), &yb) in row.iter_mut().zip(c_row).zip(m).zip(mean) {
                *v += h * (cab + da * (mb - yb));
            }
        }
    }
    for (row, &sa) in cov.chunks_exact_mut(p).zip(out_scale) {
        row.iter_mut()
            .zip(out_scale)
            .for_each(|(v, &sb)| *v *= sa * sb);
    }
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
        assert_eq!(
            MixtureRef::new(1, &one, &one, &one, &[1.0, 0.0], &[1.0], &one, &[1.0]).err(),
            Some(GmmError::Shape)
        );
        let m = MixtureRef::new(1, &one, &one, &one, &[1.0], &[1.0], &one, &[1.0]).unwrap();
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
