//! The subcommands of the `models-gen` command line.

pub mod verify_gmm;
