//! Analytical derivatives of the RNEA (Carpentier & Mansard, "Analytical derivatives of rigid
//! body dynamics algorithms", RSS 2018), in the world frame.
//!
//! With world motion subspaces `S_j`, a change of `q_j` moves the subtree of `j` rigidly about
//! `S_j` and, on top of that, changes velocities and accelerations in the subtree by
//! `dV_j = v_λ(j) × S_j` and `dA_j = a_λ(j) × S_j + v_λ(j) × dV_j` (plus `dV_j × v_k` at body
//! `k`), where `a` includes the gravity offset. The rigid part leaves `τ` invariant except
//! through the subtree force, so for `i` an ancestor of (or equal to) `j`:
//!
//! - `∂τ_i/∂q_j = S_iᵀ (Y^c_j dA_j + B^c_j dV_j + S_j ×* F_j)`,
//! - `∂τ_j/∂q_i = S_jᵀ (Y^c_j dA_i + B^c_j dV_i)` (`i` a strict ancestor),
//! - `∂τ_i/∂q̇_j = S_iᵀ (2 Y^c_j dV_j + B^c_j S_j)`, `∂τ_j/∂q̇_i = S_jᵀ (2 Y^c_j dV_i + B^c_j S_i)`,
//! - `∂τ_i/∂q̈_j = M_ij = S_iᵀ Y^c_j S_j`,
//!
//! with composite inertias `Y^c`, composite inertia variations `B^c`
//! ([`InertiaVariation`]) and subtree forces `F`, all sums over the subtree.

use nalgebra::{Matrix3, SVector};

use crate::multibody::{Data, InertiaVariation, Model};
use crate::spatial::{Force, Motion, skew};

use super::kinematics::{kinematic_step, world_inertia};
use super::rnea::minus_gravity;

/// The inertia variation of one body with world inertia `(m, h, I_O)`, velocity `v = (v_l, ω)`
/// and momentum `(l, n) = Y v`:
/// `Q = [ω]× I_O − I_O [ω]× − ([v_l]× [h]× + [h]× [v_l]×) − [n]×`.
#[inline(always)]
fn body_variation(
    y: &crate::spatial::InertiaAtOrigin,
    v: &Motion,
    momentum: &Force,
) -> InertiaVariation {
    let wi = skew(&v.angular) * y.rotational;
    let h = &y.first_moment;
    let vl = &v.linear;
    // [a]×[b]× + [b]×[a]× = a bᵀ + b aᵀ − 2 (a·b) I
    let sym = vl * h.transpose() + h * vl.transpose() - Matrix3::identity() * (2.0 * vl.dot(h));
    InertiaVariation {
        momentum: momentum.linear,
        angular: wi + wi.transpose() - sym - skew(&momentum.angular),
    }
}

/// Forward pass: kinematics, world velocities and accelerations (`a = None` means zero),
/// body inertias, body forces (without external forces, see [`derivatives_external_forces`]),
/// body inertia variations, `dvdq` and `dadq`.
pub(crate) fn derivatives_forward<const NV: usize>(
    model: &Model<NV>,
    data: &mut Data<NV>,
    q: &SVector<f64, NV>,
    v: &SVector<f64, NV>,
    a: Option<&SVector<f64, NV>>,
) {
    let a_root = minus_gravity(model);
    for i in 0..NV {
        let parent = kinematic_step(model, data, i, q[i]);
        let s = data.os[i];
        let (vp, ap) = match parent {
            Some(p) => (data.ov[p], data.oa_gf[p]),
            None => (Motion::ZERO, a_root),
        };
        let dvdq = vp.cross(&s);
        let ov = vp + s * v[i];
        let mut oa = ap + dvdq * v[i];
        if let Some(a) = a {
            oa += s * a[i];
        }
        let y = world_inertia(&model.joints[i], &data.omi[i]);
        let h = y.apply(&ov);
        let f = y.apply(&oa) + ov.cross_force(&h);
        data.ov[i] = ov;
        data.oa_gf[i] = oa;
        data.oinertia[i] = y;
        data.oycrb[i] = y;
        data.of[i] = f;
        data.dvdq[i] = dvdq;
        data.dadq[i] = ap.cross(&s) + vp.cross(&dvdq);
        data.obcrb[i] = body_variation(&y, &ov, &h);
    }
}

/// The external forces (joint-local) taken off the body forces of [`derivatives_forward`], in
/// the world frame.
pub(crate) fn derivatives_external_forces<const NV: usize>(
    data: &mut Data<NV>,
    fext: &[Force; NV],
) {
    for i in 0..NV {
        data.of[i] -= data.omi[i].act_force(&fext[i]);
    }
}

/// Backward pass 1: composite inertias `oycrb`, inertia variations `obcrb` and subtree forces
/// `of`; `τ_j = S_jᵀ F_j` into `tau` and `M` (both triangles) into `m`.
pub(crate) fn derivatives_composites<const NV: usize>(model: &Model<NV>, data: &mut Data<NV>) {
    data.m.fill(0.0);
    for j in (0..NV).rev() {
        let sj = data.os[j];
        let yc = data.oycrb[j];
        let fj = data.of[j];
        data.tau[j] = sj.dot(&fj);
        let phi = yc.apply(&sj);
        let mut next = Some(j);
        while let Some(i) = next {
            let mij = data.os[i].dot(&phi);
            data.m[(i, j)] = mij;
            data.m[(j, i)] = mij;
            next = model.joints[i].parent;
        }
        if let Some(p) = model.joints[j].parent {
            data.oycrb[p] += yc;
            let bc = data.obcrb[j];
            data.obcrb[p] += bc;
            data.of[p] += fj;
        }
    }
}

/// Backward pass 2: `dtau_dq` and `dtau_dv` from the complete composites and subtree forces.
pub(crate) fn derivatives_entries<const NV: usize>(model: &Model<NV>, data: &mut Data<NV>) {
    data.dtau_dq.fill(0.0);
    data.dtau_dv.fill(0.0);
    for j in (0..NV).rev() {
        let sj = data.os[j];
        let yc = data.oycrb[j];
        let bc = data.obcrb[j];
        // Column j, rows i ⪯ j.
        let phi = yc.apply(&sj);
        let ydv = yc.apply(&data.dvdq[j]);
        let dfdq = yc.apply(&data.dadq[j]) + bc.apply(&data.dvdq[j]) + sj.cross_force(&data.of[j]);
        let dfdv = ydv * 2.0 + bc.apply(&sj);
        // Row j, columns i ≺ j: S_jᵀ Y^c_j = φᵀ, S_jᵀ B^c_j = (0, ψ).
        let psi = bc.transpose_apply_angular(&sj);
        let mut next = Some(j);
        while let Some(i) = next {
            let si = &data.os[i];
            data.dtau_dq[(i, j)] = si.dot(&dfdq);
            data.dtau_dv[(i, j)] = si.dot(&dfdv);
            if i != j {
                let dvi = &data.dvdq[i];
                data.dtau_dq[(j, i)] = data.dadq[i].dot(&phi) + psi.dot(&dvi.angular);
                data.dtau_dv[(j, i)] = dvi.dot(&phi) * 2.0 + psi.dot(&si.angular);
            }
            next = model.joints[i].parent;
        }
    }
}

/// The shared pass of [`rnea_derivatives`] and [`rnea_derivatives_fext`].
fn rnea_derivatives_impl<const NV: usize>(
    model: &Model<NV>,
    data: &mut Data<NV>,
    q: &SVector<f64, NV>,
    v: &SVector<f64, NV>,
    a: &SVector<f64, NV>,
    fext: Option<&[Force; NV]>,
) {
    derivatives_forward(model, data, q, v, Some(a));
    if let Some(fext) = fext {
        derivatives_external_forces(data, fext);
    }
    derivatives_composites(model, data);
    derivatives_entries(model, data);
}

/// Analytical partial derivatives of inverse dynamics (Pinocchio `computeRNEADerivatives`):
/// `∂τ/∂q` into `dtau_dq`, `∂τ/∂v` into `dtau_dv`, `∂τ/∂a = M(q)` into `m` (both triangles),
/// and `τ` itself into `tau`. Also fills `limi`, `omi`, `os`, `ov`, `oa_gf`, `oinertia`,
/// `oycrb`, `obcrb`, `of`, `dvdq`, `dadq`.
pub fn rnea_derivatives<const NV: usize>(
    model: &Model<NV>,
    data: &mut Data<NV>,
    q: &SVector<f64, NV>,
    v: &SVector<f64, NV>,
    a: &SVector<f64, NV>,
) {
    rnea_derivatives_impl(model, data, q, v, a, None);
}

/// [`rnea_derivatives`] with external forces `fext[i]` in the joints' local frames, held
/// fixed in those frames (they turn with the bodies as `q` changes).
pub fn rnea_derivatives_fext<const NV: usize>(
    model: &Model<NV>,
    data: &mut Data<NV>,
    q: &SVector<f64, NV>,
    v: &SVector<f64, NV>,
    a: &SVector<f64, NV>,
    fext: &[Force; NV],
) {
    rnea_derivatives_impl(model, data, q, v, a, Some(fext));
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::algorithms::test_model::{N, TREE, central_difference, forces, rel_err, state};
    use crate::algorithms::{crba, rnea_fext};
    use nalgebra::SMatrix;
    use proptest::prelude::*;
    use std::boxed::Box;

    /// Central differences of `rnea_fext` in q (`wrt_q`) or v.
    fn finite_difference(
        q: &SVector<f64, N>,
        v: &SVector<f64, N>,
        a: &SVector<f64, N>,
        f: &[Force; N],
        wrt_q: bool,
    ) -> SMatrix<f64, N, N> {
        let mut data = Box::new(Data::<N>::new());
        central_difference(q, v, wrt_q, 1e-6, |q, v| {
            *rnea_fext(&TREE, &mut data, q, v, a, f)
        })
    }

    proptest! {
        #[test]
        fn rnea_derivatives_match_finite_differences(
            q in state(2.0), v in state(2.0), a in state(3.0), f in forces(5.0)
        ) {
            let mut data = Box::new(Data::<N>::new());
            for fext in [[Force::ZERO; N], f] {
                rnea_derivatives_fext(&TREE, &mut data, &q, &v, &a, &fext);
                let (dq, dv, m, tau) = (data.dtau_dq, data.dtau_dv, data.m, data.tau);
                prop_assert!(rel_err(&dq, &finite_difference(&q, &v, &a, &fext, true)) < 1e-7);
                prop_assert!(rel_err(&dv, &finite_difference(&q, &v, &a, &fext, false)) < 1e-7);
                prop_assert!(rel_err(&tau, rnea_fext(&TREE, &mut data, &q, &v, &a, &fext)) < 1e-12);
                prop_assert!(rel_err(&m, crba(&TREE, &mut data, &q)) < 1e-12);
            }
            rnea_derivatives(&TREE, &mut data, &q, &v, &a);
            let dq = data.dtau_dq;
            rnea_derivatives_fext(&TREE, &mut data, &q, &v, &a, &[Force::ZERO; N]);
            prop_assert!(dq == data.dtau_dq);
        }
    }
}
