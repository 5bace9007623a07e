//! The subcommands of `gmlmpc-sim`.

pub mod ocp;
pub mod run;
