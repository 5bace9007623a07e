//! The end-effector contact model of the paper's section II-A: the spring–mass–damper (SMD)
//! environment wrench of eq. (3), `λ_c = H_env ẍ_ee + B_env ẋ_ee + K_env e_x + λ_s`, with the
//! PD surrogate of eq. (4) for the end-effector acceleration, `ẍ_ee = ẍ_d + K_D ė + K_P e`, and
//! its entry into forward dynamics as an external force on the end-effector body, with exact
//! derivatives.
//!
//! # Conventions
//!
//! - Every end-effector quantity is **LOCAL_WORLD_ALIGNED**: at the frame origin, in world axes,
//!   linear part first (`[f; n]` for wrenches, `[v; ω]` for twists).
//! - Errors are **desired minus actual** ([`task_error`]): `e = [p_d − p; log3(R_d Rᵀ)]`,
//!   `ė = ν_d − ν`, so that eq. (4) with positive gains is a PD law.
//! - `λ_c` is the wrench **the robot applies on the environment** at the end effector. With
//!   positive mass, damping and stiffness every term of eq. (3) is then the effort the robot
//!   must supply: accelerating the mass, overcoming the damping, and the stiffness pulling the
//!   lagging end effector along its error. The environment applies `−λ_c` on the robot, so the
//!   dynamics read `M q̈ + C(q, v) v + g(q) = τ − J_eeᵀ λ_c` (the paper's eq. (2) with
//!   `λ_c` of the opposite sense), i.e. `rnea(q, 0, 0, fext) − g(q) = +J_eeᵀ λ_c`. A payload of
//!   mass `m` held at rest has `f_s = −m g` (pointing up).
//! - The external force handed to [`aba_fext`](crate::algorithms::aba_fext) is `−λ_c` carried
//!   to the end-effector joint's local frame ([`contact_fext`]).

mod fext;
mod smd;
pub mod task_error;
#[cfg(test)]
mod tests;

pub use fext::{ContactLinearisation, EeContact, contact_fext};
pub use smd::{PdGains, SmdEnvironment};
pub use task_error::{FrameErrors, FrameMotion, FrameReference, FrameState, TrackingErrors};

use core::fmt;

/// Errors of the contact model.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Error {
    /// A parameter is non-finite or out of range (negative mass, damping or stiffness,
    /// non-positive PD gain).
    InvalidParameter,
    /// A state, reference or result is not finite.
    NonFinite,
    /// The dynamics failed.
    Algorithm(crate::algorithms::Error),
}

impl From<crate::algorithms::Error> for Error {
    fn from(e: crate::algorithms::Error) -> Self {
        Error::Algorithm(e)
    }
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Error::InvalidParameter => write!(f, "contact parameter non-finite or out of range"),
            Error::NonFinite => write!(f, "non-finite contact state, reference or wrench"),
            Error::Algorithm(e) => write!(f, "dynamics: {e}"),
        }
    }
}

/// `Ok` if every entry is finite.
pub(crate) fn finite<const R: usize, const C: usize>(
    x: &nalgebra::SMatrix<f64, R, C>,
) -> Result<(), Error> {
    if x.as_slice().iter().all(|v| v.is_finite()) {
        Ok(())
    } else {
        Err(Error::NonFinite)
    }
}
