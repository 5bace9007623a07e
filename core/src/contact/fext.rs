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

use nalgebra::{SMatrix, SVector, Vector3, Vector6};

use super::smd::{PdGains, SmdEnvironment};
use super::task_error::{FrameErrors, FrameReference, FrameState};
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

/// The SMD environment of eq. (3) acting at an operational frame of a robot, with the PD
/// surrogate of eq. (4).
///
/// In an action model: [`calc`](Self::calc) at `(q, v)` gives `fext`, then
/// `aba_fext(q, v, τ, fext)`; for derivatives, `aba_derivatives_fext(q, v, τ, fext)` and then
/// [`add_forward_dynamics_derivatives`](Self::add_forward_dynamics_derivatives). `∂q̈/∂τ = M⁻¹`
/// is unchanged (the wrench depends on the state only).
///
/// ```
/// # use gmlmpc_core::algorithms::{aba_derivatives_fext, aba_fext, forward_kinematics, frame_placement};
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
/// let (lambda, fext) = contact.calc(&mut data, &q, &v, &reference)?;
/// let a = *aba_fext(&MOBILE_IIWA14, &mut data, &q, &v, &tau, &fext);
/// aba_derivatives_fext(&MOBILE_IIWA14, &mut data, &q, &v, &tau, &fext)?;
/// contact.add_forward_dynamics_derivatives(&mut data, &reference)?;
/// // data.ddq_dq, data.ddq_dv: total derivatives of q̈; data.minv: ∂q̈/∂τ.
/// # assert!(lambda[2] > 0.0 && a.iter().all(|x| x.is_finite()));
/// # Ok::<(), gmlmpc_core::contact::Error>(())
/// ```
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
        let state = FrameState::from_data(self.model, data, self.frame_id)?;
        let errors = FrameErrors::new(&state, reference)?;
        let lambda = self
            .environment
            .wrench(&self.gains, &state, &errors, reference)?;
        let fext = contact_fext(self.model, data, self.frame_id, &state.placement, &lambda)?;
        Ok((lambda, fext))
    }

    /// Adds the contact terms to `data.ddq_dq` and `data.ddq_dv`, which must hold
    /// `aba_derivatives_fext(q, v, τ, fext)` with `fext` from [`calc`](Self::calc) at the same
    /// `(q, v)` and `reference`; afterwards they are the total derivatives of
    /// `q̈(q, v) = aba(q, v, τ, fext(q, v))`. Returns `λ_c`.
    pub fn add_forward_dynamics_derivatives(
        &self,
        data: &mut Data<NV>,
        reference: &FrameReference,
    ) -> Result<Vector6<f64>, Error> {
        let state = FrameState::from_data(self.model, data, self.frame_id)?;
        let errors = FrameErrors::new(&state, reference)?;
        let env = &self.environment;
        let lambda = env.wrench(&self.gains, &state, &errors, reference)?;
        let (dl_dq, dl_dv) = env.wrench_derivatives(&self.gains, &state, &errors)?;
        let wrench = world_wrench(&state.placement, &lambda);
        // Generalized-force derivatives −J_wᵀ (∂F/∂x − s_j ×* F) over the supporting joints.
        let mut dq_force = SMatrix::<f64, NV, NV>::zeros();
        let mut dv_force = SMatrix::<f64, NV, NV>::zeros();
        let joint = self.model.frames[self.frame_id].joint;
        for j in 0..NV {
            let dl = Vector6::from(dl_dq.column(j));
            let jv = state.jacobian.fixed_view::<3, 1>(0, j).into_owned();
            let mut dq_wrench = world_wrench(&state.placement, &dl);
            dq_wrench.angular += jv.cross(&wrench.linear);
            let dv_wrench = world_wrench(&state.placement, &Vector6::from(dl_dv.column(j)));
            let mut next = Some(joint);
            while let Some(k) = next {
                let s = data.os[k];
                dq_force[(k, j)] = -s.dot(&dq_wrench);
                dv_force[(k, j)] = -s.dot(&dv_wrench);
                next = self.model.joints[k].parent;
            }
        }
        let mut next = Some(joint);
        while let Some(j) = next {
            let moved = data.os[j].cross_force(&wrench);
            let mut k_next = Some(joint);
            while let Some(k) = k_next {
                dq_force[(k, j)] += data.os[k].dot(&moved);
                k_next = self.model.joints[k].parent;
            }
            next = self.model.joints[j].parent;
        }
        data.ddq_dq += data.minv * dq_force;
        data.ddq_dv += data.minv * dv_force;
        finite(&data.ddq_dq)?;
        finite(&data.ddq_dv)?;
        Ok(lambda)
    }
}
