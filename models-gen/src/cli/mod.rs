//! The `models-gen` subcommands, one module each.

pub mod train;
pub mod verify_gmm;
