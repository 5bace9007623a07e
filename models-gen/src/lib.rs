//! # gmlmpc-models-gen
//!
//! The offline side of gmL-MPC: verifying dynamics against reference fixtures and training
//! mixtures; run-time robot loading is re-exported from `gmlmpc-urdf-loader`.

pub mod dynamics_fixture;

pub use dynamics_fixture::{Report, VerifyError, verify_dynamics, verify_model};
pub use gmlmpc_urdf_loader::{LoadError, load_urdf, load_urdf_with_frames, model_from_robot};
pub mod em;
pub mod em_fixture;
pub mod gmm_fixture;
pub mod recordings;
pub mod train_bank;
