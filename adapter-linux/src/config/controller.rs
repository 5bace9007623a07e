//! The `[controller]` tables of the configuration that run `core::controller`'s MPC
//! ([`crate::mpc`]): standard MPC's weights, gains and solver settings ([`MpcConfig`]) and
//! gmL-MPC's task ([`GmlConfig`]), checked into core's configuration.

use gmlmpc_core::contact::PdGains;
use gmlmpc_core::controller::{Config, ErrorColumns, JumpLimits, Weights};
use gmlmpc_core::gmm::baked::mobile_panda;
use gmlmpc_core::multibody::Model;
use gmlmpc_sim::closed_loop::{MixtureBank, RunConfig};
use gmlmpc_sim::tasks::{Robot, TaskKind};
use nalgebra::{SVector, Vector6};
use serde::Deserialize;

use super::{ConfigError, NV};

/// Length of gmL-MPC's eq. (6) window (ticks): the mobile Panda's bank's profile's.
pub const GML_WINDOW: usize = mobile_panda::PROFILE.window;
/// Task-error columns the estimator observes.
pub const EX: usize = 6;
/// The longest horizon (running nodes) the MPC's controller is built for; `horizon` may be
/// anything from 1 to it.
pub const HORIZON_CAPACITY: usize = 50;
/// Standard MPC's default horizon (short: the vcan VM emulates its CPU).
pub const HORIZON: usize = 10;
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
    /// Running nodes of the horizon, 1 to [`HORIZON_CAPACITY`] (optional; default
    /// [`HORIZON`], 10).
    #[serde(default = "horizon")]
    pub horizon: usize,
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

fn horizon() -> usize {
    HORIZON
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
            horizon: self.horizon,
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
        let trained = robot.profile().rate_hz;
        if (rate_hz - trained).abs() > 1e-9 * trained {
            return Err(invalid(format!(
                "the {robot} models are trained at {trained} Hz; rate_hz = {rate_hz}"
            )));
        }
        if run.horizon > HORIZON_CAPACITY {
            return Err(invalid(format!(
                "the {robot} models are trained with {} nodes; this build holds at most \
                 {HORIZON_CAPACITY}",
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
