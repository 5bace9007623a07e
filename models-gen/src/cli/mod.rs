//! The subcommands of `models-gen`, one module each.

pub mod verify_dynamics;
