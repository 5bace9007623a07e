//! Recursive Newton–Euler algorithm (Featherstone 2008, §5.3) in the world frame, and its
//! special cases: generalized gravity and nonlinear effects.

use nalgebra::{SVector, Vector3};

use crate::multibody::{Data, Model};
use crate::spatial::{Force, Motion};

use super::kinematics::{kinematic_step, world_inertia};

/// The root acceleration `−g` that carries gravity through the tree.
#[inline(always)]
pub(crate) fn minus_gravity<const NV: usize>(model: &Model<NV>) -> Motion {
    let g = &model.gravity;
    Motion::new(Vector3::new(-g[0], -g[1], -g[2]), Vector3::zeros())
}

/// The shared pass: `τ = M(q) a + C(q, v) v + g(q) − Σ J_iᵀ fext_i` into `data.tau`
/// (`a = None` means zero acceleration).
#[inline(always)]
fn rnea_impl<const NV: usize>(
    model: &Model<NV>,
    data: &mut Data<NV>,
    q: &SVector<f64, NV>,
    v: &SVector<f64, NV>,
    a: Option<&SVector<f64, NV>>,
    fext: Option<&[Force; NV]>,
) {
    let a_root = minus_gravity(model);
    for i in 0..NV {
        let parent = kinematic_step(model, data, i, q[i]);
        let (vp, ap) = match parent {
            Some(p) => (data.ov[p], data.oa_gf[p]),
            None => (Motion::ZERO, a_root),
        };
        let s = data.os[i];
        let ov = vp + s * v[i];
        let mut oa = ap + vp.cross(&s) * v[i];
        if let Some(a) = a {
            oa += s * a[i];
        }
        let y = world_inertia(&model.joints[i], &data.omi[i]);
        let h = y.apply(&ov);
        let mut f = y.apply(&oa) + ov.cross_force(&h);
        if let Some(fext) = fext {
            f -= data.omi[i].act_force(&fext[i]);
        }
        data.ov[i] = ov;
        data.oa_gf[i] = oa;
        data.oinertia[i] = y;
        data.of[i] = f;
    }
    for i in (0..NV).rev() {
        let f = data.of[i];
        data.tau[i] = data.os[i].dot(&f);
        if let Some(p) = model.joints[i].parent {
            data.of[p] += f;
        }
    }
}

/// Inverse dynamics (Pinocchio `rnea`): `τ = M(q) a + C(q, v) v + g(q)`.
///
/// Fills `limi`, `omi`, `os`, `ov`, `oa_gf`, `oinertia`, `of` (subtree forces) and `tau`.
///
/// ```
/// # use gmlmpc_core::{algorithms::rnea, multibody::*};
/// # use nalgebra::SVector;
/// const ARM: Model<1> = Model {
///     name: "pendulum",
///     joints: [Joint {
///         name: "hinge",
///         kind: JointKind::Revolute { axis: [0.0, 1.0, 0.0] },
///         parent: None,
///         placement: Placement::IDENTITY,
///         inertia: BodyInertia { mass: 2.0, com: [0.5, 0.0, 0.0], inertia: [[1e-3, 0.0, 0.0], [0.0, 1e-3, 0.0], [0.0, 0.0, 1e-3]] },
///         limits: JointLimits { lower: -3.0, upper: 3.0, velocity: 1.0, effort: 10.0 },
///     }],
///     frames: &[],
///     gravity: [0.0, 0.0, -9.81],
/// };
/// let mut data = Data::new();
/// let z = SVector::<f64, 1>::zeros();
/// // Gravity pulls the arm (along +x) down with a moment m g l = 2 · 9.81 · 0.5 about +y;
/// // holding it takes the opposite torque.
/// let tau = rnea(&ARM, &mut data, &z, &z, &z);
/// assert!((tau[0] + 9.81).abs() < 1e-12);
/// ```
pub fn rnea<'d, const NV: usize>(
    model: &Model<NV>,
    data: &'d mut Data<NV>,
    q: &SVector<f64, NV>,
    v: &SVector<f64, NV>,
    a: &SVector<f64, NV>,
) -> &'d SVector<f64, NV> {
    rnea_impl(model, data, q, v, Some(a), None);
    &data.tau
}

/// Inverse dynamics with external forces: `τ = M a + C v + g − Σ_i J_iᵀ fext_i`, where
/// `fext[i]` acts on the body of joint `i` and is expressed in joint `i`'s local frame
/// (Pinocchio's convention). Fills the same fields as [`rnea`].
pub fn rnea_fext<'d, const NV: usize>(
    model: &Model<NV>,
    data: &'d mut Data<NV>,
    q: &SVector<f64, NV>,
    v: &SVector<f64, NV>,
    a: &SVector<f64, NV>,
    fext: &[Force; NV],
) -> &'d SVector<f64, NV> {
    rnea_impl(model, data, q, v, Some(a), Some(fext));
    &data.tau
}

/// Nonlinear effects (Pinocchio `nonLinearEffects`): `C(q, v) v + g(q)`, RNEA at zero
/// acceleration. Fills the fields of [`rnea`] (with `tau = nle`) and `nle`.
pub fn nonlinear_effects<'d, const NV: usize>(
    model: &Model<NV>,
    data: &'d mut Data<NV>,
    q: &SVector<f64, NV>,
    v: &SVector<f64, NV>,
) -> &'d SVector<f64, NV> {
    rnea_impl(model, data, q, v, None, None);
    data.nle = data.tau;
    &data.nle
}

/// Generalized gravity (Pinocchio `computeGeneralizedGravity`): `g(q)`, RNEA at zero velocity
/// and acceleration, where each body force reduces to `Y_i (−g)`.
/// Fills `limi`, `omi`, `os`, `oinertia`, `of` and `g`.
pub fn generalized_gravity<'d, const NV: usize>(
    model: &Model<NV>,
    data: &'d mut Data<NV>,
    q: &SVector<f64, NV>,
) -> &'d SVector<f64, NV> {
    let a_root = minus_gravity(model);
    for i in 0..NV {
        kinematic_step(model, data, i, q[i]);
        let y = world_inertia(&model.joints[i], &data.omi[i]);
        data.of[i] = y.apply(&a_root);
        data.oinertia[i] = y;
    }
    for i in (0..NV).rev() {
        let f = data.of[i];
        data.g[i] = data.os[i].dot(&f);
        if let Some(p) = model.joints[i].parent {
            data.of[p] += f;
        }
    }
    &data.g
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::algorithms::test_model::{N, TREE, forces, rel_err, state};
    use crate::algorithms::{ReferenceFrame, crba, frame_jacobian};
    use proptest::prelude::*;
    use std::boxed::Box;

    proptest! {
        #[test]
        fn rnea_is_mass_matrix_times_a_plus_nle(q in state(2.0), v in state(2.0), a in state(3.0)) {
            let mut data = Box::new(Data::<N>::new());
            let tau = *rnea(&TREE, &mut data, &q, &v, &a);
            let m = *crba(&TREE, &mut data, &q);
            let nle = *nonlinear_effects(&TREE, &mut data, &q, &v);
            let g = *generalized_gravity(&TREE, &mut data, &q);
            prop_assert!(rel_err(&(m * a + nle), &tau) < 1e-12);
            let z = SVector::zeros();
            prop_assert!(rel_err(&g, rnea(&TREE, &mut data, &q, &z, &z)) < 1e-12);
            prop_assert!(rel_err(&nle, rnea(&TREE, &mut data, &q, &v, &z)) < 1e-12);
        }

        /// `fext[i]` in joint i's frame maps to torques through the LOCAL Jacobian of a frame
        /// at joint i's origin.
        #[test]
        fn external_forces_enter_through_local_jacobians(
            q in state(2.0), v in state(2.0), a in state(3.0), f in forces(5.0)
        ) {
            let mut data = Box::new(Data::<N>::new());
            let mut expected = *rnea(&TREE, &mut data, &q, &v, &a);
            for (i, fi) in f.iter().enumerate() {
                let j = frame_jacobian(&TREE, &mut data, &q, i, ReferenceFrame::Local).unwrap();
                expected -= j.transpose() * fi.to_vector();
            }
            let tau = rnea_fext(&TREE, &mut data, &q, &v, &a, &f);
            prop_assert!(rel_err(tau, &expected) < 1e-12);
        }
    }
}
