//! Partial derivatives of a frame's spatial velocity (Pinocchio `getFrameVelocityDerivatives`).

use nalgebra::SMatrix;

use crate::multibody::{Data, Model};
use crate::spatial::{Motion, Se3};

use super::frames::{express, frame_of};
use super::{Error, ReferenceFrame};

/// `(∂v_f/∂q, ∂v_f/∂v)` of the spatial velocity `v_f` of frame `frame_id` in the sense `rf`
/// (the [`frame_velocity`](super::frame_velocity)), from the placements, world motion
/// subspaces and velocities of a previous
/// [`forward_kinematics_acc`](super::forward_kinematics_acc) (or `rnea`, `aba`) at `(q, v)`.
///
/// `∂v_f/∂v` is the [`frame_jacobian`](super::frame_jacobian). For `∂v_f/∂q`, with `S_i` the
/// world motion subspace of a supporting joint `i`, `v_λ(i)` its parent's world velocity and
/// `v_j` the world velocity of the frame's joint (Carpentier & Mansard, RSS 2018, §III):
/// - `World`: `v_λ(i) × S_i − v_j × S_i`, since `∂S_k/∂q_i = S_i × S_k` for `i` before `k`;
/// - `Local`: `ᶠX_o (v_λ(i) × S_i)` (the change of `ᶠX_o` cancels the `v_j × S_i` term);
/// - `LocalWorldAligned`: the LOCAL column rotated to world axes plus `ω_i × v_f` on both
///   parts, `ω_i` the joint's world axis (the derivative of the rotation).
///
/// Columns of joints that do not support the frame are zero.
pub fn frame_velocity_derivatives<const NV: usize>(
    model: &Model<NV>,
    data: &Data<NV>,
    frame_id: usize,
    rf: ReferenceFrame,
) -> Result<(SMatrix<f64, 6, NV>, SMatrix<f64, 6, NV>), Error> {
    let f = frame_of(model, frame_id)?;
    let omf = data.omi[f.joint] * Se3::from_placement(&f.placement);
    let ov = data.ov[f.joint];
    let vf = express(&ov, &omf, rf);
    let mut dq = SMatrix::<f64, 6, NV>::zeros();
    let mut dv = SMatrix::<f64, 6, NV>::zeros();
    let mut next = Some(f.joint);
    while let Some(k) = next {
        let joint = &model.joints[k];
        let s = data.os[k];
        let vp = joint.parent.map_or(Motion::ZERO, |p| data.ov[p]);
        // Pinocchio's `dVdq` column: the change of the joint's own velocity term.
        let ds = vp.cross(&s);
        let col_q = match rf {
            ReferenceFrame::World => ds - ov.cross(&s),
            ReferenceFrame::Local => express(&ds, &omf, rf),
            ReferenceFrame::LocalWorldAligned => {
                let d = express(&ds, &omf, rf);
                let w = s.angular;
                Motion::new(
                    d.linear + w.cross(&vf.linear),
                    d.angular + w.cross(&vf.angular),
                )
            }
        };
        dq.set_column(k, &col_q.to_vector());
        dv.set_column(k, &express(&s, &omf, rf).to_vector());
        next = joint.parent;
    }
    Ok((dq, dv))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::algorithms::test_model::{N, TIP, TREE, state};
    use crate::algorithms::{forward_kinematics_acc, frame_jacobian, frame_velocity};
    use nalgebra::SVector;
    use proptest::prelude::*;
    use std::boxed::Box;

    const FRAMES: [ReferenceFrame; 3] = [
        ReferenceFrame::World,
        ReferenceFrame::Local,
        ReferenceFrame::LocalWorldAligned,
    ];

    fn velocity(
        data: &mut Data<N>,
        q: &SVector<f64, N>,
        v: &SVector<f64, N>,
        rf: ReferenceFrame,
    ) -> SVector<f64, 6> {
        forward_kinematics_acc(&TREE, data, q, v, &SVector::zeros());
        frame_velocity(&TREE, data, TIP, rf).unwrap().to_vector()
    }

    proptest! {
        /// `∂v_f/∂q` by central differences of the frame velocity at fixed `v`, `∂v_f/∂v` is
        /// the frame Jacobian, in every sense.
        #[test]
        fn derivatives_match_finite_differences(q in state(2.0), v in state(2.0)) {
            let mut data = Box::new(Data::<N>::new());
            let h = 1e-6;
            for rf in FRAMES {
                forward_kinematics_acc(&TREE, &mut data, &q, &v, &SVector::zeros());
                let (dq, dv) = frame_velocity_derivatives(&TREE, &data, TIP, rf).unwrap();
                let mut fd = SMatrix::<f64, 6, N>::zeros();
                for k in 0..N {
                    let mut e = SVector::<f64, N>::zeros();
                    e[k] = h;
                    let plus = velocity(&mut data, &(q + e), &v, rf);
                    let minus = velocity(&mut data, &(q - e), &v, rf);
                    fd.set_column(k, &((plus - minus) / (2.0 * h)));
                }
                prop_assert!((dq - fd).amax() < 1e-7, "{rf:?}: {dq} {fd}");
                let j = *frame_jacobian(&TREE, &mut data, &q, TIP, rf).unwrap();
                prop_assert!((dv - j).amax() < 1e-12);
                // Joint 2 is on another branch than the tip.
                prop_assert!(dq.column(2).amax() == 0.0 && dv.column(2).amax() == 0.0);
            }
        }
    }

    #[test]
    fn unknown_frame_is_an_error() {
        let data = Data::<N>::new();
        let r = frame_velocity_derivatives(&TREE, &data, 99, ReferenceFrame::Local);
        assert_eq!(r.err(), Some(Error::UnknownFrame));
    }
}
