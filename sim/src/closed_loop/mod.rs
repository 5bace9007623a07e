//! The closed loop of the paper's experiments: a [`Task`](crate::tasks::Task) on the
//! [`plant`](crate::plant) under one of the controllers of [`ControllerKind`], the plant at
//! ≥ 1 kHz and the controller at 150 Hz (both [`RunConfig`]) with zero-order hold and torque
//! limits, recorded tick by tick into a [`RunRecord`].
//!
//! ```no_run
//! use gmlmpc_sim::closed_loop::{ControllerKind, RunConfig, run};
//! use gmlmpc_sim::plant::Environment;
//! use gmlmpc_sim::tasks::{Task, TaskKind, Timing};
//!
//! let task = Task::new(TaskKind::Carry, Environment::Payload { mass: 12.0 }, Timing::DEFAULT)?;
//! let config = RunConfig::for_task(TaskKind::Carry);
//! let record = run(&task, ControllerKind::Oracle, &config, None)?;
//! println!("rmse {:.4} rad, last third {:.4} rad", record.summary.rmse,
//!          record.summary.rmse_last_third);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

mod config;
mod controller_kind;
mod csv;
mod error;
mod link;
mod mixtures;
mod profile;
mod record;
mod runner;
#[cfg(test)]
mod tests;

pub use config::{HORIZON_CAPACITY, RunConfig};
pub use controller_kind::{ACMPC_GAINS, ControllerKind};
pub use error::RunError;
pub use link::{Drives, Encoders, Latency, LinkConfig};
pub use mixtures::{GML_WINDOW, MixtureBank, STATIC_OFFSET};
pub use profile::PlantProfile;
pub use record::{EnvironmentParams, Estimates, RunRecord, Sample, SolverSample, Summary};
pub use runner::{run, run_known, run_with_mixtures};
