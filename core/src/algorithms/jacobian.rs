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
    frame_of(model, frame_id)?;
    forward_kinematics(model, data, q);
    frame_jacobian_from_placements(model, data, frame_id, rf)
}

/// [`frame_jacobian`] from the joint placements `omi` of a previous kinematic pass
/// ([`forward_kinematics`], `aba`, `aba_derivatives`, `rnea`, …) instead of a pass of its own;
/// fills the supporting `os` and `jacobian`.
pub fn frame_jacobian_from_placements<'d, const NV: usize>(
    model: &Model<NV>,
    data: &'d mut Data<NV>,
    frame_id: usize,
    rf: ReferenceFrame,
) -> Result<&'d nalgebra::SMatrix<f64, 6, NV>, Error> {
    let f = frame_of(model, frame_id)?;
    let omf = data.omi[f.joint] * Se3::from_placement(&f.placement);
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::algorithms::test_model::{N, TIP, TREE, state};
    use crate::algorithms::{forward_kinematics, frame_placement};
    use crate::spatial::log3;
    use nalgebra::SMatrix;
    use proptest::prelude::*;
    use std::boxed::Box;

    fn placement_at(data: &mut Data<N>, q: &SVector<f64, N>) -> Se3 {
        forward_kinematics(&TREE, data, q);
        frame_placement(&TREE, data, TIP).unwrap()
    }

    proptest! {
        /// LWA columns are the derivatives of the frame origin and the world rotation vector.
        #[test]
        fn jacobians_match_finite_differences(q in state(2.0)) {
            let mut data = Box::new(Data::<N>::new());
            let lwa = *frame_jacobian(&TREE, &mut data, &q, TIP, ReferenceFrame::LocalWorldAligned).unwrap();
            let local = *frame_jacobian(&TREE, &mut data, &q, TIP, ReferenceFrame::Local).unwrap();
            let world = *frame_jacobian(&TREE, &mut data, &q, TIP, ReferenceFrame::World).unwrap();
            let omf = placement_at(&mut data, &q);
            let h = 1e-6;
            let mut fd = SMatrix::<f64, 6, N>::zeros();
            for k in 0..N {
                let mut e = SVector::<f64, N>::zeros();
                e[k] = h;
                let plus = placement_at(&mut data, &(q + e));
                let minus = placement_at(&mut data, &(q - e));
                let dp = (plus.translation - minus.translation) / (2.0 * h);
                let dw = log3(&(plus.rotation * minus.rotation.transpose())) / (2.0 * h);
                fd.fixed_view_mut::<3, 1>(0, k).copy_from(&dp);
                fd.fixed_view_mut::<3, 1>(3, k).copy_from(&dw);
            }
            prop_assert!((lwa - fd).amax() < 1e-7);
            let rt = omf.rotation.transpose();
            for k in 0..N {
                let lin = lwa.fixed_view::<3, 1>(0, k).into_owned();
                let ang = lwa.fixed_view::<3, 1>(3, k).into_owned();
                prop_assert!((local.fixed_view::<3, 1>(0, k) - rt * lin).amax() < 1e-12);
                prop_assert!((local.fixed_view::<3, 1>(3, k) - rt * ang).amax() < 1e-12);
                let v_origin = lin + omf.translation.cross(&ang);
                prop_assert!((world.fixed_view::<3, 1>(0, k) - v_origin).amax() < 1e-12);
                prop_assert!((world.fixed_view::<3, 1>(3, k) - ang).amax() < 1e-12);
            }
            // Joint 2 is on another branch than the tip.
            prop_assert!(lwa.column(2).amax() == 0.0);
            // After any kinematic pass at q, the placements give the same Jacobian.
            crate::algorithms::aba(&TREE, &mut data, &q, &q, &q);
            let after = *frame_jacobian_from_placements(&TREE, &mut data, TIP, ReferenceFrame::LocalWorldAligned).unwrap();
            prop_assert!(after == lwa);
        }
    }

    #[test]
    fn unknown_frame_is_an_error() {
        let mut data = Data::<N>::new();
        let q = SVector::zeros();
        let r = frame_jacobian(&TREE, &mut data, &q, 99, ReferenceFrame::Local);
        assert_eq!(r.err(), Some(Error::UnknownFrame));
    }
}
