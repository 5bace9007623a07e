//! The controller tick (the design's step 1–5): measurement and reference in, torque out.
//!
//! [`Controller::step`] checks the [`Measurement`] (non-finite, or an absurd jump from the
//! previous one), forms the task errors `e_x` of section II-B ([`TaskErrors`], named by
//! [`E_X_NAMES`], of which [`ErrorColumns`] picks the `EX` the mixtures use), updates the
//! estimator ([`Estimator`](crate::adapt::Estimator): standard MPC, acMPC, lgmmMPC, gmL-MPC,
//! or a [`Fixed`](crate::adapt::Fixed) known environment), puts the estimated environment's
//! contact wrench (eq. 3 with the PD surrogate of eq. 4) and the [`Reference`] sampled at each
//! node into the optimal-control problem, warm-starts BoxFDDP, solves with a bounded number of
//! iterations and outputs `τ = u₀` within the torque limits. Any failure gives the
//! [`safe_command`] and a [`Fault`] in the [`Status`].
//!
//! ```
//! use gmlmpc_core::adapt::Standard;
//! use gmlmpc_core::contact::PdGains;
//! use gmlmpc_core::controller::{
//!     Config, Controller, ErrorColumns, JumpLimits, Measurement, NodeReference, Weights,
//! };
//! use gmlmpc_core::multibody::Data;
//! use gmlmpc_core::robots::MOBILE_IIWA14;
//! use nalgebra::{SVector, Vector6};
//!
//! let model = &MOBILE_IIWA14;
//! let ee = model.frame_index("ee").unwrap();
//! let config = Config {
//!     weights: Weights {
//!         state: 1.0,
//!         state_q: SVector::repeat(1.0),
//!         state_v: SVector::repeat(0.1),
//!         control: 1e-3,
//!         ee_placement: 100.0,
//!         ee_activation: Vector6::repeat(1.0),
//!         terminal_state: 10.0,
//!         terminal_ee_placement: 1000.0,
//!     },
//!     gains: PdGains::new(Vector6::repeat(100.0), Vector6::repeat(20.0)).unwrap(),
//!     torque_limits: Config::<10, 6>::effort_limits(model),
//!     horizon: 10,
//!     node_dt: 0.02,
//!     period: 1.0 / 150.0,
//!     max_iterations: 1,
//!     cold_iterations: 10,
//!     line_search_steps: Config::<10, 6>::LINE_SEARCH_STEPS,
//!     jump: JumpLimits { position: 0.2, velocity: 5.0 },
//!     columns: ErrorColumns::new([0, 1, 2, 15, 16, 17]).unwrap(),
//!     latency: 0.0,
//!     contact_share: SVector::repeat(1.0),
//! };
//! // A capacity of 10 nodes (about 0.5 MB: a Box on a host), running the configured 10.
//! let mut controller =
//!     Box::new(Controller::<_, 10, 20, 6, 10>::new(model, ee, config, Standard).unwrap());
//! let q = SVector::from_column_slice(&[0.0, 0.0, 0.0, 0.0, 0.6, 0.0, -1.4, 0.0, 1.1, 0.0]);
//! let hold = NodeReference::hold(model, &mut Box::new(Data::new()), ee, &q).unwrap();
//! let command = controller.step(&Measurement { q, v: SVector::zeros(), t: 0.0 }, &hold);
//! assert_eq!(command.status.fault, None);
//! assert!(config.torque_limits.contains(&command.tau));
//! ```

mod config;
pub mod latency;
mod measurement;
mod reference;
mod safe;
mod status;
mod task_errors;
#[cfg(test)]
mod tests;
mod tick;

pub use config::{Config, ConfigError, Weights};
pub use measurement::{JumpLimits, Measurement};
pub use reference::{NodeReference, Reference};
pub use safe::safe_command;
pub use status::{Counters, Fault, Status, TickTimes};
pub use task_errors::{E_X_LEN, E_X_NAMES, ErrorColumns, InvalidColumns, TaskErrors};
pub use tick::{
    Command, Controller, RunningNode, TerminalNode, TerminalTrackingCosts, TrackingCosts,
    TrackingProblem,
};
