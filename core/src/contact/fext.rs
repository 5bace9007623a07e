//! The contact wrench as an external force of forward dynamics, and the contact terms of the
//! forward-dynamics derivatives.
//!
//! The environment pushes on the robot with `−λ_c` at the end-effector origin. As the
//! world-origin wrench `F = [f; n + p × f]` (`λ_c = [f; n]`, `p` the end-effector origin),
//! the force on the end-effector joint `i` in its local frame is `fext_i = −X_i*⁻¹ F`, whose
//! generalized force is `J_iᵀ fext_i = −J_eeᵀ λ_c`. [`aba_derivatives_fext`] holds `fext_i`
//! fixed in the local frame; the missing part is
//! `M⁻¹ J_iᵀ ∂fext_i/∂x = −M⁻¹ J_wᵀ (∂F/∂x − [s_j ×* F]_{x = q_j})`, with `J_w` the world
//! motion subspaces `s_j` of the joints supporting the end effector (a force fixed in the
//! world moves in the local frame of a body turning with `s_j`).
//!
//! [`aba_derivatives_fext`]: crate::algorithms::aba_derivatives_fext

use nalgebra::{SVector, Vector3, Vector6};

use super::smd::{PdGains, SmdEnvironment};
use super::task_error::{FrameErrors, FrameMotion, FrameReference, FrameState, TrackingErrors};
use super::{Error, finite};
use crate::algorithms::{Error as AlgorithmError, forward_kinematics_acc};
use crate::multibody::{Data, Model};
use crate::spatial::{Force, Se3};

/// The external forces of the contact wrench `λ_c` (LOCAL_WORLD_ALIGNED, applied by the robot
/// on the environment at frame `frame_id`, placed at `placement`): `−λ_c` on the frame's joint,
/// in that joint's local frame, zero on every other joint. `data` holds a kinematic pass at
/// the configuration of `placement` (its `omi`).
pub fn contact_fext<const NV: usize>(
    model: &Model<NV>,
    data: &Data<NV>,
    frame_id: usize,
    placement: &Se3,
    lambda: &Vector6<f64>,
) -> Result<[Force; NV], Error> {
    let joint = model
        .frames
        .get(frame_id)
        .ok_or(AlgorithmError::UnknownFrame)?
        .joint;
    let mut fext = [Force::ZERO; NV];
    let slot = fext.get_mut(joint).ok_or(AlgorithmError::UnknownFrame)?;
    *slot = -data.omi[joint].act_inv_force(&world_wrench(placement, lambda));
    Ok(fext)
}

/// `λ = [f; n]` at the frame origin `p` as the wrench at the world origin, `[f; n + p × f]`.
#[inline(always)]
fn world_wrench(placement: &Se3, lambda: &Vector6<f64>) -> Force {
    let f = Vector3::new(lambda[0], lambda[1], lambda[2]);
    let n = Vector3::new(lambda[3], lambda[4], lambda[5]);
    Force::new(f, n + placement.translation.cross(&f))
}

/// What the contact terms of the forward-dynamics derivatives need at one state: the frame's
/// state, its errors with their derivatives, and `λ_c`
/// ([`EeContact::linearise_from_data`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContactLinearisation<const NV: usize> {
    /// The contact frame's motion, Jacobian and `∂ν/∂q`.
    pub frame: FrameState<NV>,
    /// Its pose and twist errors and their derivatives.
    pub errors: FrameErrors<NV>,
    /// The wrench `λ_c` of eq. (3).
    pub lambda: Vector6<f64>,
}

/// The SMD environment of eq. (3) acting at an operational frame of a robot, with the PD
/// surrogate of eq. (4).
///
/// The wrench depends on the frame's placement and twist only, so it can be evaluated on the
/// kinematic pass of the dynamics algorithm itself: in an action model,
/// [`aba_state_fext`] with [`calc_from_data`](Self::calc_from_data) gives `q̈`, and
/// [`aba_derivatives_state_fext`] with [`linearise_from_data`](Self::linearise_from_data)
/// and [`add_inverse_dynamics_derivatives`](Self::add_inverse_dynamics_derivatives) its
/// derivatives. `∂q̈/∂τ = M⁻¹` is unchanged (the wrench depends on the state only).
/// [`calc`](Self::calc) runs a kinematic pass of its own.
///
/// ```
/// # use gmlmpc_core::algorithms::{aba_derivatives_state_fext, aba_state_fext, forward_kinematics, frame_placement};
/// # use gmlmpc_core::contact::{EeContact, FrameReference, PdGains, SmdEnvironment};
/// # use gmlmpc_core::multibody::Data;
/// # use gmlmpc_core::robots::MOBILE_IIWA14;
/// # use nalgebra::{SVector, Vector3, Vector6};
/// // A 12 kg payload at the flange, held against gravity (f_s = −m g).
/// let environment = SmdEnvironment::new(
///     12.0, Vector3::repeat(0.02), 0.0, 0.0, Vector3::new(0.0, 0.0, 12.0 * 9.81), Vector3::zeros(),
/// )?;
/// let gains = PdGains::new(Vector6::repeat(100.0), Vector6::repeat(20.0))?;
/// let ee = MOBILE_IIWA14.frame_index("ee").unwrap();
/// let contact = EeContact { model: &MOBILE_IIWA14, frame_id: ee, environment, gains };
/// let mut data = Box::new(Data::new());
/// let (q, v, tau) = (SVector::zeros(), SVector::zeros(), SVector::zeros());
/// forward_kinematics(&MOBILE_IIWA14, &mut data, &q);
/// let reference = FrameReference::at_rest(frame_placement(&MOBILE_IIWA14, &data, ee)?);
/// let lambda = aba_state_fext(&MOBILE_IIWA14, &mut data, &q, &v, &tau, |d| {
///     contact.calc_from_data(d, &reference)
/// })?;
/// let a = data.ddq;
/// let at = aba_derivatives_state_fext(
///     &MOBILE_IIWA14,
///     &mut data,
///     &q,
///     &v,
///     &tau,
///     |d| contact.linearise_from_data(d, &reference),
///     |d, at| contact.add_inverse_dynamics_derivatives(d, at),
/// )?;
/// // data.ddq_dq, data.ddq_dv: total derivatives of q̈; data.minv: ∂q̈/∂τ.
/// # assert!(lambda[2] > 0.0 && at.lambda == lambda && a.iter().all(|x| x.is_finite()));
/// # Ok::<(), gmlmpc_core::contact::Error>(())
/// ```
///
/// [`aba_state_fext`]: crate::algorithms::aba_state_fext
/// [`aba_derivatives_state_fext`]: crate::algorithms::aba_derivatives_state_fext
#[derive(Clone, Copy, Debug)]
pub struct EeContact<'m, const NV: usize> {
    /// The robot.
    pub model: &'m Model<NV>,
    /// The contact frame (`model.frame_index("ee")`).
    pub frame_id: usize,
    /// The environment's parameters.
    pub environment: SmdEnvironment,
    /// The gains of eq. (4).
    pub gains: PdGains,
}

impl<const NV: usize> EeContact<'_, NV> {
    /// `(λ_c, fext)` at `(q, v)` and `reference`: runs a kinematic pass on `data` (fills
    /// `limi`, `omi`, `os`, `ov`, `oa`). [`Error::NonFinite`] for a non-finite input.
    pub fn calc(
        &self,
        data: &mut Data<NV>,
        q: &SVector<f64, NV>,
        v: &SVector<f64, NV>,
        reference: &FrameReference,
    ) -> Result<(Vector6<f64>, [Force; NV]), Error> {
        finite(q)?;
        finite(v)?;
        forward_kinematics_acc(self.model, data, q, v, &SVector::zeros());
        self.calc_from_data(data, reference)
    }

    /// `(λ_c, fext)` from `data` after a pass at `(q, v)` that fills `omi` and `ov` (the
    /// kinematic pass of [`aba_state_fext`](crate::algorithms::aba_state_fext), or
    /// [`forward_kinematics_acc`]).
    pub fn calc_from_data(
        &self,
        data: &Data<NV>,
        reference: &FrameReference,
    ) -> Result<(Vector6<f64>, [Force; NV]), Error> {
        let motion = FrameMotion::from_data(self.model, data, self.frame_id)?;
        let errors = TrackingErrors::new(&motion, reference)?;
        let lambda = self
            .environment
            .wrench(&self.gains, &motion, &errors, reference)?;
        let fext = contact_fext(self.model, data, self.frame_id, &motion.placement, &lambda)?;
        Ok((lambda, fext))
    }

    /// The [`ContactLinearisation`] and `fext` from `data` after a pass at `(q, v)` that
    /// fills `omi`, `os` and `ov` (the kinematic pass of
    /// [`aba_derivatives_state_fext`](crate::algorithms::aba_derivatives_state_fext)).
    pub fn linearise_from_data(
        &self,
        data: &Data<NV>,
        reference: &FrameReference,
    ) -> Result<(ContactLinearisation<NV>, [Force; NV]), Error> {
        let frame = FrameState::from_data(self.model, data, self.frame_id)?;
        let errors = FrameErrors::new(&frame, reference)?;
        let lambda =
            self.environment
                .wrench(&self.gains, &frame.motion, &errors.value, reference)?;
        let fext = contact_fext(
            self.model,
            data,
            self.frame_id,
            &frame.motion.placement,
            &lambda,
        )?;
        let at = ContactLinearisation {
            frame,
            errors,
            lambda,
        };
        Ok((at, fext))
    }

    /// Adds the contact terms to `data.dtau_dq` and `data.dtau_dv`, which must hold `∂τ/∂(q, v)`
    /// of inverse dynamics with `fext` held fixed in the joints' local frames (as
    /// [`aba_derivatives_state_fext`](crate::algorithms::aba_derivatives_state_fext) hands them
    /// to its `fext_derivatives`, or [`rnea_derivatives_fext`] and
    /// [`aba_derivatives_fext`] leave them) and `at` from
    /// [`linearise_from_data`](Self::linearise_from_data) at the same `(q, v)`; afterwards they
    /// are the total derivatives of `τ(q, v, a) = rnea(q, v, a, fext(q, v))`, whose
    /// `−M⁻¹ ∂τ/∂(q, v)` is `∂q̈/∂(q, v)` of `q̈(q, v) = aba(q, v, τ, fext(q, v))`.
    ///
    /// [`rnea_derivatives_fext`]: crate::algorithms::rnea_derivatives_fext
    /// [`aba_derivatives_fext`]: crate::algorithms::aba_derivatives_fext
    pub fn add_inverse_dynamics_derivatives(
        &self,
        data: &mut Data<NV>,
        at: &ContactLinearisation<NV>,
    ) -> Result<(), Error> {
        let state = &at.frame;
        let (mut dl_dq, dl_dv) =
            self.environment
                .wrench_derivatives(&self.gains, state, &at.errors)?;
        let wrench = world_wrench(&state.motion.placement, &at.lambda);
        // The generalized force is −J_wᵀ F, F = [f; n + p × f] the wrench at the world origin,
        // so ∂τ gains J_wᵀ (∂F/∂x − [s_j ×* F]_{x = q_j}) over the supporting joints. With
        // `s_k · F(λ) = J_k · λ` (J the LOCAL_WORLD_ALIGNED Jacobian, zero off the supporting
        // joints) and `∂p/∂q_j = J_v,j` turning the moment of f, the first part is
        // `Jᵀ (∂λ/∂x + [0; J_v,j × f])`.
        for j in 0..NV {
            let jv = state.jacobian.fixed_view::<3, 1>(0, j).into_owned();
            let mut moment = dl_dq.fixed_view_mut::<3, 1>(3, j);
            moment += jv.cross(&wrench.linear);
        }
        data.dtau_dq.gemm_tr(1.0, &state.jacobian, &dl_dq, 1.0);
        data.dtau_dv.gemm_tr(1.0, &state.jacobian, &dl_dv, 1.0);
        // The second part, −s_k · (s_j ×* F) = F · (s_j × s_k), is antisymmetric in (k, j) and
        // zero on the diagonal: one product per pair of supporting joints.
        let joint = self
            .model
            .frames
            .get(self.frame_id)
            .ok_or(AlgorithmError::UnknownFrame)?
            .joint;
        let mut next = Some(joint);
        while let Some(j) = next {
            let moved = data.os[j].cross_force(&wrench);
            let mut k_next = self.model.joints[j].parent;
            while let Some(k) = k_next {
                let x = data.os[k].dot(&moved);
                data.dtau_dq[(k, j)] -= x;
                data.dtau_dq[(j, k)] += x;
                k_next = self.model.joints[k].parent;
            }
            next = self.model.joints[j].parent;
        }
        finite(&data.dtau_dq)?;
        finite(&data.dtau_dv)?;
        Ok(())
    }
}
