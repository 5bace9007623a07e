//! Standardisation `z = (x − mean) / std` of every column, and what it does to `reg_covar`.
//!
//! EM runs in the standardised space (the e_x variances are ~1e-5 while forces vary by
//! hundreds, see the fixture README), but the regularisation keeps scikit-learn's meaning:
//! `reg_covar · I` is added to each covariance **in raw units**. With `x = offset + s ⊙ z`, a raw
//! covariance is `Σ_x = S Σ_z S` (`S = diag(s)`), so `Σ_x + r·I = S (Σ_z + r·S⁻²) S`: adding
//! `r / s_j²` to the j-th diagonal entry of the standardised covariance is exactly adding `r` to
//! the raw one. [`scaled_reg`] gives that vector.
//!
//! Densities differ by the Jacobian: `log p_x(x) = log p_z(z) − Σ_j log s_j` ([`log_jacobian`]).

use super::data::Table;
use super::error::TrainError;
use gmlmpc_codegen::gmm_file::Scaling;

/// The per-column mean and population standard deviation of `table` (divisor n).
///
/// A column before `outputs` (an input) that is constant is an error: its density would be a
/// spike. A constant column from `outputs` on (an environment parameter that one task does not
/// vary, such as a payload's horizontal static force) is kept with offset its value and scale
/// 1, so its variance is `reg_covar` and GMR predicts the constant.
pub fn standardise(table: &Table, outputs: usize) -> Result<Scaling, TrainError> {
    let (n, d) = (table.rows, table.dim());
    let mut offset = vec![0.0; d];
    let mut scale = vec![0.0; d];
    for j in 0..d {
        let col = || (0..n).map(|i| table.values[i * d + j]);
        let (lo, hi) = col().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        });
        if lo == hi && j >= outputs && lo.is_finite() {
            offset[j] = lo;
            scale[j] = 1.0;
            continue;
        }
        if lo == hi {
            return Err(TrainError::ConstantColumn {
                column: table.columns[j].clone(),
                value: lo,
            });
        }
        let mean = col().sum::<f64>() / n as f64;
        let var = col().map(|v| (v - mean) * (v - mean)).sum::<f64>() / n as f64;
        if !var.is_finite() || var == 0.0 {
            return Err(TrainError::Overflow {
                column: table.columns[j].clone(),
            });
        }
        offset[j] = mean;
        scale[j] = var.sqrt();
    }
    Ok(Scaling { offset, scale })
}

/// The diagonal regularisation in the standardised space equivalent to `reg · I` in raw units:
/// `reg / s_j²`.
pub fn scaled_reg(reg: f64, scaling: &Scaling) -> Vec<f64> {
    scaling.scale.iter().map(|s| reg / (s * s)).collect()
}

/// `Σ_j log s_j`, subtracted from a standardised log-density to give the raw one.
pub fn log_jacobian(scaling: &Scaling) -> f64 {
    scaling.scale.iter().map(|s| s.ln()).sum()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn table(values: Vec<f64>, d: usize) -> Table {
        Table {
            path: "t".into(),
            columns: (0..d).map(|j| format!("c{j}")).collect(),
            rows: values.len() / d,
            values,
            hash: String::new(),
        }
    }

    #[test]
    fn mean_and_population_std() {
        let s = standardise(&table(vec![1.0, 10.0, 3.0, 10.0, 5.0, 40.0], 2), 2).unwrap();
        assert_eq!(s.offset, [3.0, 20.0]);
        assert!((s.scale[0] - (8.0f64 / 3.0).sqrt()).abs() < 1e-15);
        assert!((s.scale[1] - 200.0f64.sqrt()).abs() < 1e-12);
    }

    #[test]
    fn overflowing_column_is_an_error() {
        let e = standardise(&table(vec![1e300, -1e300, 1.0, 2.0], 2), 2).unwrap_err();
        assert_eq!(
            e.to_string(),
            "column 'c0': the values are too large to standardise"
        );
    }

    #[test]
    fn constant_column_is_an_error() {
        let e = standardise(&table(vec![1.0, 0.1, 2.0, 0.1, 3.0, 0.1], 2), 2).unwrap_err();
        assert_eq!(
            e.to_string(),
            "column 'c1' is constant (0.1) over the training rows; drop it"
        );
    }

    /// A constant output keeps its value as offset and a unit scale.
    #[test]
    fn constant_output_column_is_kept() {
        let s = standardise(&table(vec![1.0, 0.1, 2.0, 0.1, 3.0, 0.1], 2), 1).unwrap();
        assert_eq!(s.offset, [2.0, 0.1]);
        assert_eq!(s.scale[1], 1.0);
    }

    /// `S (Σ_z + diag(r/s²)) S = S Σ_z S + r·I`, entry by entry.
    #[test]
    fn scaled_reg_is_raw_reg() {
        let scaling = Scaling {
            offset: vec![0.0; 3],
            scale: vec![3e-3, 1.0, 250.0],
        };
        let sz = [[1.0, 0.3, -0.2], [0.3, 2.0, 0.1], [-0.2, 0.1, 0.5]];
        let r = 1e-6;
        let rz = scaled_reg(r, &scaling);
        for a in 0..3 {
            for b in 0..3 {
                let (sa, sb) = (scaling.scale[a], scaling.scale[b]);
                let reg_z = if a == b { rz[a] } else { 0.0 };
                let lhs = sa * (sz[a][b] + reg_z) * sb;
                let rhs = sa * sz[a][b] * sb + if a == b { r } else { 0.0 };
                assert!((lhs - rhs).abs() <= 1e-15 * rhs.abs(), "{a} {b}");
            }
        }
    }
}
