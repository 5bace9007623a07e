//! # gmlmpc-core
//!
//! The allocation-free heart of gmL-MPC (Rakovitis & Mronga, "Gaussian Mixture Likelihood-based
//! Adaptive MPC for Interactive Mobile Manipulators"): rigid-body dynamics and their analytical
//! derivatives, the optimal-control problem and its FDDP/BoxFDDP solver, and the Gaussian-mixture
//! evaluator that selects the task and predicts the environment, the estimators built on it, the
//! controller tick that puts them together ([`controller`]). The CiA 402 / CANopen codec
//! through which it reaches the drives is the crate `gmlmpc-canopen`.
//!
//! `#![no_std]` without `alloc`; every size is a const generic; the hot path returns `Result`.
#![no_std]
#![forbid(unsafe_code)]

// Lets generated code name this crate as `gmlmpc_core` from inside it too.
extern crate self as gmlmpc_core;

#[cfg(test)]
extern crate std;

pub mod adapt;
pub mod algorithms;
pub mod contact;
pub mod controller;
pub mod gmm;
pub mod multibody;
pub mod ocp;
pub mod reference;
pub mod robots;
pub mod solver;
pub mod spatial;
mod zero;
