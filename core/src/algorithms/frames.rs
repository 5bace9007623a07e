//! Operational frames: placement, velocity and classical acceleration (Pinocchio
//! `updateFramePlacement`, `getFrameVelocity`, `getFrameClassicalAcceleration`).

use crate::multibody::{Data, Frame, Model};
use crate::spatial::{Motion, Se3};

use super::{Error, ReferenceFrame};

/// The frame with index `frame_id`.
#[inline(always)]
pub(crate) fn frame_of<const NV: usize>(
    model: &Model<NV>,
    frame_id: usize,
) -> Result<&Frame, Error> {
    model.frames.get(frame_id).ok_or(Error::UnknownFrame)
}

/// World placement `oMf` of frame `frame_id` (index from `model.frame_index`), from the joint
/// placements of a previous [`forward_kinematics`](super::forward_kinematics).
pub fn frame_placement<const NV: usize>(
    model: &Model<NV>,
    data: &Data<NV>,
    frame_id: usize,
) -> Result<Se3, Error> {
    let f = frame_of(model, frame_id)?;
    Ok(&data.omi[f.joint] * &Se3::from_placement(&f.placement))
}

/// Expresses a world-frame spatial motion `m` of the frame's body at the frame.
#[inline(always)]
fn express(m: &Motion, omf: &Se3, rf: ReferenceFrame) -> Motion {
    match rf {
        ReferenceFrame::World => *m,
        ReferenceFrame::LocalWorldAligned => {
            Motion::new(m.linear + m.angular.cross(&omf.translation), m.angular)
        }
        ReferenceFrame::Local => Motion::new(
            omf.rotation
                .tr_mul(&(m.linear + m.angular.cross(&omf.translation))),
            omf.rotation.tr_mul(&m.angular),
        ),
    }
}

/// Spatial velocity of frame `frame_id` in the sense `rf`, from the velocities of a previous
/// [`forward_kinematics_acc`](super::forward_kinematics_acc) (or `rnea`, `aba`):
/// LOCAL_WORLD_ALIGNED is (velocity of the frame origin, angular velocity) in world axes.
pub fn frame_velocity<const NV: usize>(
    model: &Model<NV>,
    data: &Data<NV>,
    frame_id: usize,
    rf: ReferenceFrame,
) -> Result<Motion, Error> {
    let f = frame_of(model, frame_id)?;
    let omf = &data.omi[f.joint] * &Se3::from_placement(&f.placement);
    Ok(express(&data.ov[f.joint], &omf, rf))
}

/// Classical acceleration of frame `frame_id` in the sense `rf` (Pinocchio
/// `getFrameClassicalAcceleration`): the spatial acceleration plus `ω × v` on the linear part,
/// i.e. the second time derivative of the frame origin for LOCAL_WORLD_ALIGNED. Needs a
/// previous [`forward_kinematics_acc`](super::forward_kinematics_acc).
pub fn frame_classical_acceleration<const NV: usize>(
    model: &Model<NV>,
    data: &Data<NV>,
    frame_id: usize,
    rf: ReferenceFrame,
) -> Result<Motion, Error> {
    let f = frame_of(model, frame_id)?;
    let omf = &data.omi[f.joint] * &Se3::from_placement(&f.placement);
    let v = express(&data.ov[f.joint], &omf, rf);
    let mut a = express(&data.oa[f.joint], &omf, rf);
    a.linear += v.angular.cross(&v.linear);
    Ok(a)
}
