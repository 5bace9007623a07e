//! # gmlmpc-models-gen
//!
//! The offline side of gmL-MPC: loading robots at run time, verifying dynamics against reference
//! fixtures, and training mixtures.

pub mod em;
pub mod gmm_fixture;
