//! The subcommands of `gmlmpc-sim`.

pub mod ocp;
