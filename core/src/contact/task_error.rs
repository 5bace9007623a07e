//! Task errors of an operational frame with respect to its reference, and their derivatives
//! with respect to the robot state: the pose error `e` and twist error `ė` of eqs. (3)–(4), and
//! the end-effector and base errors `e_x` the estimators observe (section II-B).
//!
//! Errors are desired minus actual, LOCAL_WORLD_ALIGNED: `e = [p_d − p; log3(R_d Rᵀ)]`,
//! `ė = ν_d − ν`. With `R(q + δq) = exp3(J_ω δq) R`, the orientation error moves as
//! `log3(E exp3(−J_ω δq)) ≈ log3(E) − Jlog3(log3 E) J_ω δq` (`E = R_d Rᵀ`, `Jlog3` the inverse
//! right Jacobian of SO(3)).

use nalgebra::{Matrix3, SMatrix, Vector6};

use super::{Error, finite};
use crate::algorithms::Error as AlgorithmError;
use crate::multibody::{Data, Model};
use crate::spatial::{Motion, Se3, log3, skew, skew_square};

/// The desired motion of a frame: placement in the world, and LOCAL_WORLD_ALIGNED twist and
/// classical acceleration (`ẍ_d` of eq. (4)).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FrameReference {
    /// Desired world placement.
    pub placement: Se3,
    /// Desired twist `(ṗ_d, ω_d)` in world axes.
    pub twist: Motion,
    /// Desired acceleration `(p̈_d, ω̇_d)` in world axes.
    pub acceleration: Motion,
}

impl FrameReference {
    /// Holding `placement` at rest.
    pub const fn at_rest(placement: Se3) -> Self {
        FrameReference {
            placement,
            twist: Motion::ZERO,
            acceleration: Motion::ZERO,
        }
    }
}

/// The pose error `[p_d − p; log3(R_d Rᵀ)]` of `actual` with respect to `desired`.
pub fn pose_error(actual: &Se3, desired: &Se3) -> Vector6<f64> {
    let dp = desired.translation - actual.translation;
    let dr = log3(&(desired.rotation * actual.rotation.transpose()));
    Vector6::new(dp.x, dp.y, dp.z, dr.x, dr.y, dr.z)
}

/// The twist error `ν_d − ν`.
pub fn twist_error(actual: &Motion, desired: &Motion) -> Vector6<f64> {
    (*desired - *actual).to_vector()
}

/// `Jlog3(ω)`, the inverse right Jacobian of SO(3) at `exp3(ω)` (Pinocchio `Jlog3`):
/// `log3(exp3(ω) exp3(δ)) ≈ ω + Jlog3(ω) δ`,
/// `Jlog3 = I + ½ [ω]× + (1/θ² − cot(θ/2)/(2θ)) [ω]×²` (singular at `θ = π`).
pub fn jlog3(w: &nalgebra::Vector3<f64>) -> Matrix3<f64> {
    let theta = w.norm();
    let coef = if theta < 1e-4 {
        1.0 / 12.0 + theta * theta / 720.0
    } else {
        let half = 0.5 * theta;
        1.0 / (theta * theta) - libm::cos(half) / (libm::sin(half) * 2.0 * theta)
    };
    Matrix3::identity() + skew(w) * 0.5 + skew_square(w) * coef
}

/// The motion of a frame: its world placement and LOCAL_WORLD_ALIGNED twist.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FrameMotion {
    /// World placement `oMf`.
    pub placement: Se3,
    /// Twist `(ṗ, ω)` in world axes.
    pub twist: Motion,
}

impl FrameMotion {
    /// The motion of frame `frame_id` from `data` after a pass that fills `omi` and `ov`
    /// ([`forward_kinematics_acc`](crate::algorithms::forward_kinematics_acc), `aba`,
    /// `aba_derivatives`, `rnea`); [`Error::NonFinite`] unless finite.
    pub fn from_data<const NV: usize>(
        model: &Model<NV>,
        data: &Data<NV>,
        frame_id: usize,
    ) -> Result<Self, Error> {
        let f = model
            .frames
            .get(frame_id)
            .ok_or(AlgorithmError::UnknownFrame)?;
        let placement = data.omi[f.joint] * Se3::from_placement(&f.placement);
        let body = data.ov[f.joint];
        let p = placement.translation;
        let twist = Motion::new(body.linear + body.angular.cross(&p), body.angular);
        finite(&twist.to_vector())?;
        finite(&p)?;
        Ok(FrameMotion { placement, twist })
    }
}

/// The kinematic state of a frame and its first-order variation: its [`FrameMotion`], the
/// Jacobian `J` of the twist `ν = J(q) v` and `∂ν/∂q`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FrameState<const NV: usize> {
    /// Placement and twist.
    pub motion: FrameMotion,
    /// LOCAL_WORLD_ALIGNED Jacobian `J` (rows: linear, angular).
    pub jacobian: SMatrix<f64, 6, NV>,
    /// `∂ν/∂q` at fixed `v`.
    pub twist_dq: SMatrix<f64, 6, NV>,
}

impl<const NV: usize> FrameState<NV> {
    /// The state of frame `frame_id` from `data` after a pass that fills `omi`, `os` and `ov`
    /// ([`forward_kinematics_acc`](crate::algorithms::forward_kinematics_acc), `aba`,
    /// `aba_derivatives`, `rnea`).
    ///
    /// With `V` the world velocity of the frame's body and `s_j` the world motion subspaces
    /// of its supporting joints, `∂V/∂q_j = s_j × (V − V_λ(j))`; then `ṗ = V_v + V_ω × p`
    /// gives `∂ṗ/∂q_j = ∂V_v/∂q_j + ∂V_ω/∂q_j × p + ω × J_v,j`.
    pub fn from_data(model: &Model<NV>, data: &Data<NV>, frame_id: usize) -> Result<Self, Error> {
        let motion = FrameMotion::from_data(model, data, frame_id)?;
        let joint = model.frames[frame_id].joint;
        let p = motion.placement.translation;
        let body = data.ov[joint];
        let mut jacobian = SMatrix::<f64, 6, NV>::zeros();
        let mut twist_dq = SMatrix::<f64, 6, NV>::zeros();
        let mut next = Some(joint);
        while let Some(j) = next {
            let s = data.os[j];
            let parent = model.joints[j].parent;
            let v_parent = parent.map_or(Motion::ZERO, |k| data.ov[k]);
            let jv = s.linear + s.angular.cross(&p);
            let dv = s.cross(&(body - v_parent));
            let dlin = dv.linear + dv.angular.cross(&p) + body.angular.cross(&jv);
            let mut col = jacobian.column_mut(j);
            col.fixed_rows_mut::<3>(0).copy_from(&jv);
            col.fixed_rows_mut::<3>(3).copy_from(&s.angular);
            let mut col = twist_dq.column_mut(j);
            col.fixed_rows_mut::<3>(0).copy_from(&dlin);
            col.fixed_rows_mut::<3>(3).copy_from(&dv.angular);
            next = parent;
        }
        finite(&jacobian)?;
        finite(&twist_dq)?;
        Ok(FrameState {
            motion,
            jacobian,
            twist_dq,
        })
    }
}

/// The pose error `e = [p_d − p; log3(R_d Rᵀ)]` and twist error `ė = ν_d − ν` of a frame
/// with respect to its reference.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TrackingErrors {
    /// `e = [p_d − p; log3(R_d Rᵀ)]`.
    pub pose: Vector6<f64>,
    /// `ė = ν_d − ν`.
    pub twist: Vector6<f64>,
}

impl TrackingErrors {
    /// The errors of `motion` with respect to `reference`; [`Error::NonFinite`] for a
    /// non-finite reference.
    pub fn new(motion: &FrameMotion, reference: &FrameReference) -> Result<Self, Error> {
        let errors = TrackingErrors {
            pose: pose_error(&motion.placement, &reference.placement),
            twist: twist_error(&motion.twist, &reference.twist),
        };
        finite(&errors.pose)?;
        finite(&errors.twist)?;
        Ok(errors)
    }
}

/// The [`TrackingErrors`] of a frame and the derivative of the pose error with respect to `q`
/// (it does not depend on `v`). The twist error's are those of the [`FrameState`], negated:
/// `∂ė/∂q = −∂ν/∂q`, `∂ė/∂v = −J`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FrameErrors<const NV: usize> {
    /// `e` and `ė`.
    pub value: TrackingErrors,
    /// `∂e/∂q = −[J_v; Jlog3(e_R) J_ω]`.
    pub pose_dq: SMatrix<f64, 6, NV>,
}

impl<const NV: usize> FrameErrors<NV> {
    /// The errors of `state` with respect to `reference`; [`Error::NonFinite`] for a
    /// non-finite reference or an orientation error at `θ = π` (where `Jlog3` is singular).
    pub fn new(state: &FrameState<NV>, reference: &FrameReference) -> Result<Self, Error> {
        let value = TrackingErrors::new(&state.motion, reference)?;
        let jlog = jlog3(&value.pose.fixed_rows::<3>(3).into_owned());
        let mut pose_dq = -state.jacobian;
        let angular = -(jlog * state.jacobian.fixed_rows::<3>(3));
        pose_dq.fixed_rows_mut::<3>(3).copy_from(&angular);
        finite(&pose_dq)?;
        Ok(FrameErrors { value, pose_dq })
    }
}
