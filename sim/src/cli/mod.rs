//! The subcommands of `gmlmpc-sim`.

pub mod collect;
pub mod experiment;
pub mod ocp;
mod progress;
pub mod run;
