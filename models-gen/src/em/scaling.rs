//! Standardisation `z = (x − mean) / std` of every column, and what it does to `reg_covar`.
//!
//! EM runs in the standardised space (the e_x variances are ~1e-5 while forces vary by
//! hundreds, see the fixture README), but the regularisation keeps scikit-learn's meaning:
//! `reg_covar · I` is added to each covariance **in raw units**. With `x = offset + s ⊙ z`, a raw
//! covariance is `Σ_x = S Σ_z S` (`S = diag(s)`), so `Σ_x + r·I = S (Σ_z + r·S⁻²) S`: adding
//! `r / s_j²` to the j-th diagonal entry of the standardised covariance is exactly adding `r` to
//! the raw one. [`scaled_reg`] gives that vector; with [`RegUnits::Standardised`] it is `r` on
//! every entry instead, a fraction `r` of every column's variance (`r·s_j²` in raw units): a raw
//! 1e-6 is a 1 mm² blur, more than the whole variance of a task error that spans tenths of a
//! millimetre, and nothing on a force of newtons.
//!
//! Densities differ by the Jacobian: `log p_x(x) = log p_z(z) − Σ_j log s_j` ([`log_jacobian`]).

use super::data::Table;
use super::error::TrainError;
use gmlmpc_codegen::gmm_file::{RegUnits, Scaling};

/// What [`standardise`] does with an output column that is constant over the training rows.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum ConstantOutputs {
    /// An error naming the column ([`TrainError::ConstantOutput`]): a constant column is
    /// usually a selection mistake.
    #[default]
    Refuse,
    /// Keep it with offset its value and scale 1 (an environment parameter that one task does
    /// not vary, such as a pushed cube's inertia, in a bank whose files share their outputs):
    /// its standardised values are all 0, so EM gives it mean 0, variance `reg_covar` and zero
    /// cross-covariances in every component, and GMR predicts the constant exactly.
    Keep,
}

/// The per-column mean and population standard deviation of `table` (divisor n); the columns
/// from `outputs` on are the outputs.
///
/// A constant input is an error ([`TrainError::ConstantColumn`]): its density would be a spike.
/// A constant output is an error too, or kept as [`ConstantOutputs::Keep`] says.
pub fn standardise(
    table: &Table,
    outputs: usize,
    constant_outputs: ConstantOutputs,
) -> Result<Scaling, TrainError> {
    let (n, d) = (table.rows, table.dim());
    let mut offset = vec![0.0; d];
    let mut scale = vec![0.0; d];
    for j in 0..d {
        let col = || (0..n).map(|i| table.values[i * d + j]);
        let (lo, hi) = col().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        });
        if lo == hi && lo.is_finite() {
            let column = table.columns[j].clone();
            if j < outputs {
                return Err(TrainError::ConstantColumn { column, value: lo });
            }
            if constant_outputs == ConstantOutputs::Refuse {
                return Err(TrainError::ConstantOutput { column, value: lo });
            }
            offset[j] = lo;
            scale[j] = 1.0;
            continue;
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
pub fn scaled_reg(reg: f64, units: RegUnits, scaling: &Scaling) -> Vec<f64> {
    units.scaled(reg, &scaling.scale)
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
        let s = standardise(
            &table(vec![1.0, 10.0, 3.0, 10.0, 5.0, 40.0], 2),
            2,
            ConstantOutputs::Refuse,
        )
        .unwrap();
        assert_eq!(s.offset, [3.0, 20.0]);
        assert!((s.scale[0] - (8.0f64 / 3.0).sqrt()).abs() < 1e-15);
        assert!((s.scale[1] - 200.0f64.sqrt()).abs() < 1e-12);
    }

    #[test]
    fn overflowing_column_is_an_error() {
        let e = standardise(
            &table(vec![1e300, -1e300, 1.0, 2.0], 2),
            2,
            ConstantOutputs::Refuse,
        )
        .unwrap_err();
        assert_eq!(
            e.to_string(),
            "column 'c0': the values are too large to standardise"
        );
    }

    /// A constant input is an error even with [`ConstantOutputs::Keep`].
    #[test]
    fn constant_input_is_an_error() {
        let t = table(vec![1.0, 0.1, 2.0, 0.1, 3.0, 0.1], 2);
        for policy in [ConstantOutputs::Refuse, ConstantOutputs::Keep] {
            let e = standardise(&t, 2, policy).unwrap_err();
            assert_eq!(
                e.to_string(),
                "column 'c1' is constant (0.1) over the training rows; drop it"
            );
        }
    }

    /// A constant output is an error by default and, with [`ConstantOutputs::Keep`], keeps its
    /// value as offset and a unit scale.
    #[test]
    fn constant_output_is_refused_unless_kept() {
        let t = table(vec![1.0, 0.1, 2.0, 0.1, 3.0, 0.1], 2);
        let e = standardise(&t, 1, ConstantOutputs::Refuse).unwrap_err();
        assert_eq!(
            e.to_string(),
            "output column 'c1' is constant (0.1) over the training rows; drop it or pass --constant-outputs keep"
        );
        let s = standardise(&t, 1, ConstantOutputs::Keep).unwrap();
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
        let rz = scaled_reg(r, RegUnits::Raw, &scaling);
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

    /// Standardised: `r` on every scaled variance, `r·s_j²` on the raw one.
    #[test]
    fn a_standardised_reg_is_a_fraction_of_each_variance() {
        let scaling = Scaling {
            offset: vec![0.0; 3],
            scale: vec![3e-3, 1.0, 250.0],
        };
        let r = 1e-2;
        assert_eq!(scaled_reg(r, RegUnits::Standardised, &scaling), vec![r; 3]);
        let raw = scaled_reg(r * 9e-6, RegUnits::Raw, &scaling);
        assert!((raw[0] - r).abs() <= 1e-15);
        assert!(raw[2] < 1e-9);
    }
}
