//! # gmlmpc-codegen
//!
//! Reads robot descriptions (URDF) and trained mixture files (JSON) and writes Rust source with
//! `static` tables for `gmlmpc-core`. It does not depend on `gmlmpc-core`, so that core's build
//! script can use it.

pub mod gmm_bake;
pub mod gmm_factor;
pub mod gmm_file;
