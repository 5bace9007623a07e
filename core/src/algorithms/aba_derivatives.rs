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
