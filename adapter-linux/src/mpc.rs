//! The MPC of `core::controller` as the loop's [`CycleController`], over a horizon of
//! `H` nodes, with any [`Estimator`]:
//!
//! - standard MPC ([`Mpc::standard`], `kind = "mpc"`, [`MpcConfig`]): no environment model,
//!   holding the posture of the first measurement, over [`HORIZON`] nodes;
//! - gmL-MPC ([`Mpc::gml`], `kind = "gml"`, [`GmlConfig`]): the robot's baked bank
//!   (`gmm::baked::mobile_panda` for the Panda) selects the task and estimates its environment,
//!   and the MPC follows the reference of the same task in `gmlmpc_sim` (the one the models
//!   were trained on) at the settings they were trained with
//!   ([`RunConfig::for_robot`], over [`GML_HORIZON`] nodes), so that a run over CAN is
//!   comparable with `gmlmpc-sim run`.
//!   Its [`report`](CycleController::report) names the selected task, the estimate and the
//!   task's error metric at the last tick ([`EstimateReport`]).

use gmlmpc_core::adapt::{Estimator, GmlMpc, Standard};
use gmlmpc_core::contact::PdGains;
use gmlmpc_core::controller::{
    Config, Controller, ErrorColumns, Fault, JumpLimits, Measurement, NodeReference, Weights,
    safe_command,
};
use gmlmpc_core::gmm::baked::{A_DIM, EX_DIM, TaskModels};
use gmlmpc_core::multibody::{Data, Model};
use gmlmpc_sim::closed_loop::{GML_WINDOW, MixtureBank, PANDA_HORIZON, RunConfig};
use gmlmpc_sim::plant::{Environment, PlantConfig, RobotState};
use gmlmpc_sim::tasks::{Robot, Task, TaskKind};
use nalgebra::{SVector, Vector6};
use serde::Deserialize;

use crate::config::{ConfigError, NV};
use crate::controller::{CycleController, EstimateReport, JointState};

/// Nodes of standard MPC's horizon (short: the vcan VM emulates its CPU).
pub const HORIZON: usize = 10;
/// Nodes of gmL-MPC's horizon: the mobile Panda's, which its models are trained with
/// ([`PANDA_HORIZON`]).
pub const GML_HORIZON: usize = PANDA_HORIZON;
/// Task-error columns the estimator observes.
pub const EX: usize = 6;
const NX: usize = 2 * NV;

/// `[controller]` with `kind = "mpc"`: the weights, gains and solver settings of
/// [`gmlmpc_core::controller::Config`], flattened.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MpcConfig {
    /// Running state regularisation weight.
    pub state: f64,
    /// Its activation on q (10 entries).
    pub state_q: Vec<f64>,
    /// Its activation on v (10 entries).
    pub state_v: Vec<f64>,
    /// Control regularisation weight (> 0).
    pub control: f64,
    /// End-effector placement weight.
    pub ee_placement: f64,
    /// Its activation (6 entries, linear first).
    pub ee_activation: Vec<f64>,
    /// Terminal state weight.
    pub terminal_state: f64,
    /// Terminal end-effector placement weight.
    pub terminal_ee_placement: f64,
    /// PD surrogate gains of eq. 4 (6 entries each).
    pub kp: Vec<f64>,
    /// See `kp`.
    pub kd: Vec<f64>,
    /// Time step of the nodes (s).
    pub node_dt: f64,
    /// Solver iterations per warm tick.
    pub max_iterations: usize,
    /// Solver iterations of a cold tick.
    pub cold_iterations: usize,
    /// Line-search steps of a warm tick (optional; default `Config::LINE_SEARCH_STEPS`, 10).
    #[serde(default = "line_search_steps")]
    pub line_search_steps: usize,
    /// Largest plausible position change between ticks (rad, m).
    pub jump_position: f64,
    /// Largest plausible velocity change between ticks.
    pub jump_velocity: f64,
    /// The task-error columns of the estimator (6 of `E_X_NAMES`' indices).
    pub columns: Vec<usize>,
}

fn line_search_steps() -> usize {
    Config::<NV, EX>::LINE_SEARCH_STEPS
}

fn array<const N: usize>(v: &[f64], key: &str) -> Result<[f64; N], ConfigError> {
    v.try_into()
        .map_err(|_| ConfigError::Invalid(format!("controller.{key} needs {N} entries")))
}

impl MpcConfig {
    /// The core configuration for `model` at `period` seconds.
    pub fn core(&self, model: &Model<NV>, period: f64) -> Result<Config<NV, EX>, ConfigError> {
        let v6 = |v: &[f64], k| array::<6>(v, k).map(Vector6::from);
        let gains = PdGains::new(v6(&self.kp, "kp")?, v6(&self.kd, "kd")?)
            .map_err(|e| ConfigError::Invalid(format!("controller.kp/kd: {e}")))?;
        let columns: [usize; EX] =
            self.columns.as_slice().try_into().map_err(|_| {
                ConfigError::Invalid(format!("controller.columns needs {EX} entries"))
            })?;
        let config = Config {
            weights: Weights {
                state: self.state,
                state_q: SVector::from(array::<NV>(&self.state_q, "state_q")?),
                state_v: SVector::from(array::<NV>(&self.state_v, "state_v")?),
                control: self.control,
                ee_placement: self.ee_placement,
                ee_activation: v6(&self.ee_activation, "ee_activation")?,
                terminal_state: self.terminal_state,
                terminal_ee_placement: self.terminal_ee_placement,
            },
            gains,
            torque_limits: Config::<NV, EX>::effort_limits(model),
            node_dt: self.node_dt,
            period,
            max_iterations: self.max_iterations,
            cold_iterations: self.cold_iterations,
            line_search_steps: self.line_search_steps,
            jump: JumpLimits {
                position: self.jump_position,
                velocity: self.jump_velocity,
            },
            columns: ErrorColumns::new(columns).map_err(|_| {
                ConfigError::Invalid("controller.columns: index out of range".into())
            })?,
            latency: 0.0,
        };
        config
            .validate()
            .map_err(|e| ConfigError::Invalid(format!("controller: {e}")))?;
        Ok(config)
    }
}

/// `[controller]` with `kind = "gml"`: gmL-MPC on the configured robot's baked bank,
/// following `task`'s reference at the settings its models were trained with
/// ([`RunConfig::for_robot`]; the configuration's `rate_hz` must be theirs).
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GmlConfig {
    /// The task whose reference the MPC follows: `carry` or `pull` (the push task,
    /// backwards on the Panda), as in `gmlmpc-sim run`.
    pub task: String,
}

impl GmlConfig {
    /// The robot, the task and the training settings, checked against `rate_hz`.
    pub fn settings(
        &self,
        robot: &str,
        rate_hz: f64,
    ) -> Result<(Robot, TaskKind, RunConfig), ConfigError> {
        let invalid = |m: String| ConfigError::Invalid(format!("controller (gml): {m}"));
        let robot: Robot = robot.parse().map_err(invalid)?;
        let kind = match self.task.as_str() {
            "carry" => TaskKind::Carry,
            "pull" | "push" => TaskKind::Push,
            other => {
                return Err(invalid(format!("task `{other}` (expected carry or pull)")));
            }
        };
        let run = RunConfig::for_robot(robot, kind);
        let trained = 1.0 / run.period;
        if (rate_hz - trained).abs() > 1e-9 * trained {
            return Err(invalid(format!(
                "the {robot} models are trained at {trained} Hz; rate_hz = {rate_hz}"
            )));
        }
        if run.horizon != GML_HORIZON {
            return Err(invalid(format!(
                "the {robot} models are trained with {} nodes; this build runs {GML_HORIZON}",
                run.horizon
            )));
        }
        if MixtureBank::baked_full_layout_for(robot).is_none() {
            return Err(invalid(format!(
                "no trained mixtures of the {robot} are baked into this build"
            )));
        }
        Ok((robot, kind, run))
    }
}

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

/// The MPC with estimator `E` observing `X` e_x columns over `H` nodes.
pub struct Mpc<E: Estimator<X>, const X: usize = EX, const H: usize = HORIZON> {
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

impl Mpc<Gml, EX_DIM, GML_HORIZON> {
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
