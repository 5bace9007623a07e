//! Build-time factorisation of Gaussian mixtures: validation, Cholesky factors, log
//! normalisers, input marginals and the GMR conditioning factors, in the flat layout of
//! `gmlmpc_core::gmm::kernel` (which this crate does not depend on; the layouts are the same).

use std::fmt;

/// ln(2π).
const LN_2PI: f64 = 1.837_877_066_409_345_5;

/// Largest accepted |Σ π_k − 1|.
pub const WEIGHT_SUM_TOLERANCE: f64 = 1e-9;

/// Largest accepted |Σ_ij − Σ_ji| relative to sqrt(Σ_ii Σ_jj).
pub const SYMMETRY_TOLERANCE: f64 = 1e-10;

/// A mixture as trained: weights, means and covariances in the scaled space
/// z = (x − offset) / scale.
#[derive(Clone, Debug, PartialEq)]
pub struct MixtureSpec {
    /// π_k, summing to 1.
    pub weights: Vec<f64>,
    /// μ_k, `[K][d]`.
    pub means: Vec<Vec<f64>>,
    /// Σ_k, `[K][d·d]` row-major, symmetric positive definite.
    pub covariances: Vec<Vec<f64>>,
    /// Per-feature offsets, `[d]`.
    pub offset: Vec<f64>,
    /// Per-feature scales, `[d]`, > 0.
    pub scale: Vec<f64>,
}

/// What is wrong with a mixture, naming the field (in the model file's words).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct FieldError {
    /// The field, e.g. `covariances[2]` or `scaling.scale[5]`.
    pub field: String,
    /// What is wrong with it.
    pub message: String,
}

impl FieldError {
    /// An error about `field`.
    pub fn new(field: impl Into<String>, message: impl Into<String>) -> Self {
        Self {
            field: field.into(),
            message: message.into(),
        }
    }
}

impl fmt::Display for FieldError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "field `{}`: {}", self.field, self.message)
    }
}

impl std::error::Error for FieldError {}

/// A factorised mixture in the layout of `gmlmpc_core::gmm::kernel::MixtureRef` (flat vectors).
#[derive(Clone, Debug, PartialEq)]
pub struct FactorisedGmm {
    /// Dimension d.
    pub dim: usize,
    /// ln π_k.
    pub log_weights: Vec<f64>,
    /// −½(d ln 2π + ln det Σ_k) − Σ_i ln scale_i.
    pub log_norms: Vec<f64>,
    /// ln det Σ_k (scaled space).
    pub log_dets: Vec<f64>,
    /// μ_k, `[K·d]`.
    pub means: Vec<f64>,
    /// Columns of L_k, `chol_columns[k·d·d + j·d + i]` = L_k,ij (zero above the diagonal).
    pub chol_columns: Vec<f64>,
    /// 1 / L_k,jj, `[K·d]`.
    pub inv_diag: Vec<f64>,
    /// Per-feature offsets.
    pub offset: Vec<f64>,
    /// Per-feature 1 / scale.
    pub inv_scale: Vec<f64>,
}

/// A factorised regression in the layout of `gmlmpc_core::gmm::kernel::RegressionRef`.
#[derive(Clone, Debug, PartialEq)]
pub struct FactorisedGmr {
    /// The input marginal.
    pub input: FactorisedGmm,
    /// Number of outputs p.
    pub out_dim: usize,
    /// μ_k,out, `[K·p]`.
    pub out_means: Vec<f64>,
    /// B_k = Σ_out,in L_inᵀ⁻¹ (lower-left block of the joint factor) by columns,
    /// `cross[k·q·p + i·p + o]` = B_k,oi.
    pub cross: Vec<f64>,
    /// C_k = L_c L_cᵀ (the conditional covariance), `[K·p·p]` row-major.
    pub cond_cov: Vec<f64>,
    /// Output offsets.
    pub out_offset: Vec<f64>,
    /// Output scales.
    pub out_scale: Vec<f64>,
}

impl FactorisedGmm {
    /// Number of components K.
    pub fn components(&self) -> usize {
        self.log_weights.len()
    }
}

impl MixtureSpec {
    /// Dimension d (of the first mean; [`validate`](Self::validate) checks the rest).
    pub fn dim(&self) -> usize {
        self.offset.len()
    }

    /// Checks shapes, finiteness, weights (> 0, summing to 1), scales (> 0) and symmetry; positive
    /// definiteness is checked by the factorisation.
    pub fn validate(&self) -> Result<(), FieldError> {
        let d = self.dim();
        let k = self.weights.len();
        if d == 0 {
            return Err(FieldError::new("scaling.offset", "no dimensions"));
        }
        if self.scale.len() != d {
            return Err(FieldError::new(
                "scaling.scale",
                format!("has {} entries, expected {d}", self.scale.len()),
            ));
        }
        for (i, (&o, &s)) in self.offset.iter().zip(&self.scale).enumerate() {
            if !o.is_finite() {
                return Err(FieldError::new(
                    format!("scaling.offset[{i}]"),
                    "not finite",
                ));
            }
            if !(s > 0.0 && s.is_finite()) {
                return Err(FieldError::new(
                    format!("scaling.scale[{i}]"),
                    format!("{s} is not a positive finite scale"),
                ));
            }
        }
        if k == 0 {
            return Err(FieldError::new("weights", "no components"));
        }
        for (i, &w) in self.weights.iter().enumerate() {
            if !(w > 0.0 && w.is_finite()) {
                return Err(FieldError::new(
                    format!("weights[{i}]"),
                    format!("{w} is not a positive weight"),
                ));
            }
        }
        let sum: f64 = self.weights.iter().sum();
        if (sum - 1.0).abs() > WEIGHT_SUM_TOLERANCE {
            return Err(FieldError::new("weights", format!("sum to {sum}, not 1")));
        }
        if self.means.len() != k {
            return Err(FieldError::new(
                "means",
                format!("has {} components, expected {k}", self.means.len()),
            ));
        }
        for (c, mean) in self.means.iter().enumerate() {
            if mean.len() != d {
                return Err(FieldError::new(
                    format!("means[{c}]"),
                    format!("has {} entries, expected {d}", mean.len()),
                ));
            }
            if mean.iter().any(|v| !v.is_finite()) {
                return Err(FieldError::new(format!("means[{c}]"), "not finite"));
            }
        }
        if self.covariances.len() != k {
            return Err(FieldError::new(
                "covariances",
                format!("has {} components, expected {k}", self.covariances.len()),
            ));
        }
        for (c, cov) in self.covariances.iter().enumerate() {
            let field = || format!("covariances[{c}]");
            if cov.len() != d * d {
                return Err(FieldError::new(
                    field(),
                    format!("has {} entries, expected {d}×{d}", cov.len()),
                ));
            }
            if cov.iter().any(|v| !v.is_finite()) {
                return Err(FieldError::new(field(), "not finite"));
            }
            for i in 0..d {
                for j in 0..i {
                    let (a, b) = (cov[i * d + j], cov[j * d + i]);
                    let size = (cov[i * d + i] * cov[j * d + j]).abs().sqrt();
                    if (a - b).abs() > SYMMETRY_TOLERANCE * size {
                        return Err(FieldError::new(
                            field(),
                            format!("not symmetric at ({i}, {j}): {a} vs {b}"),
                        ));
                    }
                }
            }
        }
        Ok(())
    }

    /// Validates and factorises the whole mixture.
    pub fn factorise(&self) -> Result<FactorisedGmm, FieldError> {
        let all: Vec<usize> = (0..self.dim()).collect();
        self.marginal(&all)
    }

    /// Validates and factorises the marginal over `dims` (in that order), e.g. the input block
    /// of a regression. `dims` must be distinct and in range.
    pub fn marginal(&self, dims: &[usize]) -> Result<FactorisedGmm, FieldError> {
        self.validate()?;
        check_dims(dims, self.dim(), "dims")?;
        let mut out = FactorisedGmm {
            dim: dims.len(),
            log_weights: self.weights.iter().map(|w| w.ln()).collect(),
            log_norms: Vec::new(),
            log_dets: Vec::new(),
            means: Vec::new(),
            chol_columns: Vec::new(),
            inv_diag: Vec::new(),
            offset: dims.iter().map(|&i| self.offset[i]).collect(),
            inv_scale: dims.iter().map(|&i| 1.0 / self.scale[i]).collect(),
        };
        let log_scale_sum: f64 = dims.iter().map(|&i| self.scale[i].ln()).sum();
        for (c, (mean, cov)) in self.means.iter().zip(&self.covariances).enumerate() {
            let sub = submatrix(cov, self.dim(), dims);
            let l = cholesky(&sub, dims.len()).map_err(|j| not_pd(c, j))?;
            out.push_component(mean, dims, &l, dims.len(), log_scale_sum);
        }
        Ok(out)
    }

    /// Validates and factorises the regression of `outputs` given `inputs` (distinct, in range,
    /// disjoint): the joint factor of [inputs, outputs] gives the input marginal, the cross
    /// block B_k and the conditional covariance C_k.
    pub fn regression(
        &self,
        inputs: &[usize],
        outputs: &[usize],
    ) -> Result<FactorisedGmr, FieldError> {
        self.validate()?;
        let joint: Vec<usize> = inputs.iter().chain(outputs).copied().collect();
        check_dims(inputs, self.dim(), "inputs")?;
        check_dims(outputs, self.dim(), "outputs")?;
        check_dims(&joint, self.dim(), "outputs")?;
        let (q, p, n) = (inputs.len(), outputs.len(), joint.len());
        if p == 0 {
            return Err(FieldError::new(
                "outputs",
                "a regression needs at least one output",
            ));
        }
        let log_scale_sum: f64 = inputs.iter().map(|&i| self.scale[i].ln()).sum();
        let mut input = FactorisedGmm {
            dim: q,
            log_weights: self.weights.iter().map(|w| w.ln()).collect(),
            log_norms: Vec::new(),
            log_dets: Vec::new(),
            means: Vec::new(),
            chol_columns: Vec::new(),
            inv_diag: Vec::new(),
            offset: inputs.iter().map(|&i| self.offset[i]).collect(),
            inv_scale: inputs.iter().map(|&i| 1.0 / self.scale[i]).collect(),
        };
        let (mut out_means, mut cross, mut cond_cov) = (Vec::new(), Vec::new(), Vec::new());
        for (c, (mean, cov)) in self.means.iter().zip(&self.covariances).enumerate() {
            let sub = submatrix(cov, self.dim(), &joint);
            let l = cholesky(&sub, n).map_err(|j| not_pd(c, j))?;
            input.push_component(mean, inputs, &l, n, log_scale_sum);
            out_means.extend(outputs.iter().map(|&o| mean[o]));
            for i in 0..q {
                cross.extend((0..p).map(|o| l[(q + o) * n + i]));
            }
            for a in 0..p {
                for b in 0..p {
                    cond_cov.push(
                        (q..=q + a.min(b))
                            .map(|t| l[(q + a) * n + t] * l[(q + b) * n + t])
                            .sum(),
                    );
                }
            }
        }
        Ok(FactorisedGmr {
            input,
            out_dim: p,
            out_means,
            cross,
            cond_cov,
            out_offset: outputs.iter().map(|&o| self.offset[o]).collect(),
            out_scale: outputs.iter().map(|&o| self.scale[o]).collect(),
        })
    }
}

impl FactorisedGmm {
    /// Appends one component from the leading `dims.len()` block of the row-major lower factor
    /// `l` (row stride `n`).
    fn push_component(
        &mut self,
        mean: &[f64],
        dims: &[usize],
        l: &[f64],
        n: usize,
        log_scale_sum: f64,
    ) {
        let q = dims.len();
        self.means.extend(dims.iter().map(|&i| mean[i]));
        for j in 0..q {
            self.chol_columns
                .extend((0..q).map(|i| if i >= j { l[i * n + j] } else { 0.0 }));
        }
        self.inv_diag.extend((0..q).map(|j| 1.0 / l[j * n + j]));
        let log_det = 2.0 * (0..q).map(|j| l[j * n + j].ln()).sum::<f64>();
        self.log_dets.push(log_det);
        self.log_norms
            .push(-0.5 * (q as f64 * LN_2PI + log_det) - log_scale_sum);
    }
}

fn not_pd(component: usize, pivot: usize) -> FieldError {
    FieldError::new(
        format!("covariances[{component}]"),
        format!("not positive definite (pivot {pivot})"),
    )
}

fn check_dims(dims: &[usize], d: usize, field: &str) -> Result<(), FieldError> {
    for (n, &i) in dims.iter().enumerate() {
        if i >= d {
            return Err(FieldError::new(
                field,
                format!("dimension {i} out of range 0..{d}"),
            ));
        }
        if dims[..n].contains(&i) {
            return Err(FieldError::new(field, format!("dimension {i} repeated")));
        }
    }
    if dims.is_empty() {
        return Err(FieldError::new(field, "no dimensions"));
    }
    Ok(())
}

/// The row-major submatrix of the row-major d×d `a` over `dims`.
fn submatrix(a: &[f64], d: usize, dims: &[usize]) -> Vec<f64> {
    dims.iter()
        .flat_map(|&i| dims.iter().map(move |&j| a[i * d + j]))
        .collect()
}

/// Row-major lower Cholesky factor of the symmetric n×n `a` (lower triangle read); `Err(j)` at
/// the first non-positive pivot j.
pub fn cholesky(a: &[f64], n: usize) -> Result<Vec<f64>, usize> {
    let mut l = vec![0.0; n * n];
    for j in 0..n {
        let pivot = a[j * n + j] - (0..j).map(|p| l[j * n + p] * l[j * n + p]).sum::<f64>();
        if !(pivot > 0.0 && pivot.is_finite()) {
            return Err(j);
        }
        let ljj = pivot.sqrt();
        l[j * n + j] = ljj;
        for i in j + 1..n {
            let s = a[i * n + j] - (0..j).map(|p| l[i * n + p] * l[j * n + p]).sum::<f64>();
            l[i * n + j] = s / ljj;
        }
    }
    Ok(l)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec() -> MixtureSpec {
        MixtureSpec {
            weights: vec![0.25, 0.75],
            means: vec![vec![0.0, 1.0, 2.0], vec![3.0, -1.0, 0.5]],
            covariances: vec![
                vec![4.0, 2.0, 0.4, 2.0, 3.0, 0.2, 0.4, 0.2, 1.0],
                vec![1.0, 0.1, 0.0, 0.1, 2.0, 0.3, 0.0, 0.3, 0.5],
            ],
            offset: vec![1.0, 2.0, 3.0],
            scale: vec![2.0, 1.0, 0.5],
        }
    }

    #[test]
    fn cholesky_reproduces_the_matrix() {
        let a = &spec().covariances[0];
        let l = cholesky(a, 3).unwrap();
        for i in 0..3 {
            for j in 0..3 {
                let s: f64 = (0..3).map(|p| l[i * 3 + p] * l[j * 3 + p]).sum();
                assert!((s - a[i * 3 + j]).abs() < 1e-14);
            }
        }
        assert_eq!(cholesky(&[1.0, 2.0, 2.0, 1.0], 2), Err(1));
    }

    #[test]
    fn conditional_covariance_is_the_schur_complement() {
        let s = spec();
        let r = s.regression(&[0, 1], &[2]).unwrap();
        for (c, cov) in s.covariances.iter().enumerate() {
            // Σ22 − Σ21 Σ11⁻¹ Σ12 with the 2×2 inverse written out.
            let (a, b, d) = (cov[0], cov[1], cov[4]);
            let det = a * d - b * b;
            let (u, v) = (cov[2], cov[5]);
            let schur = cov[8] - (d * u * u - 2.0 * b * u * v + a * v * v) / det;
            assert!(
                (r.cond_cov[c] - schur).abs() < 1e-14,
                "{} vs {schur}",
                r.cond_cov[c]
            );
        }
        assert_eq!(r.input, s.marginal(&[0, 1]).unwrap());
    }

    #[test]
    fn marginal_of_all_dims_is_the_full_factorisation() {
        let s = spec();
        assert_eq!(s.marginal(&[0, 1, 2]).unwrap(), s.factorise().unwrap());
        let full = s.factorise().unwrap();
        let expected_ld = (4.0_f64 * 3.0 * 1.0 - 4.0 * 0.2 * 0.2 - 2.0 * (2.0 * 1.0 - 0.2 * 0.4)
            + 0.4 * (2.0 * 0.2 - 3.0 * 0.4))
            .ln();
        assert!((full.log_dets[0] - expected_ld).abs() < 1e-14);
    }

    #[test]
    fn bad_mixtures_name_their_field() {
        let field = |f: fn(&mut MixtureSpec)| {
            let mut s = spec();
            f(&mut s);
            s.factorise().unwrap_err().field
        };
        assert_eq!(field(|s| s.weights[1] = 0.5), "weights");
        assert_eq!(field(|s| s.weights[0] = -0.25), "weights[0]");
        assert_eq!(field(|s| s.scale[2] = 0.0), "scaling.scale[2]");
        assert_eq!(
            field(|s| s.scale.pop().map(drop).unwrap_or(())),
            "scaling.scale"
        );
        assert_eq!(field(|s| s.means[1].push(0.0)), "means[1]");
        assert_eq!(field(|s| s.covariances[1][1] = 5.0), "covariances[1]");
        assert_eq!(field(|s| s.covariances[0][8] = -1.0), "covariances[0]");
        assert_eq!(
            field(|s| s.covariances.pop().map(drop).unwrap_or(())),
            "covariances"
        );
        let s = spec();
        assert_eq!(s.regression(&[0, 1], &[1]).unwrap_err().field, "outputs");
        assert_eq!(s.regression(&[0, 0], &[1]).unwrap_err().field, "inputs");
        assert_eq!(s.regression(&[0, 1], &[3]).unwrap_err().field, "outputs");
    }
}
