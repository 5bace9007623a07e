//! # gmlmpc-models-gen
//!
//! The offline side of gmL-MPC: loading robots at run time, verifying dynamics against reference
//! fixtures, and training mixtures.

pub mod dynamics_fixture;
mod load;

pub use dynamics_fixture::{Report, VerifyError, verify_dynamics, verify_model};
pub use load::{LoadError, load_urdf, load_urdf_with_frames, model_from_robot};
pub mod em;
pub mod em_fixture;
pub mod gmm_fixture;
