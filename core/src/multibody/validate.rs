//! `Model::validate`: the structural and physical checks every loader runs before a model is
//! handed to the algorithms (which rely on them and do not re-check).

use core::fmt;

use super::{BodyInertia, JointKind, Model, Placement};

/// Tolerance on unit axes and orthonormal rotations.
const UNIT_TOLERANCE: f64 = 1e-6;

/// What is wrong with a model; each variant names the joint or frame index.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ModelError {
    /// A joint's parent index is not smaller than its own (parents must come first).
    ParentOrder {
        /// The joint.
        joint: usize,
    },
    /// A joint axis is not a unit vector.
    AxisNotUnit {
        /// The joint.
        joint: usize,
    },
    /// A body mass is not positive.
    NonPositiveMass {
        /// The joint moving the body.
        joint: usize,
    },
    /// A rotational inertia is not symmetric positive definite.
    InertiaNotPositiveDefinite {
        /// The joint moving the body.
        joint: usize,
    },
    /// A joint placement's rotation is not orthonormal with determinant +1.
    RotationNotOrthonormal {
        /// The joint.
        joint: usize,
    },
    /// Lower position limit above the upper one, or a negative velocity/effort limit.
    InvalidLimits {
        /// The joint.
        joint: usize,
    },
    /// A number of the joint (placement, axis, inertia, limits) is NaN or infinite.
    NonFinite {
        /// The joint.
        joint: usize,
    },
    /// A frame refers to a joint that does not exist or has a bad placement.
    InvalidFrame {
        /// The frame.
        frame: usize,
    },
    /// The gravity vector is not finite.
    NonFiniteGravity,
}

impl fmt::Display for ModelError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ModelError::ParentOrder { joint } => {
                write!(
                    f,
                    "joint {joint}: parent index must be smaller than the joint's"
                )
            }
            ModelError::AxisNotUnit { joint } => {
                write!(f, "joint {joint}: axis is not a unit vector")
            }
            ModelError::NonPositiveMass { joint } => {
                write!(f, "joint {joint}: body mass is not positive")
            }
            ModelError::InertiaNotPositiveDefinite { joint } => write!(
                f,
                "joint {joint}: rotational inertia is not symmetric positive definite"
            ),
            ModelError::RotationNotOrthonormal { joint } => {
                write!(
                    f,
                    "joint {joint}: placement rotation is not a proper rotation"
                )
            }
            ModelError::InvalidLimits { joint } => write!(
                f,
                "joint {joint}: lower limit above upper, or negative velocity/effort limit"
            ),
            ModelError::NonFinite { joint } => {
                write!(f, "joint {joint}: a number is NaN or infinite")
            }
            ModelError::InvalidFrame { frame } => {
                write!(f, "frame {frame}: unknown joint or bad placement")
            }
            ModelError::NonFiniteGravity => write!(f, "gravity is not finite"),
        }
    }
}

const fn all_finite<const N: usize>(x: &[f64; N]) -> bool {
    let mut i = 0;
    while i < N {
        if !x[i].is_finite() {
            return false;
        }
        i += 1;
    }
    true
}

const fn placement_finite(p: &Placement) -> bool {
    all_finite(&p.rotation[0])
        && all_finite(&p.rotation[1])
        && all_finite(&p.rotation[2])
        && all_finite(&p.translation)
}

/// `RᵀR = I` and `det R = 1` within [`UNIT_TOLERANCE`].
const fn is_rotation(r: &[[f64; 3]; 3]) -> bool {
    let mut i = 0;
    while i < 3 {
        let mut j = 0;
        while j < 3 {
            let dot = r[0][i] * r[0][j] + r[1][i] * r[1][j] + r[2][i] * r[2][j];
            let target = if i == j { 1.0 } else { 0.0 };
            if (dot - target).abs() > UNIT_TOLERANCE {
                return false;
            }
            j += 1;
        }
        i += 1;
    }
    let det = r[0][0] * (r[1][1] * r[2][2] - r[1][2] * r[2][1])
        - r[0][1] * (r[1][0] * r[2][2] - r[1][2] * r[2][0])
        + r[0][2] * (r[1][0] * r[2][1] - r[1][1] * r[2][0]);
    (det - 1.0).abs() <= UNIT_TOLERANCE
}

/// Symmetric (relative 1e-9) with positive leading principal minors.
const fn is_spd(i: &[[f64; 3]; 3]) -> bool {
    let scale = i[0][0].abs() + i[1][1].abs() + i[2][2].abs();
    let tol = 1e-9 * scale;
    if (i[0][1] - i[1][0]).abs() > tol
        || (i[0][2] - i[2][0]).abs() > tol
        || (i[1][2] - i[2][1]).abs() > tol
    {
        return false;
    }
    let m1 = i[0][0];
    let m2 = i[0][0] * i[1][1] - i[0][1] * i[1][0];
    let m3 = i[0][0] * (i[1][1] * i[2][2] - i[1][2] * i[2][1])
        - i[0][1] * (i[1][0] * i[2][2] - i[1][2] * i[2][0])
        + i[0][2] * (i[1][0] * i[2][1] - i[1][1] * i[2][0]);
    m1 > 0.0 && m2 > 0.0 && m3 > 0.0
}

const fn inertia_finite(b: &BodyInertia) -> bool {
    b.mass.is_finite()
        && all_finite(&b.com)
        && all_finite(&b.inertia[0])
        && all_finite(&b.inertia[1])
        && all_finite(&b.inertia[2])
}

impl<const NV: usize> Model<NV> {
    /// Checks the model: parents before children, unit axes, proper rotations, positive masses,
    /// symmetric positive definite inertias, consistent limits, finite numbers, frames on
    /// existing joints. The algorithms assume a model that passes (they index parents and
    /// frames without re-checking); generated tables are checked at build time, and run-time
    /// loaders call this before use.
    ///
    /// `const`, so a generated table can assert it at compile time.
    pub const fn validate(&self) -> Result<(), ModelError> {
        if !all_finite(&self.gravity) {
            return Err(ModelError::NonFiniteGravity);
        }
        let mut i = 0;
        while i < NV {
            let j = &self.joints[i];
            let axis = match &j.kind {
                JointKind::Revolute { axis } | JointKind::Prismatic { axis } => axis,
            };
            let l = &j.limits;
            if !(all_finite(axis)
                && placement_finite(&j.placement)
                && inertia_finite(&j.inertia)
                && !l.lower.is_nan()
                && !l.upper.is_nan()
                && !l.velocity.is_nan()
                && !l.effort.is_nan())
            {
                return Err(ModelError::NonFinite { joint: i });
            }
            if let Some(p) = j.parent
                && p >= i
            {
                return Err(ModelError::ParentOrder { joint: i });
            }
            let n2 = axis[0] * axis[0] + axis[1] * axis[1] + axis[2] * axis[2];
            if (n2 - 1.0).abs() > UNIT_TOLERANCE {
                return Err(ModelError::AxisNotUnit { joint: i });
            }
            if !is_rotation(&j.placement.rotation) {
                return Err(ModelError::RotationNotOrthonormal { joint: i });
            }
            if j.inertia.mass <= 0.0 {
                return Err(ModelError::NonPositiveMass { joint: i });
            }
            if !is_spd(&j.inertia.inertia) {
                return Err(ModelError::InertiaNotPositiveDefinite { joint: i });
            }
            if l.lower > l.upper || l.velocity < 0.0 || l.effort < 0.0 {
                return Err(ModelError::InvalidLimits { joint: i });
            }
            i += 1;
        }
        let mut k = 0;
        while k < self.frames.len() {
            let f = &self.frames[k];
            if f.joint >= NV
                || !placement_finite(&f.placement)
                || !is_rotation(&f.placement.rotation)
            {
                return Err(ModelError::InvalidFrame { frame: k });
            }
            k += 1;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::algorithms::test_model::TREE;
    use crate::multibody::Frame;
    use std::string::ToString;

    #[test]
    fn each_defect_is_reported() {
        let check = |edit: &dyn Fn(&mut Model<5>), expected: ModelError| {
            let mut m = TREE;
            edit(&mut m);
            assert_eq!(m.validate(), Err(expected));
            assert!(!expected.to_string().is_empty());
        };
        check(
            &|m| m.joints[2].parent = Some(2),
            ModelError::ParentOrder { joint: 2 },
        );
        check(
            &|m| {
                m.joints[1].kind = JointKind::Revolute {
                    axis: [0.0, 0.0, 2.0],
                }
            },
            ModelError::AxisNotUnit { joint: 1 },
        );
        check(
            &|m| m.joints[3].inertia.mass = 0.0,
            ModelError::NonPositiveMass { joint: 3 },
        );
        check(
            &|m| m.joints[4].inertia.inertia[2][2] = -0.1,
            ModelError::InertiaNotPositiveDefinite { joint: 4 },
        );
        check(
            &|m| m.joints[4].inertia.inertia[0][1] = 0.5,
            ModelError::InertiaNotPositiveDefinite { joint: 4 },
        );
        check(
            &|m| m.joints[0].placement.rotation[0][0] = -0.6,
            ModelError::RotationNotOrthonormal { joint: 0 },
        );
        check(
            &|m| m.joints[1].limits.lower = 3.0,
            ModelError::InvalidLimits { joint: 1 },
        );
        check(
            &|m| m.joints[1].limits.effort = -1.0,
            ModelError::InvalidLimits { joint: 1 },
        );
        check(
            &|m| m.joints[2].placement.translation[1] = f64::NAN,
            ModelError::NonFinite { joint: 2 },
        );
        check(
            &|m| m.gravity[2] = f64::INFINITY,
            ModelError::NonFiniteGravity,
        );
        static BAD_FRAME: [Frame; 1] = [Frame {
            name: "nowhere",
            joint: 5,
            placement: Placement::IDENTITY,
        }];
        check(
            &|m| m.frames = &BAD_FRAME,
            ModelError::InvalidFrame { frame: 0 },
        );
    }

    #[test]
    fn validate_is_const() {
        const RESULT: Result<(), ModelError> = TREE.validate();
        assert_eq!(RESULT, Ok(()));
    }
}
