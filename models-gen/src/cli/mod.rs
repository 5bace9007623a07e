//! The subcommands of `models-gen`, one module each.

pub mod train;
pub mod verify_dynamics;
pub mod verify_gmm;
