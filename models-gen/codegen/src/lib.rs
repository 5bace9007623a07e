//! # gmlmpc-codegen
//!
//! Reads robot descriptions (URDF) and trained mixture files (JSON) and writes Rust source with
//! `static` tables for `gmlmpc-core`. It does not depend on `gmlmpc-core`, so that core's build
//! script can use it.
//!
//! URDF → [`Robot`] (the tree of moving joints, fixed joints folded in as Pinocchio does) →
//! [`emit_model`] (a `pub static NAME: Model<NV>`); [`robot_tables`] does a whole folder.
//! Every malformed description is a [`UrdfError`] that prints as one line naming the file, the
//! element and the problem.

pub mod bank_toml;
mod emit;
mod error;
pub mod geometry;
pub mod gmm_bake;
pub mod gmm_factor;
pub mod gmm_file;
mod robot;
mod urdf;

pub use emit::{RobotTables, emit_model, robot_tables, static_name};
pub use error::UrdfError;
pub use robot::{GRAVITY, Robot, RobotFrame, RobotJoint};
pub use urdf::{JointType, Limits};
