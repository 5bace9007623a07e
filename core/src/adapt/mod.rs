//! Estimating the contacted environment from task errors: one trait, [`Estimator`], and the four
//! estimators the paper compares (section III):
//!
//! - [`Standard`] — standardMPC, λ_c = 0;
//! - [`AdaptiveControl`] — acMPC, the SMD parameters adapted by a Slotine–Li gradient law on the
//!   end-effector sliding variable, one set of gains for every task;
//! - [`SingleGmm`] — lgmmMPC, one mixture over all tasks' data predicting the parameters by GMR;
//! - [`GmlMpc`] — gmL-MPC, the hierarchical estimator of section II-C/D: task selection by the
//!   windowed GMM_B log-likelihoods (eq. 6), likelihood-weighted damping and stiffness (eq. 7),
//!   and the GMR update of mass, inertia and static force from the selected task's GMM_A (eq. 8);
//!
//! and [`Fixed`], a known environment (the oracle of the closed-loop checks).
//!
//! The controller calls [`Estimator::update`] once per tick with the current [`Observation`] and
//! hands [`Estimate::environment`] to the MPC. Every estimate is finite and within the
//! configured [`Bounds`]: a prediction is projected onto them, and a non-finite or absurd one
//! (beyond their magnitudes) is rejected, counted in [`Status::rejected`], and the previous
//! estimate kept. Bad input (a NaN, a non-positive time
//! step) is an `Err` and leaves the estimator unchanged.
//!
//! ```
//! use gmlmpc_core::adapt::{
//!     AdaptiveControl, AdaptiveGains, Bounds, EeMotion, Estimator, Observation, Params,
//! };
//! use nalgebra::{Vector3, Vector6};
//!
//! let gains = AdaptiveGains {
//!     gamma: Params::from_values([1.0, 0.1, 0.1, 0.1, 1.0, 10.0, 50.0, 50.0, 50.0]),
//!     lambda: Vector6::repeat(5.0),
//! };
//! let mut acmpc = AdaptiveControl::new(gains, Bounds::DEFAULT, Vector3::zeros())?;
//! // Each tick: the task errors, the end-effector motion, the controller period.
//! let sagging = EeMotion {
//!     pose_error: Vector6::new(0.0, 0.0, 0.01, 0.0, 0.0, 0.0),
//!     ..EeMotion::ZERO
//! };
//! let observation = Observation { e_x: [0.0, 0.01], ee: sagging };
//! let estimate = acmpc.update(&observation, 1.0 / 150.0)?;
//! assert!(estimate.environment.static_force.z > 0.0); // lifts what pulls it down
//! assert_eq!(estimate.status.task, None);
//! # Ok::<(), gmlmpc_core::adapt::Error>(())
//! ```

mod adaptive_control;
mod fixed;
mod gml_mpc;
mod monitor;
mod params;
pub mod selection;
mod single_gmm;
mod standard;
#[cfg(test)]
mod test_mixtures;

pub use adaptive_control::{AdaptiveControl, AdaptiveGains};
pub use fixed::Fixed;
pub use gml_mpc::{GmlMpc, GmlMpcConfig, Prediction, Task, TaskModel, task_of};
pub use monitor::{Fallback, MonitorConfig, Monitored, RateLimits};
pub use params::{Bounds, ParamMap, Params, Update};
pub use selection::{Selection, Switch};
pub use single_gmm::SingleGmm;
pub use standard::Standard;

use core::fmt;
use nalgebra::Vector6;

use crate::contact::SmdEnvironment;
use crate::gmm::GmmError;

/// Most tasks a [`GmlMpc`] scores (the size of [`Status::weights`]): 24 holds every task model
/// of the paper's Table I (carry, five floors, 2 × 8 door hinges).
pub const MAX_TASKS: usize = 24;

/// Why an estimator refused an update or a configuration.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Error {
    /// An observation entry is NaN or infinite.
    NonFinite,
    /// The time step is not finite and positive.
    InvalidTimeStep,
    /// A configuration value is out of range (bounds, gains, τ, map, known environment).
    InvalidConfig,
    /// No task, or more than [`MAX_TASKS`].
    TaskCount,
    /// A mixture failed in a way other than overflowing far from its data.
    Gmm(GmmError),
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Error::NonFinite => write!(f, "non-finite task error"),
            Error::InvalidTimeStep => write!(f, "time step not finite and positive"),
            Error::InvalidConfig => write!(f, "estimator configuration out of range"),
            Error::TaskCount => write!(f, "need between 1 and {MAX_TASKS} task models"),
            Error::Gmm(e) => write!(f, "mixture: {e}"),
        }
    }
}

/// The end-effector motion the acMPC regressor needs, LOCAL_WORLD_ALIGNED, linear part first
/// (conventions of [`crate::contact`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EeMotion {
    /// Pose error `e = [p_d − p; log3(R_d Rᵀ)]`.
    pub pose_error: Vector6<f64>,
    /// Twist error `ė = ν_d − ν`.
    pub twist_error: Vector6<f64>,
    /// Twist `ν` (what `B_env` multiplies in eq. 3).
    pub twist: Vector6<f64>,
    /// Acceleration `ẍ_ee`, the PD surrogate of eq. (4)
    /// ([`PdGains::acceleration`](crate::contact::PdGains::acceleration)), the same the MPC's
    /// contact wrench uses.
    pub acceleration: Vector6<f64>,
}

impl EeMotion {
    /// At rest on the reference.
    pub const ZERO: EeMotion = EeMotion {
        pose_error: Vector6::new(0.0, 0.0, 0.0, 0.0, 0.0, 0.0),
        twist_error: Vector6::new(0.0, 0.0, 0.0, 0.0, 0.0, 0.0),
        twist: Vector6::new(0.0, 0.0, 0.0, 0.0, 0.0, 0.0),
        acceleration: Vector6::new(0.0, 0.0, 0.0, 0.0, 0.0, 0.0),
    };
}

/// What an estimator sees each tick.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Observation<const EX: usize> {
    /// The task errors e_x the mixtures are over (end-effector and base pose and twist errors,
    /// the varying dimensions only, in the models' column order).
    pub e_x: [f64; EX],
    /// The end-effector errors and motion (acMPC).
    pub ee: EeMotion,
}

impl<const EX: usize> Observation<EX> {
    /// [`Error::NonFinite`] unless every entry is finite.
    pub fn validate(&self) -> Result<(), Error> {
        let ee = &self.ee;
        let all = self.e_x.iter().chain(
            ee.pose_error
                .iter()
                .chain(ee.twist_error.iter())
                .chain(ee.twist.iter())
                .chain(ee.acceleration.iter()),
        );
        if all.clone().all(|v| v.is_finite()) {
            Ok(())
        } else {
            Err(Error::NonFinite)
        }
    }
}

/// What the estimator reports beside the environment.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Status {
    /// The selected task, named by the bank index of its first model ([`GmlMpc`] groups its
    /// models by task); `None` when no task is selected or the estimator does not select
    /// tasks.
    pub task: Option<usize>,
    /// The model of the selected task whose GMM_A drives eq. (8) this tick (bank index),
    /// `None` with no task selected.
    pub model: Option<usize>,
    /// The eq. (7) weight of every task (0 for a task scoring −∞ and past the bank's end); all
    /// 0 for estimators without a task bank.
    pub weights: [f64; MAX_TASKS],
    /// Predictions rejected as non-finite or beyond the bounds' magnitudes since construction or reset.
    pub rejected: u32,
    /// Why a [`Monitored`] estimator did not hand on its inner estimate this tick, if it did
    /// not.
    pub fallback: Option<Fallback>,
    /// The estimator's [`Estimator::evidence`] after this tick's update.
    pub evidence: Option<f64>,
}

impl Status {
    /// No task, no weights, nothing rejected.
    pub const NONE: Status = Status {
        task: None,
        model: None,
        weights: [0.0; MAX_TASKS],
        rejected: 0,
        fallback: None,
        evidence: None,
    };
}

/// One tick's estimate.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Estimate {
    /// The estimated parameters (all 0 for standard behaviour).
    pub params: Params,
    /// The environment to hand to the MPC's contact wrench (eq. 3).
    pub environment: SmdEnvironment,
    /// Selected task, weights, rejected predictions.
    pub status: Status,
}

/// "Estimate the environment from task errors": the interface every estimator implements.
pub trait Estimator<const EX: usize> {
    /// Takes this tick's observation and the time since the previous update (s) and returns
    /// the environment for the MPC. `Err` for a non-finite observation or time step, with the
    /// estimator unchanged.
    fn update(&mut self, observation: &Observation<EX>, dt: f64) -> Result<Estimate, Error>;

    /// The current estimate without updating.
    fn estimate(&self) -> Estimate;

    /// Back to the state after construction (no environment, nothing selected or rejected).
    fn reset(&mut self);

    /// How well the estimator's trained models explain the recent errors: the best eq. (6)
    /// score of its bank (nats of mean log-likelihood over its window), `None` for an
    /// estimator without a bank or before its window is full.
    fn evidence(&self) -> Option<f64> {
        None
    }
}

/// Checks the inputs every [`Estimator::update`] takes.
fn check_inputs<const EX: usize>(observation: &Observation<EX>, dt: f64) -> Result<(), Error> {
    if !(dt.is_finite() && dt > 0.0) {
        return Err(Error::InvalidTimeStep);
    }
    observation.validate()
}

/// The estimate of `params` (checked within `bounds` by the caller) applied at `static_offset`.
fn estimate_of(params: &Params, static_offset: &Vector3, status: Status) -> Estimate {
    Estimate {
        params: *params,
        // Parameters inside the bounds are valid by construction; NONE is the safe fallback.
        environment: params
            .environment(static_offset)
            .unwrap_or(SmdEnvironment::NONE),
        status,
    }
}

type Vector3 = nalgebra::Vector3<f64>;

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn observation(v: &[f64]) -> Observation<2> {
        let six = |o: usize| Vector6::from_fn(|i, _| v[(o + i) % v.len()]);
        Observation {
            e_x: [v[0], v[1 % v.len()]],
            ee: EeMotion {
                pose_error: six(0),
                twist_error: six(1),
                twist: six(2),
                acceleration: six(3),
            },
        }
    }

    fn in_bounds(e: &Estimate, bounds: &Bounds) -> bool {
        bounds.contains(&e.params)
            && e.environment.validate().is_ok()
            && e.status.weights.iter().all(|w| w.is_finite() && *w >= 0.0)
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]

        /// Whatever finite errors arrive, every estimator stays finite and within its bounds.
        #[test]
        fn estimates_are_finite_and_bounded(
            seq in proptest::collection::vec(
                proptest::collection::vec(
                    prop_oneof![-10.0..10.0f64, -1.0e6..1.0e6f64, -1.0e150..1.0e150f64], 8),
                1..40),
            dt in 1.0e-4..0.1f64,
        ) {
            let bank = test_mixtures::Bank::new();
            let tasks = bank.tasks();
            let bounds = Bounds::DEFAULT;
            let mut gml = GmlMpc::<_, 2, 7, 3>::new(&tasks, test_mixtures::config()).unwrap();
            let mut single =
                SingleGmm::new(&bank.a[0], ParamMap::A, bounds, Update::Filter { tau: 0.05 }, Vector3::zeros())
                    .unwrap();
            let gains = AdaptiveGains {
                gamma: Params::from_values([5.0, 0.1, 0.1, 0.1, 2.0, 20.0, 50.0, 50.0, 50.0]),
                lambda: Vector6::repeat(5.0),
            };
            let mut ac = AdaptiveControl::new(gains, bounds, Vector3::zeros()).unwrap();
            let mut standard = Standard;
            for v in &seq {
                let o = observation(v);
                for e in [
                    gml.update(&o, dt).unwrap(),
                    single.update(&o, dt).unwrap(),
                    ac.update(&o, dt).unwrap(),
                    Estimator::<2>::update(&mut standard, &o, dt).unwrap(),
                ] {
                    prop_assert!(in_bounds(&e, &bounds), "{e:?}");
                }
            }
        }
    }

    #[test]
    fn nan_and_bad_time_steps_are_errors() {
        let mut o = observation(&[0.1, 0.2]);
        assert_eq!(
            Estimator::<2>::update(&mut Standard, &o, 0.0).err(),
            Some(Error::InvalidTimeStep)
        );
        o.ee.twist[4] = f64::NAN;
        assert_eq!(
            Estimator::<2>::update(&mut Standard, &o, 0.01).err(),
            Some(Error::NonFinite)
        );
    }
}
