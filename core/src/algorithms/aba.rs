//! Articulated-body algorithm (Featherstone 2008, §7.3) in the world frame.

use nalgebra::SVector;

use crate::multibody::{Data, Model};
use crate::spatial::{Force, Motion};

use super::kinematics::{kinematic_step, world_inertia};
use super::rnea::minus_gravity;

/// The first pass of ABA (see [`aba_passes`]): kinematics, velocities, body inertias and bias
/// forces without external forces.
#[inline(always)]
fn aba_kinematics<const NV: usize>(
    model: &Model<NV>,
    data: &mut Data<NV>,
    q: &SVector<f64, NV>,
    v: &SVector<f64, NV>,
) {
    for i in 0..NV {
        let parent = kinematic_step(model, data, i, q[i]);
        let vp = match parent {
            Some(p) => data.ov[p],
            None => Motion::ZERO,
        };
        let s = data.os[i];
        let ov = vp + s * v[i];
        let y = world_inertia(&model.joints[i], &data.omi[i]);
        let pa = ov.cross_force(&y.apply(&ov));
        data.ov[i] = ov;
        data.c[i] = vp.cross(&s) * v[i];
        data.oinertia[i] = y;
        data.ia[i] = y.to_matrix();
        data.pa[i] = pa.to_vector();
    }
}

/// The external forces (joint-local) taken off the bias forces, in the world frame.
#[inline(always)]
fn aba_external_forces<const NV: usize>(data: &mut Data<NV>, fext: &[Force; NV]) {
    for i in 0..NV {
        data.pa[i] -= data.omi[i].act_force(&fext[i]).to_vector();
    }
}

/// The backward and forward passes of ABA after [`aba_kinematics`].
///
/// World-frame ABA: with `S_i` the world motion subspaces, `v_i = v_λ + S_i q̇_i`,
/// `c_i = v_λ × S_i q̇_i`; backward `U = IA S`, `D = Sᵀ U`, `u = τ − Sᵀ pA`,
/// `IA_λ += IA − U Uᵀ / D`, `pA_λ += pA + (IA − U Uᵀ/D) c + U u / D`; forward
/// `a = a_λ + c`, `q̈ = (u − Uᵀ a) / D`, `a += S q̈`, with `a_root = −g`.
#[inline(always)]
fn aba_passes<const NV: usize>(model: &Model<NV>, data: &mut Data<NV>, tau: &SVector<f64, NV>) {
    for i in (0..NV).rev() {
        let s = data.os[i].to_vector();
        let u = data.ia[i] * s;
        let d = s.dot(&u);
        let ub = tau[i] - s.dot(&data.pa[i]);
        data.u[i] = u;
        data.d[i] = d;
        data.tau_bias[i] = ub;
        if let Some(p) = model.joints[i].parent {
            let dinv = 1.0 / d;
            let ia = data.ia[i] - u * (u.transpose() * dinv);
            let pa = data.pa[i] + ia * data.c[i].to_vector() + u * (ub * dinv);
            data.ia[p] += ia;
            data.pa[p] += pa;
        }
    }
    let a_root = minus_gravity(model);
    for i in 0..NV {
        let ap = match model.joints[i].parent {
            Some(p) => data.oa_gf[p],
            None => a_root,
        };
        let a = ap + data.c[i];
        let qdd = (data.tau_bias[i] - data.u[i].dot(&a.to_vector())) / data.d[i];
        data.ddq[i] = qdd;
        data.oa_gf[i] = a + data.os[i] * qdd;
    }
}

/// Forward dynamics (Pinocchio `aba`): `q̈ = M(q)⁻¹ (τ − C(q, v) v − g(q))`, in O(n).
///
/// Fills `limi`, `omi`, `os`, `ov`, `c`, `oinertia`, `ia`, `pa`, `u`, `d`, `tau_bias`, `oa_gf`
/// and `ddq`.
pub fn aba<'d, const NV: usize>(
    model: &Model<NV>,
    data: &'d mut Data<NV>,
    q: &SVector<f64, NV>,
    v: &SVector<f64, NV>,
    tau: &SVector<f64, NV>,
) -> &'d SVector<f64, NV> {
    aba_kinematics(model, data, q, v);
    aba_passes(model, data, tau);
    &data.ddq
}

/// Forward dynamics with external forces: `q̈ = M⁻¹ (τ + Σ_i J_iᵀ fext_i − C v − g)`, `fext[i]`
/// in joint `i`'s local frame (see the [module](super) documentation). Fills the fields of
/// [`aba`].
pub fn aba_fext<'d, const NV: usize>(
    model: &Model<NV>,
    data: &'d mut Data<NV>,
    q: &SVector<f64, NV>,
    v: &SVector<f64, NV>,
    tau: &SVector<f64, NV>,
    fext: &[Force; NV],
) -> &'d SVector<f64, NV> {
    aba_kinematics(model, data, q, v);
    aba_external_forces(data, fext);
    aba_passes(model, data, tau);
    &data.ddq
}

/// [`aba_fext`] with external forces that depend on the state: `fext` computes them (and a
/// by-product `T`, which is returned) from ABA's own kinematic pass, with `limi`, `omi`, `os`
/// and `ov` at `(q, v)` (e.g. a contact wrench that depends on a frame's placement and
/// twist), so they need no kinematic pass of their own. The result is in `data.ddq`; an
/// error of `fext` is returned as it is.
pub fn aba_state_fext<T, E, const NV: usize>(
    model: &Model<NV>,
    data: &mut Data<NV>,
    q: &SVector<f64, NV>,
    v: &SVector<f64, NV>,
    tau: &SVector<f64, NV>,
    fext: impl FnOnce(&Data<NV>) -> Result<(T, [Force; NV]), E>,
) -> Result<T, E> {
    aba_kinematics(model, data, q, v);
    let (by_product, forces) = fext(data)?;
    aba_external_forces(data, &forces);
    aba_passes(model, data, tau);
    Ok(by_product)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::algorithms::test_model::{N, TREE, forces, rel_err, state};
    use crate::algorithms::{crba, nonlinear_effects, rnea, rnea_fext};
    use proptest::prelude::*;
    use std::boxed::Box;

    proptest! {
        #[test]
        fn aba_inverts_rnea(q in state(2.0), v in state(2.0), tau in state(20.0)) {
            let mut data = Box::new(Data::<N>::new());
            let ddq = *aba(&TREE, &mut data, &q, &v, &tau);
            let m = *crba(&TREE, &mut data, &q);
            let nle = *nonlinear_effects(&TREE, &mut data, &q, &v);
            prop_assert!(rel_err(&(m * ddq), &(tau - nle)) < 1e-11);
            prop_assert!(rel_err(rnea(&TREE, &mut data, &q, &v, &ddq), &tau) < 1e-11);
        }

        #[test]
        fn aba_fext_inverts_rnea_fext(q in state(2.0), v in state(2.0), tau in state(20.0), f in forces(5.0)) {
            let mut data = Box::new(Data::<N>::new());
            let ddq = *aba_fext(&TREE, &mut data, &q, &v, &tau, &f);
            prop_assert!(rel_err(rnea_fext(&TREE, &mut data, &q, &v, &ddq, &f), &tau) < 1e-11);
            // The state-dependent form sees the kinematics at (q, v) and, handed the same
            // forces, is the same computation.
            let mut fresh = Box::new(Data::<N>::new());
            let by = aba_state_fext(&TREE, &mut fresh, &q, &v, &tau, |d| {
                Ok::<_, ()>((d.omi == data.omi && d.ov == data.ov, f))
            });
            prop_assert_eq!(by, Ok(true));
            prop_assert!(fresh.ddq == ddq);
        }
    }
}
