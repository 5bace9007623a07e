//! The subcommands of `models-gen`, one module each.

pub mod recordings;
pub mod train;
pub mod train_bank;
pub mod verify_dynamics;
pub mod verify_gmm;
