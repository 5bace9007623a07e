//! The MPC of `core::controller` as the loop's [`CycleController`]: standard MPC (the
//! [`Standard`] estimator: no environment model) over a horizon of [`HORIZON`] nodes, holding
//! the posture of the first measurement (the reference the tasks of `sim` will replace). The
//! configuration is the `[controller]` table with `kind = "mpc"` ([`MpcConfig`]).
//!
//! The gmL-MPC estimator needs the trained, baked mixtures of issue 6; until they exist the
//! adapter runs the standard-MPC baseline, which the same wrapper will run with any
//! `Estimator`.

use gmlmpc_core::adapt::{Estimator, Standard};
use gmlmpc_core::contact::PdGains;
use gmlmpc_core::controller::{
    Config, Controller, ErrorColumns, Fault, JumpLimits, Measurement, NodeReference, Weights,
    safe_command,
};
use gmlmpc_core::multibody::{Data, Model};
use nalgebra::{SVector, Vector6};
use serde::Deserialize;

use crate::config::{ConfigError, NV};
use crate::controller::{CycleController, JointState};

/// Nodes of the horizon (short: the vcan VM emulates its CPU).
pub const HORIZON: usize = 10;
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
    /// Largest plausible position change between ticks (rad, m).
    pub jump_position: f64,
    /// Largest plausible velocity change between ticks.
    pub jump_velocity: f64,
    /// The task-error columns of the estimator (6 of `E_X_NAMES`' indices).
    pub columns: Vec<usize>,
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
            jump: JumpLimits {
                position: self.jump_position,
                velocity: self.jump_velocity,
            },
            columns: ErrorColumns::new(columns).map_err(|_| {
                ConfigError::Invalid("controller.columns: index out of range".into())
            })?,
        };
        config
            .validate()
            .map_err(|e| ConfigError::Invalid(format!("controller: {e}")))?;
        Ok(config)
    }
}

/// The MPC holding the first measured posture.
pub struct Mpc<E: Estimator<EX>> {
    controller: Box<Controller<'static, E, NV, NX, EX, HORIZON>>,
    model: &'static Model<NV>,
    ee: usize,
    data: Box<Data<NV>>,
    reference: Option<NodeReference<NV>>,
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

impl<E: Estimator<EX>> Mpc<E> {
    /// The MPC with `estimator`.
    pub fn new(
        model: &'static Model<NV>,
        config: &MpcConfig,
        period: f64,
        estimator: E,
    ) -> Result<Self, ConfigError> {
        let ee = model
            .frame_index("ee")
            .ok_or_else(|| ConfigError::Invalid("the robot model has no `ee` frame".into()))?;
        let core = config.core(model, period)?;
        let controller = Box::new(
            Controller::new(model, ee, core, estimator)
                .map_err(|e| ConfigError::Invalid(format!("controller: {e}")))?,
        );
        Ok(Mpc {
            controller,
            model,
            ee,
            data: Box::new(Data::new()),
            reference: None,
        })
    }
}

impl<E: Estimator<EX>> CycleController<NV> for Mpc<E> {
    type Error = Fault;

    fn command(&mut self, s: &JointState<NV>, tau: &mut [f64; NV]) -> Result<(), Fault> {
        let q = SVector::from(s.q);
        if self.reference.is_none() && q.iter().all(|x| x.is_finite()) {
            self.reference = NodeReference::hold(self.model, &mut self.data, self.ee, &q).ok();
        }
        let Some(reference) = self.reference else {
            self.safe_command(&s.q, tau);
            return Err(Fault::NonFiniteReference);
        };
        let measurement = Measurement {
            q,
            v: SVector::from(s.v),
            t: s.t,
        };
        let command = self.controller.step(&measurement, &reference);
        *tau = command.tau.into();
        match command.status.fault {
            None => Ok(()),
            Some(f) => Err(f),
        }
    }

    fn safe_command(&mut self, q: &[f64; NV], tau: &mut [f64; NV]) {
        let q = SVector::from(*q);
        let limits = &self.controller.config().torque_limits;
        *tau = safe_command(self.model, &mut self.data, Some(&q), limits).into();
    }
}
