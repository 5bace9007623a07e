//! The regression kernel (GMR, eq. 8) on its inverse form: every factor that does not depend on
//! x_in is computed once, when the mixture is built, so that conditioning costs matrix–vector
//! products without a dependency chain instead of K triangular solves.

use super::{ComponentsRef, GmmError, copy, exp_terms, log_total};

/// Writes one component's inverse form from its Cholesky form (`q` inputs, `p` outputs, layouts
/// as in [`RegressionRef`] and [`MixtureRef`](super::MixtureRef)): from the columns of the
/// input factor L_in (`chol`, q·q, entries above the diagonal not read) and of
/// B = Σ_out,in L_inᵀ⁻¹ (`cross`, q·p), the columns of L_in⁻¹ into `inv_factor` (q·q, zeros
/// above the diagonal) and those of the regression matrix A = Σ_out,in Σ_in,in⁻¹ = B L_in⁻¹
/// into `regression` (q·p).
///
/// Build-time work (a `const fn`, run in the `static` initialisers of baked mixtures): L_in⁻¹
/// by forward substitution on the columns of the identity, A by back substitution of A L_in = B
/// (no product with the computed inverse). `Err(Shape)` when a length does not fit q and p;
/// a zero pivot gives non-finite entries, which the mixture's validation rejects.
pub const fn inverse_form(
    q: usize,
    p: usize,
    chol: &[f64],
    cross: &[f64],
    inv_factor: &mut [f64],
    regression: &mut [f64],
) -> Result<(), GmmError> {
    if chol.len() != q * q
        || inv_factor.len() != q * q
        || cross.len() != q * p
        || regression.len() != q * p
    {
        return Err(GmmError::Shape);
    }
    // Column c of L⁻¹ solves L x = e_c: x_i = 0 above c, x_c = 1 / L_cc,
    // x_i = −(Σ_{c ≤ t < i} L_it x_t) / L_ii below.
    let mut c = 0;
    while c < q {
        let mut i = 0;
        while i < c {
            inv_factor[c * q + i] = 0.0;
            i += 1;
        }
        inv_factor[c * q + c] = 1.0 / chol[c * q + c];
        i = c + 1;
        while i < q {
            let mut s = 0.0;
            let mut t = c;
            while t < i {
                s += chol[t * q + i] * inv_factor[c * q + t];
                t += 1;
            }
            inv_factor[c * q + i] = -s / chol[i * q + i];
            i += 1;
        }
        c += 1;
    }
    // Column i of A L = B: B_{:,i} = Σ_{j ≥ i} A_{:,j} L_ji, from the last column back.
    let mut i = q;
    while i > 0 {
        i -= 1;
        let mut o = 0;
        while o < p {
            let mut s = cross[i * p + o];
            let mut j = i + 1;
            while j < q {
                s -= regression[j * p + o] * chol[i * q + j];
                j += 1;
            }
            regression[i * p + o] = s / chol[i * q + i];
            o += 1;
        }
    }
    Ok(())
}

/// A borrowed mixture regression (GMR) of p outputs given q inputs, in the inverse form that
/// [`inverse_form`] computes from the Cholesky form.
///
/// With the inputs ordered first, the joint Cholesky factor of component k is
/// `[[L_in, 0], [B, L_c]]`: `L_in` factors the input marginal Σ_in,in, B = Σ_out,in L_inᵀ⁻¹,
/// and C_k = L_c L_cᵀ = Σ_out,out − Σ_out,in Σ_in,in⁻¹ Σ_in,out is the conditional covariance.
/// Conditioning needs, per component, the whitened input residual w = L_in⁻¹ u of
/// u = z − μ_k,in (its ‖w‖² gives the weight's density) and the conditional mean
/// m_k = μ_k,out + A_k u with A_k = Σ_out,in Σ_in,in⁻¹ = B L_in⁻¹. Both are products with the
/// matrices [L_in⁻¹; A_k], stored here by columns and applied column by column as
/// [w; m_k − μ_k,out] += [L_in⁻¹; A_k]_{:,j} u_j: unlike a triangular solve, no column waits
/// for the previous one's result.
///
/// Layout (scaled space, as [`MixtureRef`](super::MixtureRef)), for K components: `input`,
/// the input marginal's [`ComponentsRef`] over the q inputs (ln π_k, the log-normalisers, μ_k,in
/// and the input scaling); `inv_factor[k·q·q + j·q + i]` = (L_k,in⁻¹)_ij (zero above the
/// diagonal); `regression[k·q·p + j·p + o]` = A_k,oj; `out_means[k·p + o]` = μ_k,out,o;
/// `cond_cov[k·p·p + a·p + b]` = C_k,ab; raw outputs are `out_offset + out_scale ⊙ y`.
#[derive(Clone, Copy, Debug)]
pub struct RegressionRef<'a> {
    pub(crate) input: ComponentsRef<'a>,
    pub(crate) out_dim: usize,
    pub(crate) inv_factor: &'a [f64],
    pub(crate) regression: &'a [f64],
    pub(crate) out_means: &'a [f64],
    pub(crate) cond_cov: &'a [f64],
    pub(crate) out_offset: &'a [f64],
    pub(crate) out_scale: &'a [f64],
}

impl<'a> RegressionRef<'a> {
    /// Borrows a regression laid out as [above](Self); `Err(Shape)` when the lengths do not
    /// describe K ≥ 1 components over q ≥ 1 inputs (`input`) with `out_dim ≥ 1` outputs.
    pub fn new(
        input: ComponentsRef<'a>,
        out_dim: usize,
        inv_factor: &'a [f64],
        regression: &'a [f64],
        out_means: &'a [f64],
        cond_cov: &'a [f64],
        out_offset: &'a [f64],
        out_scale: &'a [f64],
    ) -> Result<Self, GmmError> {
        let (k, q, p) = (input.components(), input.dim, out_dim);
        let fits = input.fits()
            && p > 0
            && inv_factor.len() == k * q * q
            && regression.len() == k * q * p
            && out_means.len() == k * p
            && cond_cov.len() == k * p * p
            && out_offset.len() == p
            && out_scale.len() == p;
        if fits {
            Ok(Self {
                input,
                out_dim,
                inv_factor,
                regression,
                out_means,
                cond_cov,
                out_offset,
                out_scale,
            })
        } else {
            Err(GmmError::Shape)
        }
    }

    /// Number of components K.
    pub fn components(&self) -> usize {
        self.input.components()
    }

    /// Number of inputs q.
    pub fn in_dim(&self) -> usize {
        self.input.dim
    }

    /// Number of outputs p.
    pub fn out_dim(&self) -> usize {
        self.out_dim
    }

    /// Conditions on the raw input `x_in` (eq. 8): writes the GMR log-weights ln h_k(x_in) and
    /// the per-component terms into `terms` (see [`ConditionTerms`]), E[y | x_in] into `mean`
    /// (p) and, when `cov` is given, the conditional mixture's covariance
    /// Σ_k h_k (C_k + (m_k − m)(m_k − m)ᵀ) row-major into it (p·p), both in raw units, and
    /// returns the marginal ln p(x_in). Without `cov` (all eq. (8) uses) the K·p² terms of the
    /// covariance are skipped; the mean is the same.
    ///
    /// The weights come from the same exponentials as the log-sum-exp of ln p(x_in): K − 1
    /// calls of `exp` and one of `log1p` in all. `Err(Shape)` when a length does not fit,
    /// `Err(NonFinite)` when `x_in` has a NaN or infinity, `Err(Overflow)` when a Mahalanobis
    /// distance overflows.
    #[inline(always)]
    pub fn condition(
        &self,
        x_in: &[f64],
        terms: ConditionTerms<'_>,
        mean: &mut [f64],
        cov: Option<&mut [f64]>,
    ) -> Result<f64, GmmError> {
        let (k, q, p) = (self.components(), self.in_dim(), self.out_dim);
        let ConditionTerms {
            point,
            whitened,
            log_weights,
            weights,
            comp_means,
        } = terms;
        if x_in.len() != q
            || point.len() != q
            || whitened.len() != k * q
            || log_weights.len() != k
            || weights.len() != k
            || comp_means.len() != k * p
            || mean.len() != p
            || cov.as_ref().is_some_and(|c| c.len() != p * p)
        {
            return Err(GmmError::Shape);
        }
        self.input.scale(x_in, point)?;
        whitened.fill(0.0);
        copy(self.out_means, comp_means);
        let components = whitened
            .chunks_exact_mut(q)
            .zip(comp_means.chunks_exact_mut(p))
            .zip(self.input.means.chunks_exact(q))
            .zip(self.inv_factor.chunks_exact(q * q))
            .zip(self.regression.chunks_exact(q * p));
        // Column j of L⁻¹ is zero above row j: the columns go in thirds, each updating the rows
        // from its first column down (three calls, so each runs with constant trip counts).
        let (third, two_thirds) = (q / 3, 2 * q / 3);
        for ((((w, m), mu), inv), a) in components {
            let mut columns = |columns: core::ops::Range<usize>| {
                let first_row = columns.start;
                for j in columns {
                    let (Some(&zj), Some(&mu_j), Some(w), Some(inv_column), Some(a_column)) = (
                        point.get(j),
                        mu.get(j),
                        w.get_mut(first_row..),
                        inv.get(j * q + first_row..(j + 1) * q),
                        a.get(j * p..(j + 1) * p),
                    ) else {
                        continue;
                    };
                    let u = zj - mu_j;
                    w.iter_mut()
                        .zip(inv_column)
                        .for_each(|(wi, &l)| *wi += l * u);
                    m.iter_mut()
                        .zip(a_column)
                        .for_each(|(mo, &ao)| *mo += ao * u);
                }
            };
            columns(0..third);
            columns(third..two_thirds);
            columns(two_thirds..q);
        }
        self.input.write_log_terms(whitened, log_weights)?;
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
        for ((y, &o), &s) in mean.iter_mut().zip(self.out_offset).zip(self.out_scale) {
            *y = o + s * *y;
        }
        Ok(log_p)
    }
}

/// What [`RegressionRef::condition`] writes per component, for K components over q inputs
/// and p outputs (each slice of the length given).
#[derive(Debug)]
pub struct ConditionTerms<'s> {
    /// The scaled input z (q).
    pub point: &'s mut [f64],
    /// The whitened input residuals w_k (K·q).
    pub whitened: &'s mut [f64],
    /// The GMR log-weights ln h_k(x_in) (K).
    pub log_weights: &'s mut [f64],
    /// The GMR weights h_k(x_in) (K).
    pub weights: &'s mut [f64],
    /// The per-component conditional means m_k, scaled (K·p).
    pub comp_means: &'s mut [f64],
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
    let log_p = log_total(max, rest);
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

    /// L = [[2, 0], [1, 4]] (by columns), B = [[2, 9]] (one output): L⁻¹ = [[1/2, 0],
    /// [−1/8, 1/4]] and A = B L⁻¹ = [[1 − 9/8, 9/4]].
    #[test]
    fn inverse_form_matches_a_hand_inverse() {
        let chol = [2.0, 1.0, 0.0, 4.0];
        let (mut inv, mut a) = ([f64::NAN; 4], [f64::NAN; 2]);
        inverse_form(2, 1, &chol, &[2.0, 9.0], &mut inv, &mut a).unwrap();
        assert_eq!(inv, [0.5, -0.125, 0.0, 0.25]);
        assert_eq!(a, [-0.125, 2.25]);
        assert_eq!(
            inverse_form(2, 1, &chol, &[2.0], &mut inv, &mut a),
            Err(GmmError::Shape)
        );
    }
}
