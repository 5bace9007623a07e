//! # gmlmpc-sim
//!
//! The simulated world of gmL-MPC: [`plant`], the mobile manipulator integrated at 1 kHz or
//! faster with the true environment behind its end effector (payload, cube on a frictional
//! floor, door on a hinge), which the controller does not know. The tasks and the paper's
//! experiments build on it (issues 5 and 6): [`tasks`] (carry, push, door: initial states,
//! references, metrics, true SMD parameters) and [`closed_loop`] (the controller against the
//! plant, recorded tick by tick). [`ocp`] builds the reaching optimal-control
//! problem from a file for a robot loaded at run time and solves it (the `ocp` command).
//! [`experiment`] holds the paper's environment tables and experiments, [`report`] writes their
//! results: CSV time series, PNG plots, a markdown RMSE table and `summary.json`.

pub mod closed_loop;
pub mod experiment;
#[cfg(feature = "mujoco")]
pub mod mujoco;
pub mod ocp;
pub mod plant;
pub mod report;
pub mod tasks;
