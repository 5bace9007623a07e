//! The `[controller]` tables of the configuration that run `core::controller`'s MPC
//! ([`crate::mpc`]): the weights, gains, solver settings and reference of [`MpcConfig`], checked
//! into core's configuration, for standard MPC (`kind = "mpc"`) and for gmL-MPC on the robot's
//! baked bank (`kind = "gml"`), which takes the rate, horizon, node step and e_x columns from
//! the bank's profile (`gmm::baked::<robot>::PROFILE`).

use gmlmpc_core::contact::PdGains;
use gmlmpc_core::controller::{Config, ErrorColumns, JumpLimits, Weights};
use gmlmpc_core::gmm::baked::{self, BankProfile, EX_DIM, mobile_panda};
use gmlmpc_core::multibody::Model;
use gmlmpc_core::reference::TrackingMetric;
use nalgebra::{SVector, Vector6};
use serde::Deserialize;

use super::{ConfigError, NV};

/// Length of gmL-MPC's eq. (6) window (ticks): the mobile Panda's bank's profile's.
pub const GML_WINDOW: usize = mobile_panda::PROFILE.window;
const _: () = assert!(
    baked::mobile_iiwa14::PROFILE.window == GML_WINDOW,
    "the adapter runs one eq. (6) window: every bank.toml's profile.window must agree"
);
/// Task-error columns standard MPC's configuration names.
pub const EX: usize = 6;
/// The longest horizon (running nodes) the MPC's controller is built for; `horizon` may be
/// anything from 1 to it.
pub const HORIZON_CAPACITY: usize = 50;
/// Standard MPC's default horizon (short: the vcan VM emulates its CPU).
pub const HORIZON: usize = 10;

/// `[controller]` with `kind = "mpc"` or `kind = "gml"`: the weights, gains and solver
/// settings of [`gmlmpc_core::controller::Config`], flattened, and the reference to follow.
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
    /// Running nodes of the horizon, 1 to [`HORIZON_CAPACITY`]. Optional: standard MPC's
    /// default is [`HORIZON`]; gmL-MPC's is its bank's, and another value is refused.
    #[serde(default)]
    pub horizon: Option<usize>,
    /// Time step of the nodes (s). Required for standard MPC; gmL-MPC's is its bank's.
    #[serde(default)]
    pub node_dt: Option<f64>,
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
    /// The task-error columns of the estimator: standard MPC's 6 of `E_X_NAMES`' indices
    /// (required); gmL-MPC's are its bank's, and another list is refused.
    #[serde(default)]
    pub columns: Option<Vec<usize>>,
    /// The reference file (timed joint waypoints, [`crate::reference`]); a relative path is
    /// relative to the configuration file. Optional for standard MPC (without it, the posture
    /// of the first measurement is held); required for gmL-MPC. `gmlmpc run --reference`
    /// overrides it.
    #[serde(default)]
    pub reference: Option<String>,
    /// Follow setpoints streamed to this UDP address instead (`host:port` to bind,
    /// [`crate::stream`]); not with `reference`. `gmlmpc run --stream` overrides it.
    #[serde(default)]
    pub stream: Option<String>,
    /// Seconds of loop time without a setpoint after which the stream is stale (its last
    /// setpoint stays held; optional, default 0.1).
    #[serde(default = "stream_stale_s")]
    pub stream_stale_s: f64,
    /// The share of the contact's generalized force each joint's torque carries (10 entries in
    /// [0, 1], `gmlmpc_core::controller::Config::contact_share`; optional, default all 1): 0 on
    /// the base joints of an admittance-driven base, whose drives' velocity loops reject the
    /// contact's load.
    #[serde(default)]
    pub contact_share: Option<Vec<f64>>,
    /// How the run's tracking is reported: `arm_position` (default) or `base_velocity`
    /// ([`TrackingMetric`]).
    #[serde(default)]
    pub metric: Option<String>,
}

fn stream_stale_s() -> f64 {
    0.1
}

fn line_search_steps() -> usize {
    Config::<NV, EX>::LINE_SEARCH_STEPS
}

fn array<const N: usize>(v: &[f64], key: &str) -> Result<[f64; N], ConfigError> {
    v.try_into()
        .map_err(|_| ConfigError::Invalid(format!("controller.{key} needs {N} entries")))
}

fn invalid(m: String) -> ConfigError {
    ConfigError::Invalid(format!("controller: {m}"))
}

impl MpcConfig {
    /// Standard MPC's core configuration for `model` at `period` seconds.
    pub fn core(&self, model: &Model<NV>, period: f64) -> Result<Config<NV, EX>, ConfigError> {
        let node_dt = self
            .node_dt
            .ok_or_else(|| invalid("node_dt is required for kind = \"mpc\"".into()))?;
        let columns = self
            .columns
            .as_deref()
            .ok_or_else(|| invalid("columns is required for kind = \"mpc\"".into()))?;
        let columns: [usize; EX] = columns
            .try_into()
            .map_err(|_| invalid(format!("columns needs {EX} entries")))?;
        let columns = ErrorColumns::new(columns)
            .map_err(|_| invalid("columns: index out of range".into()))?;
        self.build(
            model,
            period,
            self.horizon.unwrap_or(HORIZON),
            node_dt,
            columns,
        )
    }

    /// gmL-MPC's core configuration for `model` at `rate_hz` on the bank of `robot` run as
    /// `p`: the rate must be the bank's, and the horizon, node step and columns, when given, its
    /// profile's.
    pub fn gml_core(
        &self,
        model: &Model<NV>,
        rate_hz: f64,
        robot: &str,
        p: &BankProfile,
    ) -> Result<Config<NV, EX_DIM>, ConfigError> {
        if (rate_hz - p.rate_hz).abs() > 1e-9 * p.rate_hz {
            return Err(invalid(format!(
                "the {robot} bank is trained at {} Hz; rate_hz = {rate_hz}",
                p.rate_hz
            )));
        }
        let differs = |key: &str, given: String, trained: String| {
            invalid(format!(
                "{key} = {given}, but the {robot} bank is trained with {trained} (leave it out)"
            ))
        };
        if let Some(h) = self.horizon.filter(|&h| h != p.horizon) {
            return Err(differs("horizon", h.to_string(), p.horizon.to_string()));
        }
        if let Some(dt) = self.node_dt.filter(|&dt| dt != p.node_dt) {
            return Err(differs("node_dt", dt.to_string(), p.node_dt.to_string()));
        }
        if let Some(c) = self
            .columns
            .as_ref()
            .filter(|c| c[..] != p.columns.indices()[..])
        {
            return Err(differs(
                "columns",
                format!("{c:?}"),
                format!("{:?}", p.columns.indices()),
            ));
        }
        if self.reference.is_none() && self.stream.is_none() {
            return Err(invalid(
                "reference or stream is required for kind = \"gml\"".into(),
            ));
        }
        self.build(model, p.period(), p.horizon, p.node_dt, p.columns)
    }

    /// The tracking metric of the report.
    pub fn metric(&self) -> Result<TrackingMetric, ConfigError> {
        self.metric
            .as_deref()
            .map_or(Ok(TrackingMetric::ArmPosition), |m| {
                m.parse()
                    .map_err(|e| invalid(format!("metric = {m:?}: {e}")))
            })
    }

    fn build<const X: usize>(
        &self,
        model: &Model<NV>,
        period: f64,
        horizon: usize,
        node_dt: f64,
        columns: ErrorColumns<X>,
    ) -> Result<Config<NV, X>, ConfigError> {
        if !(1..=HORIZON_CAPACITY).contains(&horizon) {
            return Err(invalid(format!(
                "horizon = {horizon}: this build holds 1 to {HORIZON_CAPACITY} nodes"
            )));
        }
        if self.reference.is_some() && self.stream.is_some() {
            return Err(invalid("reference and stream: give one".into()));
        }
        if !(self.stream_stale_s.is_finite() && self.stream_stale_s > 0.0) {
            return Err(invalid(format!(
                "stream_stale_s = {} (must be > 0)",
                self.stream_stale_s
            )));
        }
        let v6 = |v: &[f64], k| array::<6>(v, k).map(Vector6::from);
        let gains = PdGains::new(v6(&self.kp, "kp")?, v6(&self.kd, "kd")?)
            .map_err(|e| invalid(format!("kp/kd: {e}")))?;
        self.metric()?;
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
            torque_limits: Config::<NV, X>::effort_limits(model),
            horizon,
            node_dt,
            period,
            max_iterations: self.max_iterations,
            cold_iterations: self.cold_iterations,
            line_search_steps: self.line_search_steps,
            jump: JumpLimits {
                position: self.jump_position,
                velocity: self.jump_velocity,
            },
            columns,
            latency: 0.0,
            contact_share: match &self.contact_share {
                Some(s) => SVector::from(array::<NV>(s, "contact_share")?),
                None => SVector::repeat(1.0),
            },
        };
        config.validate().map_err(|e| invalid(e.to_string()))?;
        Ok(config)
    }
}
