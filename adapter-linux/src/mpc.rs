//! The MPC of `core::controller` as the loop's [`CycleController`], over a horizon of any
//! length up to the capacity `H` ([`HORIZON_CAPACITY`] by default), with any [`Estimator`]:
//!
//! - standard MPC ([`Mpc::standard`], `kind = "mpc"`, [`MpcConfig`]): no environment model,
//!   holding the posture of the first measurement, over `controller.horizon` nodes
//!   ([`HORIZON`] by default);
//! - gmL-MPC ([`Mpc::gml`], `kind = "gml"`, [`GmlConfig`]): the robot's baked bank
//!   (`gmm::baked::mobile_panda` for the Panda) selects the task and estimates its environment,
//!   and the MPC follows the reference of the same task in `gmlmpc_sim` (the one the models
//!   were trained on) at the settings they were trained with
//!   ([`RunConfig::for_robot`](gmlmpc_sim::closed_loop::RunConfig::for_robot), its horizon
//!   included), so that a run over CAN is
//!   comparable with `gmlmpc-sim run`.
//!   Its [`report`](CycleController::report) names the selected task, the estimate and the
//!   task's error metric at the last tick ([`EstimateReport`]).

use gmlmpc_core::adapt::{Estimator, GmlMpc, Standard};
use gmlmpc_core::controller::{
    Config, Controller, Fault, Measurement, NodeReference, safe_command,
};
use gmlmpc_core::gmm::baked::{A_DIM, EX_DIM, TaskModels};
use gmlmpc_core::multibody::{Data, Model};
use gmlmpc_sim::closed_loop::MixtureBank;
use gmlmpc_sim::plant::{Environment, PlantConfig, RobotState};
use gmlmpc_sim::tasks::Task;
use nalgebra::SVector;

use crate::config::{ConfigError, GmlConfig, MpcConfig, NV};
pub use crate::config::{EX, GML_WINDOW, HORIZON, HORIZON_CAPACITY};
use crate::controller::{CycleController, EstimateReport, JointState};

const NX: usize = 2 * NV;

/// What the MPC tracks.
enum Target {
    /// The posture of the first finite measurement.
    Hold(Option<Box<NodeReference<NV>>>),
    /// A task's reference, and its error metric at the last tick.
    Task {
        task: Box<Task>,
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
    /// Standard MPC (no environment estimate) of `model`'s `ee` frame.
    pub fn standard(
        model: &'static Model<NV>,
        config: &MpcConfig,
        period: f64,
    ) -> Result<Self, ConfigError> {
        Self::new(model, config, period, Standard)
    }
}

impl Mpc<Gml, EX_DIM> {
    /// gmL-MPC of `robot` (named as in the configuration) at `rate_hz` following `config`'s
    /// task.
    pub fn gml(robot: &str, rate_hz: f64, config: &GmlConfig) -> Result<Self, ConfigError> {
        let (robot, kind, run) = config.settings(robot, rate_hz)?;
        let invalid = |m: String| ConfigError::Invalid(format!("controller (gml): {m}"));
        let bank = MixtureBank::baked_full_layout_for(robot)
            .ok_or_else(|| invalid(format!("no {robot} mixtures baked")))?;
        let estimator = Gml::new(bank.tasks, bank.gml).map_err(|e| invalid(e.to_string()))?;
        let task = Task::on_robot(
            robot,
            kind,
            Environment::None,
            robot.timing(kind),
            PlantConfig::default(),
        )
        .map_err(|e| invalid(e.to_string()))?;
        let model = robot.model();
        let core = run.controller_config(model, bank.columns);
        let mut mpc = Self::with_core(model, core, estimator)?;
        mpc.target = Target::Task {
            task: Box::new(task),
            last_error: None,
        };
        mpc.bank = bank.tasks;
        Ok(mpc)
    }
}

impl<E: Estimator<EX>> Mpc<E> {
    /// The MPC with `estimator`, holding the first measured posture.
    pub fn new(
        model: &'static Model<NV>,
        config: &MpcConfig,
        period: f64,
        estimator: E,
    ) -> Result<Self, ConfigError> {
        Self::with_core(model, config.core(model, period)?, estimator)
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
            Target::Task { task, last_error } => {
                let state = RobotState {
                    q,
                    v: measurement.v,
                };
                if let Some(e) = task.joint_error(s.t, &state) {
                    *last_error = Some((s.t, e));
                }
                self.controller.step(&measurement, task.reference())
            }
        };
        *tau = command.tau.into();
        match command.status.fault {
            None => Ok(()),
            Some(f) => Err(f),
        }
    }

    fn report(&self) -> Option<EstimateReport> {
        let Target::Task { task, last_error } = &self.target else {
            return None;
        };
        let estimate = self.controller.estimator()?.estimate();
        let p = &estimate.params;
        Some(EstimateReport {
            task: task.kind().name(),
            metric: task.kind().metric(),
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
