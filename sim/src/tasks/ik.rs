//! Differential inverse kinematics: the joint trajectory that moves the end effector along a
//! Cartesian path, by resolved-rate control (Whitney 1969) with a damped least-squares inverse
//! and a posture task in the null space.

use gmlmpc_core::algorithms::{ReferenceFrame, frame_jacobian, frame_placement};
use gmlmpc_core::contact::task_error::pose_error;
use gmlmpc_core::multibody::{Data, Model};
use gmlmpc_core::spatial::{Motion, Se3};
use nalgebra::{SMatrix, SVector, Vector6};

use super::{JointSample, TaskError};

/// Gain of the pose-error feedback that keeps the integration on the path (1/s).
const POSE_GAIN: f64 = 50.0;
/// Gain pulling the redundant joints back toward the initial posture (1/s).
const POSTURE_GAIN: f64 = 2.0;
/// Damping of the least-squares inverse.
const DAMPING: f64 = 1.0e-3;

/// The joint samples every `step` seconds over `[0, duration]` that track the end-effector
/// path `path(t) = (placement, LOCAL_WORLD_ALIGNED twist)` from `q0`:
/// `q̇ = J⁺ (ν_d + k e) + (I − J⁺ J) k_p (q₀ − q)`, `J⁺ = Jᵀ (J Jᵀ + λ² I)⁻¹`, integrated by
/// explicit Euler; accelerations by central differences of the velocities.
pub(crate) fn track_path<const NV: usize>(
    model: &Model<NV>,
    ee: usize,
    q0: &SVector<f64, NV>,
    path: impl Fn(f64) -> (Se3, Motion),
    step: f64,
    duration: f64,
) -> Result<Vec<JointSample<NV>>, TaskError> {
    if !(step > 0.0 && duration.is_finite() && duration >= 0.0 && duration / step < 1.0e7) {
        return Err(TaskError::InvalidParameter("path step and duration"));
    }
    let n = (duration / step).ceil() as usize + 1;
    let mut data = Box::new(Data::<NV>::new());
    let mut q = *q0;
    let mut samples = Vec::with_capacity(n);
    for k in 0..n {
        let (target, twist) = path(k as f64 * step);
        let j: SMatrix<f64, 6, NV> =
            *frame_jacobian(model, &mut data, &q, ee, ReferenceFrame::LocalWorldAligned)?;
        let actual = frame_placement(model, &data, ee)?;
        let nu: Vector6<f64> = twist.to_vector() + pose_error(&actual, &target) * POSE_GAIN;
        let jjt = j * j.transpose() + SMatrix::<f64, 6, 6>::identity() * (DAMPING * DAMPING);
        let chol = jjt.cholesky().ok_or(TaskError::InverseKinematics)?;
        // (J Jᵀ + λ² I)⁻¹ J is symmetric-solve of J; its transpose is J⁺.
        let pinv: SMatrix<f64, NV, 6> = chol.solve(&j).transpose();
        let null = SMatrix::<f64, NV, NV>::identity() - pinv * j;
        let v = pinv * nu + null * ((q0 - q) * POSTURE_GAIN);
        if !v.iter().all(|x| x.is_finite()) {
            return Err(TaskError::InverseKinematics);
        }
        samples.push(JointSample {
            q,
            v,
            a: SVector::zeros(),
        });
        q += v * step;
    }
    for k in 1..n.saturating_sub(1) {
        samples[k].a = (samples[k + 1].v - samples[k - 1].v) / (2.0 * step);
    }
    Ok(samples)
}
