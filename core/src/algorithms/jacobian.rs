//! Frame Jacobian (Pinocchio `computeFrameJacobian`).

use nalgebra::SVector;

use crate::multibody::{Data, Model};
use crate::spatial::Se3;

use super::kinematics::{forward_kinematics, world_subspace};
use super::{Error, ReferenceFrame, frames::frame_of};

/// The Jacobian `J` of frame `frame_id` at `q` (rows: linear 0..3, angular 3..6), so that
/// `J v` is the frame's spatial velocity in the sense `rf`:
/// - `World`: at the world origin in world axes (column = joint motion subspace in world);
/// - `LocalWorldAligned`: velocity of the frame origin and angular velocity, in world axes;
/// - `Local`: the same twist in frame axes, `blockdiag(Rᵀ, Rᵀ) · J_lwa`.
///
/// Columns of joints that do not support the frame are zero. Runs its own kinematic pass;
/// fills `limi`, `omi`, the supporting `os` and `jacobian`.
pub fn frame_jacobian<'d, const NV: usize>(
    model: &Model<NV>,
    data: &'d mut Data<NV>,
    q: &SVector<f64, NV>,
    frame_id: usize,
    rf: ReferenceFrame,
) -> Result<&'d nalgebra::SMatrix<f64, 6, NV>, Error> {
    let f = frame_of(model, frame_id)?;
    forward_kinematics(model, data, q);
    let omf = &data.omi[f.joint] * &Se3::from_placement(&f.placement);
    let p = omf.translation;
    data.jacobian.fill(0.0);
    let mut next = Some(f.joint);
    while let Some(k) = next {
        let joint = &model.joints[k];
        let s = world_subspace(joint, &data.omi[k]);
        data.os[k] = s;
        let (lin, ang) = match rf {
            ReferenceFrame::World => (s.linear, s.angular),
            ReferenceFrame::LocalWorldAligned => (s.linear + s.angular.cross(&p), s.angular),
            ReferenceFrame::Local => (
                omf.rotation.tr_mul(&(s.linear + s.angular.cross(&p))),
                omf.rotation.tr_mul(&s.angular),
            ),
        };
        let mut col = data.jacobian.column_mut(k);
        col.fixed_rows_mut::<3>(0).copy_from(&lin);
        col.fixed_rows_mut::<3>(3).copy_from(&ang);
        next = joint.parent;
    }
    Ok(&data.jacobian)
}
