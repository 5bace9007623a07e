//! Analytical derivatives of forward dynamics (Carpentier & Mansard, RSS 2018, §IV-B):
//! `∂q̈/∂x = −M⁻¹ ∂τ/∂x` evaluated at `a = q̈(q, v, τ)`.
//!
//! The RNEA derivative passes give `M` and, at zero acceleration, `τ₀ = C v + g − Jᵀ fext` on
//! the way, so `q̈ = M⁻¹ (τ − τ₀)` comes from the Cholesky factor needed for `M⁻¹` anyway (no
//! separate ABA); the accelerations, `dadq` and the subtree forces are then corrected by
//! the `q̈` terms (linear in `q̈`) before the derivative entries are formed. The Jacobians
//! `−M⁻¹ ∂τ/∂(q, v)` are formed once, after any state dependence of the external forces has
//! been added to `∂τ` ([`aba_derivatives_state_fext`]).

use nalgebra::SVector;

use crate::multibody::{Data, Model};
use crate::spatial::{Force, Motion};

use super::Error;
use super::minv::invert_mass_matrix;
use super::rnea_derivatives::{
    derivatives_composites, derivatives_entries, derivatives_external_forces, derivatives_forward,
};

/// Everything after the forward pass (with the external forces taken off) up to
/// `∂τ/∂(q, v)` in `dtau_dq`, `dtau_dv` and `M⁻¹` in `minv`.
fn aba_derivatives_passes<const NV: usize>(
    model: &Model<NV>,
    data: &mut Data<NV>,
    tau: &SVector<f64, NV>,
) -> Result<(), Error> {
    derivatives_composites(model, data);
    data.nle = data.tau;
    invert_mass_matrix(data)?;
    data.ddq = data.minv * (tau - data.nle);
    // Add the q̈ terms: Δa_i = Δa_λ + S_i q̈_i; dadq_i gains Δa_λ × S_i, body forces Y_i Δa_i.
    for i in 0..NV {
        let dap = match model.joints[i].parent {
            Some(p) => data.oda[p],
            None => Motion::ZERO,
        };
        let s = data.os[i];
        let da = dap + s * data.ddq[i];
        data.dadq[i] += dap.cross(&s);
        data.oa_gf[i] += da;
        data.oda[i] = da;
        data.odf[i] = data.oinertia[i].apply(&da);
    }
    for j in (0..NV).rev() {
        let df = data.odf[j];
        data.of[j] += df;
        data.tau[j] = data.os[j].dot(&data.of[j]);
        if let Some(p) = model.joints[j].parent {
            data.odf[p] += df;
        }
    }
    derivatives_entries(model, data);
    Ok(())
}

/// `∂q̈/∂(q, v) = −M⁻¹ ∂τ/∂(q, v)` into `ddq_dq`, `ddq_dv`, in place (no temporary, the sign
/// in the product).
fn forward_dynamics_jacobians<const NV: usize>(data: &mut Data<NV>) {
    data.ddq_dq.gemm(-1.0, &data.minv, &data.dtau_dq, 0.0);
    data.ddq_dv.gemm(-1.0, &data.minv, &data.dtau_dv, 0.0);
}

/// Forward dynamics and its analytical derivatives (Pinocchio `computeABADerivatives`):
/// `q̈` into `ddq`, `∂q̈/∂q` into `ddq_dq`, `∂q̈/∂v` into `ddq_dv`, `∂q̈/∂τ = M⁻¹` into `minv`
/// (both triangles). Also fills what [`rnea_derivatives`](super::rnea_derivatives) fills, at
/// `a = q̈` (so `m` is `M(q)`, `dtau_dq`/`dtau_dv` are the RNEA derivatives there and `tau`
/// equals the input `τ` up to round-off), `nle` (`C v + g − Σ Jᵀ fext`), `oda` and `odf`.
///
/// Fails with [`Error::NotPositiveDefinite`] only for a non-finite state.
pub fn aba_derivatives<const NV: usize>(
    model: &Model<NV>,
    data: &mut Data<NV>,
    q: &SVector<f64, NV>,
    v: &SVector<f64, NV>,
    tau: &SVector<f64, NV>,
) -> Result<(), Error> {
    derivatives_forward(model, data, q, v, None);
    aba_derivatives_passes(model, data, tau)?;
    forward_dynamics_jacobians(data);
    Ok(())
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
    derivatives_forward(model, data, q, v, None);
    derivatives_external_forces(data, fext);
    aba_derivatives_passes(model, data, tau)?;
    forward_dynamics_jacobians(data);
    Ok(())
}

/// [`aba_derivatives_fext`] with external forces that depend on the state: `fext` computes
/// them (and a by-product `T`, which is returned) from the algorithm's own kinematic pass, with
/// `limi`, `omi`, `os` and `ov` at `(q, v)`, so they need no kinematic pass of their own (see
/// [`aba_state_fext`](super::aba_state_fext)).
///
/// The forces' own dependence on the state enters through `fext_derivatives`: it is handed
/// the by-product with `dtau_dq`, `dtau_dv` holding `∂τ/∂(q, v)` of inverse dynamics with the
/// forces fixed in the joints' local frames, and adds to them the derivatives of
/// `−Σ_i J_iᵀ fext_i(q, v)` (e.g.
/// [`EeContact::add_inverse_dynamics_derivatives`](crate::contact::EeContact::add_inverse_dynamics_derivatives));
/// `∂q̈/∂(q, v) = −M⁻¹ ∂τ/∂(q, v)` is formed afterwards, once, so the total derivatives cost
/// no product of their own. With `|_, _| Ok(())` the forces are held fixed.
pub fn aba_derivatives_state_fext<T, E, const NV: usize>(
    model: &Model<NV>,
    data: &mut Data<NV>,
    q: &SVector<f64, NV>,
    v: &SVector<f64, NV>,
    tau: &SVector<f64, NV>,
    fext: impl FnOnce(&Data<NV>) -> Result<(T, [Force; NV]), E>,
    fext_derivatives: impl FnOnce(&mut Data<NV>, &T) -> Result<(), E>,
) -> Result<T, E>
where
    E: From<Error>,
{
    derivatives_forward(model, data, q, v, None);
    let (by_product, forces) = fext(data)?;
    derivatives_external_forces(data, &forces);
    aba_derivatives_passes(model, data, tau)?;
    fext_derivatives(data, &by_product)?;
    forward_dynamics_jacobians(data);
    Ok(by_product)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::algorithms::test_model::{N, TREE, central_difference, forces, rel_err, state};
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
        central_difference(q, v, wrt_q, 1e-5, |q, v| {
            *aba_fext(&TREE, &mut data, q, v, tau, f)
        })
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
                prop_assert!(rel_err(&data.tau, &tau) < 1e-11);
                prop_assert!(rel_err(&ddq, aba_fext(&TREE, &mut data, &q, &v, &tau, &fext)) < 1e-12);
                prop_assert!(rel_err(&minv, compute_minverse(&TREE, &mut data, &q).unwrap()) < 1e-12);
            }
            // The state-dependent form sees the kinematics at (q, v) and, handed the same
            // forces, is the same computation.
            let (dq, dv) = (data.ddq_dq, data.ddq_dv);
            let mut fresh = Box::new(Data::<N>::new());
            let by = aba_derivatives_state_fext(
                &TREE,
                &mut fresh,
                &q,
                &v,
                &tau,
                |d| Ok::<_, Error>((d.omi == data.omi && d.os == data.os && d.ov == data.ov, f)),
                |_, _| Ok(()),
            );
            prop_assert_eq!(by, Ok(true));
            prop_assert!(fresh.ddq_dq == dq && fresh.ddq_dv == dv);
            aba_derivatives(&TREE, &mut data, &q, &v, &tau).unwrap();
            let dq = data.ddq_dq;
            aba_derivatives_fext(&TREE, &mut data, &q, &v, &tau, &[Force::ZERO; N]).unwrap();
            prop_assert!(dq == data.ddq_dq);
        }
    }
}
