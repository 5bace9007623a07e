//! Inverse of the joint-space inertia matrix.

use nalgebra::{SMatrix, SVector};

use crate::multibody::{Data, Model};

use super::{Error, crba};

/// Inverts the symmetric positive definite `data.m` into `data.minv` through its Cholesky
/// factor `M = L Lᵀ`: `M⁻¹ = L⁻ᵀ L⁻¹`, both triangles filled.
pub(crate) fn invert_mass_matrix<const NV: usize>(data: &mut Data<NV>) -> Result<(), Error> {
    // In-place Cholesky into `l` (lower triangle), then `l ← L⁻¹`, then `M⁻¹ = L⁻ᵀ L⁻¹`.
    let mut l = data.m;
    for j in 0..NV {
        let mut d = l[(j, j)];
        for k in 0..j {
            d -= l[(j, k)] * l[(j, k)];
        }
        if d.is_nan() || d <= 0.0 {
            return Err(Error::NotPositiveDefinite);
        }
        let djj = libm::sqrt(d);
        l[(j, j)] = djj;
        let inv = 1.0 / djj;
        for i in (j + 1)..NV {
            let mut x = l[(i, j)];
            for k in 0..j {
                x -= l[(i, k)] * l[(j, k)];
            }
            l[(i, j)] = x * inv;
        }
    }
    // Lower-triangular inverse W = L⁻¹, column by column (forward substitution on e_j).
    let mut w = SMatrix::<f64, NV, NV>::zeros();
    for j in 0..NV {
        w[(j, j)] = 1.0 / l[(j, j)];
        for i in (j + 1)..NV {
            let mut x = 0.0;
            for k in j..i {
                x -= l[(i, k)] * w[(k, j)];
            }
            w[(i, j)] = x / l[(i, i)];
        }
    }
    // M⁻¹_ij = Σ_{k ≥ max(i,j)} W_ki W_kj.
    for j in 0..NV {
        for i in 0..=j {
            let mut x = 0.0;
            for k in j..NV {
                x += w[(k, i)] * w[(k, j)];
            }
            data.minv[(i, j)] = x;
            data.minv[(j, i)] = x;
        }
    }
    Ok(())
}

/// `M(q)⁻¹` (Pinocchio `computeMinverse`), both triangles: [`crba`] followed by a Cholesky
/// factorisation and the triangular inverses (exact to round-off).
///
/// Fills the fields of [`crba`] and `minv`. Fails with [`Error::NotPositiveDefinite`] only for
/// a non-finite `q`.
pub fn compute_minverse<'d, const NV: usize>(
    model: &Model<NV>,
    data: &'d mut Data<NV>,
    q: &SVector<f64, NV>,
) -> Result<&'d SMatrix<f64, NV, NV>, Error> {
    crba(model, data, q);
    invert_mass_matrix(data)?;
    Ok(&data.minv)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::algorithms::test_model::{N, TREE, state};
    use proptest::prelude::*;
    use std::boxed::Box;

    proptest! {
        #[test]
        fn minv_times_m_is_identity(q in state(2.0)) {
            let mut data = Box::new(Data::<N>::new());
            let minv = *compute_minverse(&TREE, &mut data, &q).unwrap();
            prop_assert!((minv - minv.transpose()).amax() == 0.0);
            prop_assert!((minv * data.m - SMatrix::<f64, N, N>::identity()).amax() < 1e-11);
        }
    }

    #[test]
    fn non_finite_configuration_is_an_error() {
        let mut data = Box::new(Data::<N>::new());
        let mut q = SVector::<f64, N>::zeros();
        q[1] = f64::NAN;
        let r = compute_minverse(&TREE, &mut data, &q);
        assert_eq!(r.err(), Some(Error::NotPositiveDefinite));
    }
}
