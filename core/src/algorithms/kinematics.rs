//! Forward kinematics: joint placements, and (second order) world velocities and accelerations.

use nalgebra::{Matrix3, SVector, Vector3};

use crate::multibody::{Data, Joint, JointKind, Model};
use crate::spatial::{InertiaAtOrigin, Motion, Se3, skew_square};

/// Rotation by angle `q` (given as `sin q`, `cos q`) about the unit `axis`.
#[inline(always)]
fn axis_rotation(a: &[f64; 3], s: f64, c: f64) -> Matrix3<f64> {
    let t = 1.0 - c;
    let (x, y, z) = (a[0], a[1], a[2]);
    Matrix3::new(
        t * x * x + c,
        t * x * y - s * z,
        t * x * z + s * y,
        t * x * y + s * z,
        t * y * y + c,
        t * y * z - s * x,
        t * x * z - s * y,
        t * y * z + s * x,
        t * z * z + c,
    )
}

/// `liMi`: the placement of joint frame `i` in its parent's frame at joint position `q`,
/// `placement · (R_axis(q), 0)` (revolute) or `placement · (I, axis q)` (prismatic).
#[inline(always)]
pub fn joint_placement(joint: &Joint, q: f64) -> Se3 {
    let p = Se3::from_placement(&joint.placement);
    match &joint.kind {
        JointKind::Revolute { axis } => {
            let (s, c) = libm::sincos(q);
            if axis[0] == 0.0 && axis[1] == 0.0 {
                // The common z axis (±1): R_p · R_z(±q) only mixes two columns.
                let s = s * axis[2];
                let r = &p.rotation;
                let c0 = r.column(0) * c + r.column(1) * s;
                let c1 = r.column(1) * c - r.column(0) * s;
                Se3::new(
                    Matrix3::from_columns(&[c0, c1, r.column(2).into_owned()]),
                    p.translation,
                )
            } else {
                Se3::new(p.rotation * axis_rotation(axis, s, c), p.translation)
            }
        }
        JointKind::Prismatic { axis } => {
            let d = Vector3::new(axis[0], axis[1], axis[2]) * q;
            Se3::new(p.rotation, p.translation + p.rotation * d)
        }
    }
}

/// The joint's motion subspace in the world frame given its world placement `oMi`:
/// `(t × R a, R a)` (revolute) or `(R a, 0)` (prismatic).
#[inline(always)]
pub(crate) fn world_subspace(joint: &Joint, omi: &Se3) -> Motion {
    match &joint.kind {
        JointKind::Revolute { axis } => {
            let w = omi.rotation * Vector3::new(axis[0], axis[1], axis[2]);
            Motion::new(omi.translation.cross(&w), w)
        }
        JointKind::Prismatic { axis } => Motion::new(
            omi.rotation * Vector3::new(axis[0], axis[1], axis[2]),
            Vector3::zeros(),
        ),
    }
}

/// The body inertia of a joint in the world frame, origin form.
#[inline(always)]
pub(crate) fn world_inertia(joint: &Joint, omi: &Se3) -> InertiaAtOrigin {
    let b = &joint.inertia;
    let r = &omi.rotation;
    let c = r * Vector3::new(b.com[0], b.com[1], b.com[2]) + omi.translation;
    let i = &b.inertia;
    let local = Matrix3::new(
        i[0][0], i[0][1], i[0][2], i[1][0], i[1][1], i[1][2], i[2][0], i[2][1], i[2][2],
    );
    let ri = r * local;
    let rot = ri * r.transpose();
    InertiaAtOrigin {
        mass: b.mass,
        first_moment: c * b.mass,
        rotational: rot - skew_square(&c) * b.mass,
    }
}

/// One kinematic step of joint `i`: `liMi`, `oMi` and the world motion subspace.
/// Returns the parent index.
#[inline(always)]
pub(crate) fn kinematic_step<const NV: usize>(
    model: &Model<NV>,
    data: &mut Data<NV>,
    i: usize,
    q: f64,
) -> Option<usize> {
    let joint = &model.joints[i];
    let limi = joint_placement(joint, q);
    let omi = match joint.parent {
        Some(p) => data.omi[p] * limi,
        None => limi,
    };
    data.limi[i] = limi;
    data.omi[i] = omi;
    data.os[i] = world_subspace(joint, &omi);
    joint.parent
}

/// Forward kinematics (Pinocchio `forwardKinematics(model, data, q)`): fills `limi`, `omi` and
/// the world motion subspaces `os`.
pub fn forward_kinematics<const NV: usize>(
    model: &Model<NV>,
    data: &mut Data<NV>,
    q: &SVector<f64, NV>,
) {
    for i in 0..NV {
        let joint = &model.joints[i];
        let limi = joint_placement(joint, q[i]);
        data.omi[i] = match joint.parent {
            Some(p) => data.omi[p] * limi,
            None => limi,
        };
        data.limi[i] = limi;
    }
}

/// Second-order forward kinematics (Pinocchio `forwardKinematics(model, data, q, v, a)`):
/// fills `limi`, `omi`, `os` and the world-frame body velocities `ov` and accelerations `oa`
/// (without gravity), for [`frame_velocity`](super::frame_velocity) and
/// [`frame_classical_acceleration`](super::frame_classical_acceleration).
pub fn forward_kinematics_acc<const NV: usize>(
    model: &Model<NV>,
    data: &mut Data<NV>,
    q: &SVector<f64, NV>,
    v: &SVector<f64, NV>,
    a: &SVector<f64, NV>,
) {
    for i in 0..NV {
        let parent = kinematic_step(model, data, i, q[i]);
        let (vp, ap) = match parent {
            Some(p) => (data.ov[p], data.oa[p]),
            None => (Motion::ZERO, Motion::ZERO),
        };
        let s = data.os[i];
        data.ov[i] = vp + s * v[i];
        data.oa[i] = ap + s * a[i] + vp.cross(&s) * v[i];
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::algorithms::test_model::TREE;
    use crate::spatial::exp3;

    #[test]
    fn joint_placement_is_placement_times_joint_motion() {
        let z_joints = [
            JointKind::Revolute {
                axis: [0.0, 0.0, 1.0],
            },
            JointKind::Revolute {
                axis: [0.0, 0.0, -1.0],
            },
        ];
        for (n, joint) in TREE.joints.iter().enumerate() {
            for kind in [joint.kind, z_joints[0], z_joints[1]] {
                let j = Joint { kind, ..*joint };
                for q in [-2.5, -0.3, 0.0, 0.7, 3.0] {
                    let p = Se3::from_placement(&j.placement);
                    let expected = match kind {
                        JointKind::Revolute { axis } => {
                            p * Se3::new(exp3(&(Vector3::from(axis) * q)), Vector3::zeros())
                        }
                        JointKind::Prismatic { axis } => {
                            p * Se3::new(Matrix3::identity(), Vector3::from(axis) * q)
                        }
                    };
                    let got = joint_placement(&j, q);
                    assert!(
                        (got.rotation - expected.rotation).amax() < 1e-14,
                        "joint {n}"
                    );
                    assert!((got.translation - expected.translation).amax() < 1e-14);
                }
            }
        }
    }

    #[test]
    fn world_placements_compose_along_the_tree() {
        let mut data = Data::new();
        let q = SVector::from([0.3, -1.1, 0.8, 0.25, 1.7]);
        forward_kinematics(&TREE, &mut data, &q);
        // Joint 4's chain is 0 → 1 → 3 → 4.
        let chain = [0, 1, 3, 4].map(|i| joint_placement(&TREE.joints[i], q[i]));
        let expected = chain[0] * chain[1] * chain[2] * chain[3];
        assert!((data.omi[4].rotation - expected.rotation).amax() < 1e-14);
        assert!((data.omi[4].translation - expected.translation).amax() < 1e-14);
    }
}
