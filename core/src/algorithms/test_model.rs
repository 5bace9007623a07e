//! A small hand-built tree for the unit tests: five joints mixing prismatic and revolute
//! joints about non-trivial axes, rotated placements, full inertias, and a branch
//! (joints 2 and 3 share parent 1), with a frame on every joint and an offset tip frame.

use nalgebra::SVector;
use proptest::prelude::*;

use crate::multibody::{BodyInertia, Frame, Joint, JointKind, JointLimits, Model, Placement};
use crate::spatial::Force;

/// Number of joints of [`TREE`].
pub const N: usize = 5;

const LIMITS: JointLimits = JointLimits {
    lower: -2.0,
    upper: 2.0,
    velocity: 2.0,
    effort: 50.0,
};

const ROT_Z: [[f64; 3]; 3] = [[0.6, -0.8, 0.0], [0.8, 0.6, 0.0], [0.0, 0.0, 1.0]];
const ROT_X90: [[f64; 3]; 3] = [[1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]];
const ROT_Y: [[f64; 3]; 3] = [[0.6, 0.0, 0.8], [0.0, 1.0, 0.0], [-0.8, 0.0, 0.6]];

const fn joint(
    name: &'static str,
    kind: JointKind,
    parent: Option<usize>,
    rotation: [[f64; 3]; 3],
    translation: [f64; 3],
    mass: f64,
    com: [f64; 3],
    scale: f64,
) -> Joint {
    Joint {
        name,
        kind,
        parent,
        placement: Placement {
            rotation,
            translation,
        },
        inertia: BodyInertia {
            mass,
            com,
            inertia: [
                [0.05 * scale, 0.004 * scale, -0.002 * scale],
                [0.004 * scale, 0.04 * scale, 0.003 * scale],
                [-0.002 * scale, 0.003 * scale, 0.03 * scale],
            ],
        },
        limits: LIMITS,
    }
}

const fn frame_at(name: &'static str, joint: usize) -> Frame {
    Frame {
        name,
        joint,
        placement: Placement::IDENTITY,
    }
}

/// Frames: `j0`..`j4` at the joint origins (frame index = joint index), then `tip`.
const FRAMES: [Frame; N + 1] = [
    frame_at("j0", 0),
    frame_at("j1", 1),
    frame_at("j2", 2),
    frame_at("j3", 3),
    frame_at("j4", 4),
    Frame {
        name: "tip",
        joint: 4,
        placement: Placement {
            rotation: ROT_X90,
            translation: [0.05, 0.0, 0.1],
        },
    },
];

/// The test tree.
pub const TREE: Model<N> = Model {
    name: "test_tree",
    joints: [
        joint(
            "slide",
            JointKind::Prismatic {
                axis: [0.6, 0.8, 0.0],
            },
            None,
            ROT_Z,
            [0.1, -0.2, 0.3],
            3.0,
            [0.02, -0.01, 0.05],
            2.0,
        ),
        joint(
            "shoulder",
            JointKind::Revolute {
                axis: [0.48, 0.6, 0.64],
            },
            Some(0),
            ROT_X90,
            [0.0, 0.1, 0.25],
            2.0,
            [0.1, 0.02, -0.03],
            1.0,
        ),
        joint(
            "elbow",
            JointKind::Revolute {
                axis: [0.0, 0.0, 1.0],
            },
            Some(1),
            ROT_Y,
            [0.3, 0.0, 0.05],
            1.5,
            [0.15, 0.0, 0.01],
            0.7,
        ),
        joint(
            "telescope",
            JointKind::Prismatic {
                axis: [2.0 / 3.0, 1.0 / 3.0, 2.0 / 3.0],
            },
            Some(1),
            Placement::IDENTITY.rotation,
            [-0.1, 0.2, 0.0],
            1.0,
            [0.0, 0.05, 0.1],
            0.5,
        ),
        joint(
            "wrist",
            JointKind::Revolute {
                axis: [0.0, 0.6, -0.8],
            },
            Some(3),
            ROT_Y,
            [0.0, 0.0, 0.2],
            0.5,
            [0.01, 0.03, 0.04],
            0.2,
        ),
    ],
    frames: &FRAMES,
    gravity: [0.0, 0.0, -9.81],
};

/// Index of the `tip` frame.
pub const TIP: usize = N;

/// A state vector with entries in `[-bound, bound]`.
pub fn state(bound: f64) -> impl Strategy<Value = SVector<f64, N>> {
    proptest::array::uniform5(-bound..bound).prop_map(SVector::from)
}

/// External forces on every body, entries in `[-bound, bound]`.
pub fn forces(bound: f64) -> impl Strategy<Value = [Force; N]> {
    proptest::array::uniform5(proptest::array::uniform6(-bound..bound)).prop_map(|f| {
        f.map(|x| {
            Force::new(
                nalgebra::Vector3::new(x[0], x[1], x[2]),
                nalgebra::Vector3::new(x[3], x[4], x[5]),
            )
        })
    })
}

/// Max |a − b| / max(1, max |b|) over all entries.
pub fn rel_err<const R: usize, const C: usize>(
    a: &nalgebra::SMatrix<f64, R, C>,
    b: &nalgebra::SMatrix<f64, R, C>,
) -> f64 {
    (a - b).amax() / b.amax().max(1.0)
}

#[test]
fn tree_is_valid() {
    assert_eq!(TREE.validate(), Ok(()));
    assert_eq!(TREE.frame_index("tip"), Some(TIP));
}

/// Central differences, step `h`, of `f(q, v)` in q (`wrt_q`) or in v: one column per joint.
pub fn central_difference(
    q: &SVector<f64, N>,
    v: &SVector<f64, N>,
    wrt_q: bool,
    h: f64,
    mut f: impl FnMut(&SVector<f64, N>, &SVector<f64, N>) -> SVector<f64, N>,
) -> nalgebra::SMatrix<f64, N, N> {
    let mut d = nalgebra::SMatrix::<f64, N, N>::zeros();
    for k in 0..N {
        let mut e = SVector::<f64, N>::zeros();
        e[k] = h;
        let (plus, minus) = if wrt_q {
            (f(&(q + e), v), f(&(q - e), v))
        } else {
            (f(q, &(v + e)), f(q, &(v - e)))
        };
        d.set_column(k, &((plus - minus) / (2.0 * h)));
    }
    d
}
