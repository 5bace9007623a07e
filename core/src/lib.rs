//! # gmlmpc-core
//!
//! The allocation-free heart of gmL-MPC (Rakovitis & Mronga, "Gaussian Mixture Likelihood-based
//! Adaptive MPC for Interactive Mobile Manipulators"): rigid-body dynamics and their analytical
//! derivatives, the optimal-control problem and its FDDP/BoxFDDP solver, and the Gaussian-mixture
//! evaluator that selects the task and predicts the environment.
//!
//! `#![no_std]` without `alloc`; every size is a const generic; the hot path returns `Result`.
#![no_std]
#![forbid(unsafe_code)]

#[cfg(test)]
extern crate std;

pub mod algorithms;
pub mod contact;
pub mod multibody;
pub mod ocp;
pub mod robots;
pub mod solver;
pub mod spatial;
