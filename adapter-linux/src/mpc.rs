//! The MPC of `core::controller` as the loop's [`CycleController`], over a horizon of any
//! length up to the capacity `H` ([`HORIZON_CAPACITY`] by default), with any [`Estimator`],
//! following the user's reference (timed joint waypoints, [`crate::reference`]) or holding the
//! posture of the first measurement:
//!
//! - standard MPC ([`Mpc::standard`], `kind = "mpc"`, [`MpcConfig`]): no environment model,
//!   over `controller.horizon` nodes ([`HORIZON`] by default);
//! - gmL-MPC ([`Mpc::gml`], `kind = "gml"`): the robot's baked bank
//!   (`gmm::baked::mobile_panda` for the Panda) selects the task and estimates its environment,
//!   run at its profile's rate, horizon, node step and e_x columns. Its
//!   [`report`](CycleController::report) names the selected task, the estimate and the
//!   reference's tracking metric at the last tick ([`EstimateReport`]).

use gmlmpc_core::adapt::{Estimator, GmlMpc, Standard};
use gmlmpc_core::controller::{
    Config, Controller, Fault, Measurement, NodeReference, safe_command,
};
use gmlmpc_core::gmm::baked::{A_DIM, Bank, EX_DIM, TaskModels};
use gmlmpc_core::multibody::{Data, Model};
use gmlmpc_core::reference::{JointPathReference, JointWaypoints, TrackingMetric};
use nalgebra::SVector;

use crate::config::{ConfigError, MpcConfig, NV};
pub use crate::config::{EX, GML_WINDOW, HORIZON, HORIZON_CAPACITY};
use crate::controller::{CycleController, EstimateReport, JointState};
use crate::reference::Waypoints;

const NX: usize = 2 * NV;

/// The reference of a file's waypoints.
type PathReference = JointPathReference<'static, Waypoints, NV>;

/// What the MPC tracks.
enum Target {
    /// The posture of the first finite measurement.
    Hold(Option<Box<NodeReference<NV>>>),
    /// The user's reference, its tracking metric and the metric at the last tick.
    Path {
        reference: Box<PathReference>,
        metric: TrackingMetric,
        last_error: Option<(f64, f64)>,
    },
}

/// The gmL-MPC estimator on a baked bank over the full e_x layout.
pub type Gml = GmlMpc<'static, TaskModels, EX_DIM, A_DIM, GML_WINDOW>;

/// The MPC with estimator `E` observing `X` e_x columns over up to `H` nodes.
pub struct Mpc<E: Estimator<X>, const X: usize = EX, const H: usize = HORIZON_CAPACITY> {
    controller: Box<Controller<'static, E, NV, NX, X, H>>,
    model: &'static Model<NV>,
    ee: usize,
    data: Box<Data<NV>>,
    target: Target,
    bank: &'static [TaskModels],
}

impl Mpc<Standard> {
    /// Standard MPC (no environment estimate) of `model`'s `ee` frame, following `path` or,
    /// without one, holding the first measured posture.
    pub fn standard(
        model: &'static Model<NV>,
        config: &MpcConfig,
        period: f64,
        path: Option<Waypoints>,
    ) -> Result<Self, ConfigError> {
        let mut mpc = Self::with_core(model, config.core(model, period)?, Standard)?;
        if let Some(path) = path {
            mpc.follow(path, config.metric()?)?;
        }
        Ok(mpc)
    }
}

impl Mpc<Gml, EX_DIM> {
    /// gmL-MPC of `model` on `bank` at `rate_hz` (the bank's), following `path`.
    pub fn gml(
        model: &'static Model<NV>,
        bank: &Bank,
        config: &MpcConfig,
        rate_hz: f64,
        path: Waypoints,
    ) -> Result<Self, ConfigError> {
        let core = config.gml_core(model, rate_hz, bank)?;
        let estimator = Gml::new(bank.tasks, bank.profile.gml)
            .map_err(|e| ConfigError::Invalid(format!("controller (gml): {e}")))?;
        let mut mpc = Self::with_core(model, core, estimator)?;
        mpc.follow(path, config.metric()?)?;
        mpc.bank = bank.tasks;
        Ok(mpc)
    }
}

impl<E: Estimator<X>, const X: usize, const H: usize> Mpc<E, X, H> {
    /// The horizon the controller runs (running nodes).
    pub fn horizon(&self) -> usize {
        self.controller.config().horizon
    }

    fn with_core(
        model: &'static Model<NV>,
        core: Config<NV, X>,
        estimator: E,
    ) -> Result<Self, ConfigError> {
        let ee = model
            .frame_index("ee")
            .ok_or_else(|| ConfigError::Invalid("the robot model has no `ee` frame".into()))?;
        let controller = Box::new(
            Controller::new(model, ee, core, estimator)
                .map_err(|e| ConfigError::Invalid(format!("controller: {e}")))?,
        );
        Ok(Mpc {
            controller,
            model,
            ee,
            data: Box::new(Data::new()),
            target: Target::Hold(None),
            bank: &[],
        })
    }

    /// Follows `path` from now on, reporting `metric`.
    fn follow(&mut self, path: Waypoints, metric: TrackingMetric) -> Result<(), ConfigError> {
        let invalid = |m: String| ConfigError::Invalid(format!("controller.reference: {m}"));
        let path = JointWaypoints::new(path).map_err(|e| invalid(e.to_string()))?;
        let reference = JointPathReference::new(self.model, self.ee, path)
            .map_err(|e| invalid(e.to_string()))?;
        self.target = Target::Path {
            reference: Box::new(reference),
            metric,
            last_error: None,
        };
        Ok(())
    }
}

impl<E: Estimator<X>, const X: usize, const H: usize> CycleController<NV> for Mpc<E, X, H> {
    type Error = Fault;

    fn command(&mut self, s: &JointState<NV>, tau: &mut [f64; NV]) -> Result<(), Fault> {
        let q = SVector::from(s.q);
        let measurement = Measurement {
            q,
            v: SVector::from(s.v),
            t: s.t,
        };
        let command = match &mut self.target {
            Target::Hold(reference) => {
                if reference.is_none() && q.iter().all(|x| x.is_finite()) {
                    *reference = NodeReference::hold(self.model, &mut self.data, self.ee, &q)
                        .ok()
                        .map(Box::new);
                }
                let Some(reference) = reference.as_deref() else {
                    self.safe_command(&s.q, tau);
                    return Err(Fault::NonFiniteReference);
                };
                self.controller.step(&measurement, reference)
            }
            Target::Path {
                reference,
                metric,
                last_error,
            } => {
                let desired = reference.path().sample(s.t);
                let e = metric.error(&desired, &q, &measurement.v);
                if e.is_finite() {
                    *last_error = Some((s.t, e));
                }
                self.controller.step(&measurement, reference.as_ref())
            }
        };
        *tau = command.tau.into();
        match command.status.fault {
            None => Ok(()),
            Some(f) => Err(f),
        }
    }

    fn report(&self) -> Option<EstimateReport> {
        let Target::Path {
            metric, last_error, ..
        } = &self.target
        else {
            return None;
        };
        let estimate = self.controller.estimator()?.estimate();
        let p = &estimate.params;
        Some(EstimateReport {
            metric: metric.name(),
            selected: estimate
                .status
                .model
                .map(|j| self.bank.get(j).map_or("?", |m| m.task)),
            mass: p.mass,
            static_force: p.static_force,
            final_error: *last_error,
        })
    }

    fn safe_command(&mut self, q: &[f64; NV], tau: &mut [f64; NV]) {
        let q = SVector::from(*q);
        let limits = &self.controller.config().torque_limits;
        *tau = safe_command(self.model, &mut self.data, Some(&q), limits).into();
    }
}
