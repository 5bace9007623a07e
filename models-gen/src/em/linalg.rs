//! Small dense linear algebra on row-major `d × d` matrices: Cholesky factorisation and the
//! inverse of a lower-triangular factor (the trainer's "precision Cholesky", as scikit-learn).

/// Lower Cholesky factor `L` of a symmetric `d × d` matrix `a` (`a = L Lᵀ`, row-major), or
/// `None` when `a` is not (numerically) positive definite. Reads the lower triangle only.
pub fn cholesky(a: &[f64], d: usize) -> Option<Vec<f64>> {
    let mut l = vec![0.0; d * d];
    for j in 0..d {
        let mut diag = a[j * d + j];
        for p in 0..j {
            diag -= l[j * d + p] * l[j * d + p];
        }
        if diag.is_nan() || diag <= 0.0 || diag.is_infinite() {
            return None;
        }
        let ljj = diag.sqrt();
        l[j * d + j] = ljj;
        for i in j + 1..d {
            let mut s = a[i * d + j];
            for p in 0..j {
                s -= l[i * d + p] * l[j * d + p];
            }
            l[i * d + j] = s / ljj;
        }
    }
    Some(l)
}

/// `U = L⁻ᵀ` (upper triangular, row-major) for a lower Cholesky factor `L` of `Σ`, so that
/// `Σ⁻¹ = U Uᵀ` and `(x − μ)ᵀ Σ⁻¹ (x − μ) = ‖Uᵀ (x − μ)‖²`. Computed column by column by
/// forward substitution (`L X = I`, `U = Xᵀ`); `d³/6` multiply-adds.
pub fn precision_cholesky(l: &[f64], d: usize) -> Vec<f64> {
    let mut u = vec![0.0; d * d];
    for c in 0..d {
        // Column c of X = L⁻¹ is zero above row c; store it as row c of U.
        for r in c..d {
            let mut s = if r == c { 1.0 } else { 0.0 };
            for p in c..r {
                s -= l[r * d + p] * u[c * d + p];
            }
            u[c * d + r] = s / l[r * d + r];
        }
    }
    u
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spd(d: usize) -> Vec<f64> {
        let mut a = vec![0.0; d * d];
        for i in 0..d {
            for j in 0..d {
                a[i * d + j] =
                    1.0 / (1.0 + (i as f64 - j as f64).abs()) + if i == j { d as f64 } else { 0.0 };
            }
        }
        a
    }

    #[test]
    fn cholesky_reconstructs_and_precision_inverts() {
        let d = 7;
        let a = spd(d);
        let l = cholesky(&a, d).unwrap();
        let u = precision_cholesky(&l, d);
        for i in 0..d {
            for j in 0..d {
                let llt: f64 = (0..d).map(|p| l[i * d + p] * l[j * d + p]).sum();
                assert!((llt - a[i * d + j]).abs() < 1e-13, "LLᵀ {i} {j}");
                // (U Uᵀ) A = I
                let prec_a: f64 = (0..d)
                    .map(|m| {
                        (0..d).map(|p| u[i * d + p] * u[m * d + p]).sum::<f64>() * a[m * d + j]
                    })
                    .sum();
                let id = if i == j { 1.0 } else { 0.0 };
                assert!((prec_a - id).abs() < 1e-13, "Σ⁻¹Σ {i} {j}");
                if j < i {
                    assert_eq!(u[i * d + j], 0.0);
                    assert_eq!(l[j * d + i], 0.0);
                }
            }
        }
    }

    #[test]
    fn not_positive_definite_is_none() {
        assert!(cholesky(&[1.0, 2.0, 2.0, 1.0], 2).is_none());
        assert!(cholesky(&[0.0], 1).is_none());
        assert!(cholesky(&[f64::NAN], 1).is_none());
    }
}
