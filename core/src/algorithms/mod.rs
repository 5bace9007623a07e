//! Rigid-body dynamics algorithms on a [`Model`](crate::multibody::Model) with its
//! [`Data`](crate::multibody::Data), one file per algorithm, with Pinocchio's definitions and
//! signatures (`rnea(&model, &mut data, &q, &v, &a) -> &tau`).
//!
//! Every algorithm assumes a model that passes [`Model::validate`](crate::multibody::Model::validate).
//! External forces (`fext`, one per joint) are spatial forces applied to the body of each joint,
//! **expressed in that joint's local frame** (at the joint origin, in joint axes), as in
//! Pinocchio; they are held fixed in those local frames when differentiating.

mod aba;
mod aba_derivatives;
mod crba;
mod frame_velocity_derivatives;
mod frames;
mod jacobian;
mod kinematics;
mod minv;
mod rnea;
mod rnea_derivatives;

#[cfg(test)]
pub(crate) mod test_model;

pub use aba::{aba, aba_fext, aba_state_fext};
pub use aba_derivatives::{aba_derivatives, aba_derivatives_fext, aba_derivatives_state_fext};
pub use crba::crba;
pub use frame_velocity_derivatives::frame_velocity_derivatives;
pub use frames::{frame_classical_acceleration, frame_placement, frame_velocity};
pub use jacobian::{frame_jacobian, frame_jacobian_from_placements};
pub use kinematics::{forward_kinematics, forward_kinematics_acc, joint_placement};
pub use minv::compute_minverse;
pub use rnea::{generalized_gravity, nonlinear_effects, rnea, rnea_fext};
pub use rnea_derivatives::{rnea_derivatives, rnea_derivatives_fext};

use core::fmt;

/// Errors of the algorithms on run-time input.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Error {
    /// The frame index is not one of the model's frames.
    UnknownFrame,
    /// The joint-space inertia matrix is not numerically positive definite (non-finite state).
    NotPositiveDefinite,
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Error::UnknownFrame => write!(f, "unknown frame index"),
            Error::NotPositiveDefinite => write!(f, "mass matrix is not positive definite"),
        }
    }
}

/// In which frame a frame Jacobian, velocity or acceleration is expressed (Pinocchio's
/// `ReferenceFrame`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ReferenceFrame {
    /// Spatial quantity at the world origin, in world axes.
    World,
    /// At the frame origin, in the frame's axes.
    Local,
    /// At the frame origin, in world axes.
    LocalWorldAligned,
}
