//! The `models-gen` subcommands, one module each.

pub mod train;
