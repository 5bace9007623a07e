//! The subcommands of `gmlmpc-sim`.

pub mod calibrate;
pub mod collect;
pub mod experiment;
pub mod ocp;
mod progress;
pub mod run;
