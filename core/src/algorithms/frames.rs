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
    Ok(data.omi[f.joint] * Se3::from_placement(&f.placement))
}

/// Expresses a world-frame spatial motion `m` of the frame's body at the frame.
#[inline(always)]
pub(super) fn express(m: &Motion, omf: &Se3, rf: ReferenceFrame) -> Motion {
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
    let omf = data.omi[f.joint] * Se3::from_placement(&f.placement);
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
    let omf = data.omi[f.joint] * Se3::from_placement(&f.placement);
    let v = express(&data.ov[f.joint], &omf, rf);
    let mut a = express(&data.oa[f.joint], &omf, rf);
    a.linear += v.angular.cross(&v.linear);
    Ok(a)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::algorithms::test_model::{N, TIP, TREE, state};
    use crate::algorithms::{forward_kinematics_acc, frame_jacobian};
    use nalgebra::SVector;
    use proptest::prelude::*;
    use std::boxed::Box;

    fn velocity(data: &mut Data<N>, q: &SVector<f64, N>, v: &SVector<f64, N>) -> Motion {
        let z = SVector::zeros();
        forward_kinematics_acc(&TREE, data, q, v, &z);
        frame_velocity(&TREE, data, TIP, ReferenceFrame::LocalWorldAligned).unwrap()
    }

    proptest! {
        #[test]
        fn velocity_is_jacobian_times_v(q in state(2.0), v in state(2.0), a in state(3.0)) {
            let mut data = Box::new(Data::<N>::new());
            for rf in [ReferenceFrame::World, ReferenceFrame::Local, ReferenceFrame::LocalWorldAligned] {
                let jv = frame_jacobian(&TREE, &mut data, &q, TIP, rf).unwrap() * v;
                forward_kinematics_acc(&TREE, &mut data, &q, &v, &a);
                let m = frame_velocity(&TREE, &data, TIP, rf).unwrap();
                prop_assert!((m.to_vector() - jv).amax() < 1e-12);
            }
        }

        /// The classical acceleration is the time derivative of the LWA velocity along
        /// `q(t) = q + v t + a t²/2`.
        #[test]
        fn classical_acceleration_differentiates_velocity(q in state(2.0), v in state(2.0), a in state(3.0)) {
            let mut data = Box::new(Data::<N>::new());
            forward_kinematics_acc(&TREE, &mut data, &q, &v, &a);
            let acc = frame_classical_acceleration(&TREE, &data, TIP, ReferenceFrame::LocalWorldAligned).unwrap();
            let local = frame_classical_acceleration(&TREE, &data, TIP, ReferenceFrame::Local).unwrap();
            let world = frame_classical_acceleration(&TREE, &data, TIP, ReferenceFrame::World).unwrap();
            let omf = frame_placement(&TREE, &data, TIP).unwrap();
            let ov = data.ov[TREE.frames[TIP].joint];
            let h = 1e-5;
            let at = |t: f64, data: &mut Data<N>| velocity(data, &(q + v * t + a * (t * t / 2.0)), &(v + a * t));
            let plus = at(h, &mut data);
            let minus = at(-h, &mut data);
            let fd = (plus - minus) * (0.5 / h);
            prop_assert!((acc.to_vector() - fd.to_vector()).amax() < 1e-6);
            let rt = omf.rotation.transpose();
            prop_assert!((local.linear - rt * acc.linear).amax() < 1e-10);
            prop_assert!((local.angular - rt * acc.angular).amax() < 1e-10);
            // WORLD: the body point at the world origin.
            let spatial = acc.linear - ov.angular.cross(&(ov.linear + ov.angular.cross(&omf.translation)));
            let expected = spatial - acc.angular.cross(&omf.translation) + ov.angular.cross(&ov.linear);
            prop_assert!((world.linear - expected).amax() < 1e-10);
        }
    }
}
