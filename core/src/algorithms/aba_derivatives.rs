//! Analytical derivatives of forward dynamics (Carpentier & Mansard, RSS 2018, §IV-B):
//! `∂q̈/∂x = −M⁻¹ ∂τ/∂x` evaluated at `a = aba(q, v, τ)`.

use nalgebra::SVector;

use crate::multibody::{Data, Model};
use crate::spatial::Force;

use super::Error;
use super::aba::aba_impl;
use super::minv::invert_mass_matrix;
use super::rnea_derivatives::rnea_derivatives_impl;

fn aba_derivatives_impl<const NV: usize>(
    model: &Model<NV>,
    data: &mut Data<NV>,
    q: &SVector<f64, NV>,
    v: &SVector<f64, NV>,
    tau: &SVector<f64, NV>,
    fext: Option<&[Force; NV]>,
) -> Result<(), Error> {
    aba_impl(model, data, q, v, tau, fext);
    let ddq = data.ddq;
    rnea_derivatives_impl(model, data, q, v, &ddq, fext);
    invert_mass_matrix(data)?;
    data.ddq_dq = -(data.minv * data.dtau_dq);
    data.ddq_dv = -(data.minv * data.dtau_dv);
    Ok(())
}

/// Forward dynamics and its analytical derivatives (Pinocchio `computeABADerivatives`):
/// `q̈` into `ddq`, `∂q̈/∂q` into `ddq_dq`, `∂q̈/∂v` into `ddq_dv`, `∂q̈/∂τ = M⁻¹` into `minv`
/// (both triangles). Also fills everything [`aba`](super::aba) and
/// [`rnea_derivatives`](super::rnea_derivatives) fill (the latter at `a = q̈`, so `m` is `M(q)`
/// and `tau` equals the input `τ` up to round-off).
///
/// Fails with [`Error::NotPositiveDefinite`] only for a non-finite state.
pub fn aba_derivatives<const NV: usize>(
    model: &Model<NV>,
    data: &mut Data<NV>,
    q: &SVector<f64, NV>,
    v: &SVector<f64, NV>,
    tau: &SVector<f64, NV>,
) -> Result<(), Error> {
    aba_derivatives_impl(model, data, q, v, tau, None)
}

/// [`aba_derivatives`] with external forces `fext[i]` in the joints' local frames, held fixed
/// in those frames.
pub fn aba_derivatives_fext<const NV: usize>(
    model: &Model<NV>,
    data: &mut Data<NV>,
    q: &SVector<f64, NV>,
    v: &SVector<f64, NV>,
    tau: &SVector<f64, NV>,
    fext: &[Force; NV],
) -> Result<(), Error> {
    aba_derivatives_impl(model, data, q, v, tau, Some(fext))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::algorithms::test_model::{N, TREE, forces, rel_err, state};
    use crate::algorithms::{aba_fext, compute_minverse};
    use nalgebra::SMatrix;
    use proptest::prelude::*;
    use std::boxed::Box;

    /// Central differences of `aba_fext` in q (`wrt_q`) or v.
    fn finite_difference(
        q: &SVector<f64, N>,
        v: &SVector<f64, N>,
        tau: &SVector<f64, N>,
        f: &[Force; N],
        wrt_q: bool,
    ) -> SMatrix<f64, N, N> {
        let mut data = Box::new(Data::<N>::new());
        let h = 1e-5;
        let mut d = SMatrix::<f64, N, N>::zeros();
        for k in 0..N {
            let mut e = SVector::<f64, N>::zeros();
            e[k] = h;
            let (qp, qm, vp, vm) = if wrt_q {
                (q + e, q - e, *v, *v)
            } else {
                (*q, *q, v + e, v - e)
            };
            let plus = *aba_fext(&TREE, &mut data, &qp, &vp, tau, f);
            let minus = *aba_fext(&TREE, &mut data, &qm, &vm, tau, f);
            d.set_column(k, &((plus - minus) / (2.0 * h)));
        }
        d
    }

    proptest! {
        #[test]
        fn aba_derivatives_match_finite_differences(
            q in state(2.0), v in state(2.0), tau in state(20.0), f in forces(5.0)
        ) {
            let mut data = Box::new(Data::<N>::new());
            for fext in [[Force::ZERO; N], f] {
                aba_derivatives_fext(&TREE, &mut data, &q, &v, &tau, &fext).unwrap();
                let (dq, dv, minv, ddq) = (data.ddq_dq, data.ddq_dv, data.minv, data.ddq);
                prop_assert!(rel_err(&dq, &finite_difference(&q, &v, &tau, &fext, true)) < 1e-6);
                prop_assert!(rel_err(&dv, &finite_difference(&q, &v, &tau, &fext, false)) < 1e-6);
                prop_assert!(rel_err(&ddq, aba_fext(&TREE, &mut data, &q, &v, &tau, &fext)) < 1e-12);
                prop_assert!(rel_err(&minv, compute_minverse(&TREE, &mut data, &q).unwrap()) < 1e-12);
            }
            aba_derivatives(&TREE, &mut data, &q, &v, &tau).unwrap();
            let dq = data.ddq_dq;
            aba_derivatives_fext(&TREE, &mut data, &q, &v, &tau, &[Force::ZERO; N]).unwrap();
            prop_assert!(dq == data.ddq_dq);
        }
    }
}
