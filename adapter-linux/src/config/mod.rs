//! The robot configuration, read from TOML: the CAN interface, the joints' drives (node id,
//! mode, scaling, limits), the control rate, timeouts, supervision and the base's admittance.
//!
//! Every table refuses unknown keys and every required key is named when missing, so a typo is
//! one clear line (`unknown field `nod`, expected one of ...` with the line and column). After
//! parsing, [`Config::validate`] checks what serde cannot: node ids, the joints against the
//! robot model's (same names, same order), scalings ([`JointScaling::new`]), rates and timeouts.
//!
//! ```
//! let text = include_str!("../../../configs/mobile_panda.toml");
//! let config = gmlmpc_adapter_linux::config::Config::from_toml(text)?;
//! assert_eq!(config.joints.len(), 10);
//! assert_eq!(config.joints[0].mode, gmlmpc_adapter_linux::config::DriveMode::Velocity);
//! # Ok::<(), gmlmpc_adapter_linux::config::ConfigError>(())
//! ```

use std::path::Path;
use std::time::Duration;

use gmlmpc_canopen::NodeId;
use gmlmpc_canopen::cia402::Mode;
use gmlmpc_canopen::units::{Axis, JointScaling, ScalingParams, UnitsError};
use gmlmpc_core::gmm::baked::{Bank, bank};
use gmlmpc_core::multibody::Model;
use gmlmpc_core::robots::{MOBILE_IIWA14, MOBILE_PANDA};
use serde::Deserialize;

mod controller;
pub use controller::{EX, GML_WINDOW, HORIZON, HORIZON_CAPACITY, MpcConfig};

/// Number of joints of the robots this adapter drives (base x, y, yaw and a 7-joint arm).
pub const NV: usize = 10;

/// Why a configuration was refused: one line naming the file, key or value.
#[derive(Debug, thiserror::Error)]
pub enum ConfigError {
    /// The file could not be read.
    #[error("cannot read config {path}: {source}")]
    Io {
        /// The path given.
        path: String,
        /// The OS error.
        source: std::io::Error,
    },
    /// TOML syntax, an unknown key, a missing key or a value of the wrong type.
    #[error("invalid config: {0}")]
    Parse(String),
    /// A value that parses but makes no sense (the message names the key).
    #[error("invalid config: {0}")]
    Invalid(String),
}

/// How a joint's drive is commanded.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DriveMode {
    /// Cyclic synchronous torque (mode 10): the arm.
    Torque,
    /// Cyclic synchronous velocity (mode 9): a wheeled base, through admittance control.
    Velocity,
}

impl DriveMode {
    /// The CiA 402 mode of operation.
    pub const fn mode(self) -> Mode {
        match self {
            DriveMode::Torque => Mode::CyclicSynchronousTorque,
            DriveMode::Velocity => Mode::CyclicSynchronousVelocity,
        }
    }
}

/// Rotary or linear joint, as in the config file.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum AxisKind {
    /// rad, per revolution.
    Revolute,
    /// m, per metre.
    Prismatic,
}

/// One joint and its drive.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct JointConfig {
    /// The joint's URDF name (checked against the robot model).
    pub name: String,
    /// CANopen node id of its drive, 1..=127.
    pub node: u8,
    /// Torque (CST) or velocity (CSV) driven.
    pub mode: DriveMode,
    /// Rotary or linear.
    pub axis: AxisKind,
    /// Encoder increments per motor revolution (metre).
    pub resolution: f64,
    /// Motor revolutions (metres) per joint revolution (metre).
    pub gear_ratio: f64,
    /// Velocity units per motor revolution (metre) per second.
    pub velocity_resolution: f64,
    /// Drive direction opposite to the joint's.
    #[serde(default)]
    pub inverted: bool,
    /// Joint position at increment 0 (rad or m).
    #[serde(default)]
    pub offset: f64,
    /// Motor rated torque 0x6076 (mN·m, mN for a linear motor).
    pub rated_torque: f64,
    /// Largest commanded |torque| at the joint (N·m or N).
    pub torque_limit: f64,
    /// Largest commanded |velocity| at the joint (rad/s or m/s).
    pub velocity_limit: f64,
}

impl JointConfig {
    /// The codec's scaling parameters.
    pub fn scaling_params(&self) -> ScalingParams {
        ScalingParams {
            axis: match self.axis {
                AxisKind::Revolute => Axis::Revolute,
                AxisKind::Prismatic => Axis::Prismatic,
            },
            resolution: self.resolution,
            gear_ratio: self.gear_ratio,
            velocity_resolution: self.velocity_resolution,
            inverted: self.inverted,
            offset: self.offset,
            rated_torque: self.rated_torque,
            torque_limit: self.torque_limit,
            velocity_limit: self.velocity_limit,
        }
    }
}

/// Communication timeouts and periods.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Timeouts {
    /// Heartbeat producer time written to each drive (0x1017), ms, ≥ 1.
    pub heartbeat_period_ms: u16,
    /// A drive whose heartbeat is older than this (ms) is lost.
    pub heartbeat_timeout_ms: u16,
    /// A drive whose TPDOs missed more than this many consecutive periods is stale.
    pub feedback_periods: u32,
    /// Wait for each SDO response (ms).
    pub sdo_ms: u32,
    /// Bring every drive to operation enabled within this (ms).
    pub enable_ms: u32,
    /// Quick stop, then disable, within this at shutdown (ms).
    pub shutdown_ms: u32,
    /// How long after its SYNC a cycle waits for the drives' TPDOs, as a fraction of the
    /// period in (0, 1) (default 0.5); feedback arriving later is used one cycle late.
    #[serde(default = "default_feedback_window")]
    pub feedback_window: f64,
}

fn default_feedback_window() -> f64 {
    0.5
}

/// What the supervisor tolerates.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Supervision {
    /// Consecutive controller failures held with gravity compensation before a quick stop.
    pub hold_cycles: u32,
    /// Consecutive missed deadlines before a quick stop (0: never).
    #[serde(default)]
    pub deadline_misses: u32,
}

/// The base's admittance: base torques from the controller become velocity commands by
/// `M v̇ + D v = τ_base` (the paper's section III-C), one entry per base joint (x, y, yaw).
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AdmittanceConfig {
    /// Virtual mass per base joint (kg, kg·m²), > 0.
    pub mass: Vec<f64>,
    /// Virtual damping per base joint (N·s/m, N·m·s/rad), ≥ 0.
    pub damping: Vec<f64>,
}

/// Which controller `gmlmpc run` runs.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "snake_case", tag = "kind")]
pub enum ControllerConfig {
    /// Hold the initial posture: PD around it plus gravity compensation of the model.
    Hold {
        /// Proportional gain per joint (N·m/rad).
        kp: Vec<f64>,
        /// Derivative gain per joint (N·m·s/rad).
        kd: Vec<f64>,
    },
    /// The MPC of `core::controller` (standard MPC), following its reference or holding the
    /// first measured posture.
    Mpc(MpcConfig),
    /// gmL-MPC on the robot's baked bank, following its reference at the rate, horizon and
    /// columns of the bank's profile.
    Gml(MpcConfig),
}

/// The whole configuration.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Config {
    /// The CAN interface (`can0`, `vcan0`).
    pub interface: String,
    /// The robot model baked into core: `mobile_panda` or `mobile_iiwa14`.
    pub robot: String,
    /// Control rate (Hz).
    pub rate_hz: f64,
    /// Run the loop thread with SCHED_FIFO at this priority (1..=99) and lock memory.
    #[serde(default)]
    pub realtime_priority: Option<u8>,
    /// Timeouts.
    pub timeouts: Timeouts,
    /// Supervision.
    pub supervision: Supervision,
    /// The base's admittance (required when any joint is velocity-driven).
    #[serde(default)]
    pub admittance: Option<AdmittanceConfig>,
    /// The controller.
    pub controller: ControllerConfig,
    /// One entry per joint of the robot, in the model's order.
    pub joints: Vec<JointConfig>,
}

/// A validated joint: its node id and scaling.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Drive {
    /// Node id.
    pub node: NodeId,
    /// CST or CSV.
    pub mode: DriveMode,
    /// Unit conversions.
    pub scaling: JointScaling,
}

/// The TOML `text` with `key=value` overrides applied in order (`gmlmpc … --set
/// timeouts.sdo_ms=1000`): the key a dotted path of tables (created when missing), the value a
/// TOML value, or a string when it is not one (`--set controller.metric=base_velocity`). Without overrides
/// the text is returned as it is, so that parse errors name its lines.
///
/// ```
/// use gmlmpc_adapter_linux::config::with_overrides;
/// let text = "rate_hz = 150.0\n[timeouts]\nsdo_ms = 200\n";
/// let set = ["rate_hz=100.0".to_string(), "timeouts.sdo_ms=1000".into()];
/// let out: toml::Table = with_overrides(text, &set)?.parse().unwrap();
/// assert_eq!(out["rate_hz"].as_float(), Some(100.0));
/// assert_eq!(out["timeouts"]["sdo_ms"].as_integer(), Some(1000));
/// # Ok::<(), gmlmpc_adapter_linux::config::ConfigError>(())
/// ```
pub fn with_overrides(text: &str, overrides: &[String]) -> Result<String, ConfigError> {
    if overrides.is_empty() {
        return Ok(text.to_owned());
    }
    let mut table: toml::Table = text
        .parse()
        .map_err(|e: toml::de::Error| ConfigError::Parse(e.message().to_string()))?;
    for item in overrides {
        set(&mut table, item)?;
    }
    toml::to_string(&table).map_err(|e| ConfigError::Parse(format!("--set: {e}")))
}

/// Applies one `key=value` override to `table`.
fn set(table: &mut toml::Table, item: &str) -> Result<(), ConfigError> {
    let bad = |m: &str| ConfigError::Invalid(format!("--set {item}: {m}"));
    let (key, value) = item
        .split_once('=')
        .ok_or_else(|| bad("expected KEY=VALUE"))?;
    let value = format!("v = {value}")
        .parse::<toml::Table>()
        .ok()
        .and_then(|mut t| t.remove("v"))
        .unwrap_or_else(|| toml::Value::String(value.to_owned()));
    let mut path: Vec<&str> = key.trim().split('.').collect();
    let last = path
        .pop()
        .filter(|k| !k.is_empty())
        .ok_or_else(|| bad("empty key"))?;
    let mut here = table;
    for part in path {
        here = here
            .entry(part)
            .or_insert_with(|| toml::Value::Table(toml::Table::new()))
            .as_table_mut()
            .ok_or_else(|| bad(&format!("`{part}` is not a table")))?;
    }
    here.insert(last.to_owned(), value);
    Ok(())
}

fn invalid(msg: impl Into<String>) -> ConfigError {
    ConfigError::Invalid(msg.into())
}

impl Config {
    /// Reads and validates a file.
    pub fn load(path: &Path) -> Result<Self, ConfigError> {
        Self::load_with(path, &[])
    }

    /// Reads a file, applies `key=value` overrides to it ([`with_overrides`]) and validates
    /// the result.
    pub fn load_with(path: &Path, overrides: &[String]) -> Result<Self, ConfigError> {
        let text = std::fs::read_to_string(path).map_err(|source| ConfigError::Io {
            path: path.display().to_string(),
            source,
        })?;
        let text = with_overrides(&text, overrides)?;
        // With overrides, line numbers are those of the file as rewritten.
        let name = match overrides {
            [] => path.display().to_string(),
            _ => format!("{} with --set", path.display()),
        };
        let mut config = Self::from_toml(&text).map_err(|e| match e {
            ConfigError::Parse(m) => ConfigError::Parse(format!("{name}: {m}")),
            ConfigError::Invalid(m) => ConfigError::Invalid(format!("{name}: {m}")),
            other => other,
        })?;
        // A relative reference is relative to the configuration file.
        if let Some(r) = config
            .reference()
            .map(Path::new)
            .filter(|r| r.is_relative())
        {
            let resolved = path.parent().unwrap_or(Path::new("")).join(r);
            config.set_reference(&resolved)?;
        }
        Ok(config)
    }

    /// Parses and validates TOML text.
    pub fn from_toml(text: &str) -> Result<Self, ConfigError> {
        let config: Config = toml::from_str(text).map_err(|e| {
            // toml's message spans several lines (a source excerpt); keep it on one.
            let msg = e.message().to_string();
            match e.span() {
                Some(span) => {
                    let line = text[..span.start.min(text.len())].lines().count().max(1);
                    ConfigError::Parse(format!("line {line}: {msg}"))
                }
                None => ConfigError::Parse(msg),
            }
        })?;
        config.validate()?;
        Ok(config)
    }

    /// The robot model named by `robot`.
    pub fn model(&self) -> Result<&'static Model<NV>, ConfigError> {
        match self.robot.as_str() {
            "mobile_panda" => Ok(&MOBILE_PANDA),
            "mobile_iiwa14" => Ok(&MOBILE_IIWA14),
            other => Err(invalid(format!(
                "robot `{other}` is not baked in (expected `mobile_panda` or `mobile_iiwa14`)"
            ))),
        }
    }

    /// The baked bank of the robot named by `robot` (`gmm::baked::bank`).
    pub fn bank(&self) -> Result<Bank, ConfigError> {
        bank(&self.robot)
            .ok_or_else(|| invalid(format!("no bank of robot `{}` in this build", self.robot)))
    }

    /// The controller's reference file, if any.
    pub fn reference(&self) -> Option<&str> {
        match &self.controller {
            ControllerConfig::Mpc(m) | ControllerConfig::Gml(m) => m.reference.as_deref(),
            ControllerConfig::Hold { .. } => None,
        }
    }

    /// Sets the controller's reference file (`gmlmpc run --reference`), dropping a configured
    /// stream; `Err` for a controller that follows none.
    pub fn set_reference(&mut self, path: &Path) -> Result<(), ConfigError> {
        let m = self.mpc_mut("--reference")?;
        m.reference = Some(path.display().to_string());
        m.stream = None;
        Ok(())
    }

    /// Sets the controller's setpoint stream (`gmlmpc run --stream`), dropping a configured
    /// reference file; `Err` for a controller that follows none.
    pub fn set_stream(&mut self, address: &str) -> Result<(), ConfigError> {
        let m = self.mpc_mut("--stream")?;
        m.stream = Some(address.to_owned());
        m.reference = None;
        Ok(())
    }

    fn mpc_mut(&mut self, option: &str) -> Result<&mut MpcConfig, ConfigError> {
        match &mut self.controller {
            ControllerConfig::Mpc(m) | ControllerConfig::Gml(m) => Ok(m),
            ControllerConfig::Hold { .. } => Err(invalid(format!(
                "{option}: the hold controller follows no reference"
            ))),
        }
    }

    /// The control period.
    pub fn period(&self) -> Duration {
        Duration::from_secs_f64(1.0 / self.rate_hz)
    }

    /// The validated drives, in joint order.
    pub fn drives(&self) -> Result<[Drive; NV], ConfigError> {
        let drives = self
            .joints
            .iter()
            .map(|j| {
                let node = NodeId::new(j.node).map_err(|_| {
                    invalid(format!(
                        "joint `{}`: node {} outside 1..=127",
                        j.name, j.node
                    ))
                })?;
                let scaling = JointScaling::new(j.scaling_params())
                    .map_err(|e: UnitsError| invalid(format!("joint `{}`: {e}", j.name)))?;
                Ok(Drive {
                    node,
                    mode: j.mode,
                    scaling,
                })
            })
            .collect::<Result<Vec<_>, ConfigError>>()?;
        drives.try_into().map_err(|d: Vec<Drive>| {
            invalid(format!(
                "{} joints configured, robot `{}` has {NV}",
                d.len(),
                self.robot
            ))
        })
    }

    /// Checks everything serde does not.
    pub fn validate(&self) -> Result<(), ConfigError> {
        let model = self.model()?;
        if self.interface.is_empty() {
            return Err(invalid("interface is empty"));
        }
        if !(self.rate_hz.is_finite() && self.rate_hz > 0.0 && self.rate_hz <= 10_000.0) {
            return Err(invalid(format!(
                "rate_hz = {} (must be in (0, 10000])",
                self.rate_hz
            )));
        }
        if let Some(p) = self.realtime_priority
            && !(1..=99).contains(&p)
        {
            return Err(invalid(format!("realtime_priority = {p} (must be 1..=99)")));
        }
        let t = &self.timeouts;
        if t.heartbeat_period_ms == 0 {
            return Err(invalid("timeouts.heartbeat_period_ms must be ≥ 1"));
        }
        if t.heartbeat_timeout_ms <= t.heartbeat_period_ms {
            return Err(invalid(
                "timeouts.heartbeat_timeout_ms must exceed timeouts.heartbeat_period_ms",
            ));
        }
        if t.feedback_periods == 0 || t.sdo_ms == 0 || t.enable_ms == 0 || t.shutdown_ms == 0 {
            return Err(invalid(
                "timeouts.feedback_periods, sdo_ms, enable_ms and shutdown_ms must be ≥ 1",
            ));
        }
        if !(t.feedback_window > 0.0 && t.feedback_window < 1.0) {
            return Err(invalid(format!(
                "timeouts.feedback_window = {} (must be in (0, 1))",
                t.feedback_window
            )));
        }
        if self.joints.len() != NV {
            return Err(invalid(format!(
                "{} joints configured, robot `{}` has {NV}",
                self.joints.len(),
                self.robot
            )));
        }
        for (i, (j, mj)) in self.joints.iter().zip(&model.joints).enumerate() {
            if j.name != mj.name {
                return Err(invalid(format!(
                    "joint {i} is `{}`, robot `{}` has `{}` there",
                    j.name, self.robot, mj.name
                )));
            }
        }
        let drives = self.drives()?;
        for (a, da) in drives.iter().enumerate() {
            if let Some(b) = drives[a + 1..].iter().position(|d| d.node == da.node) {
                return Err(invalid(format!(
                    "joints `{}` and `{}` share node {}",
                    self.joints[a].name,
                    self.joints[a + 1 + b].name,
                    da.node.get()
                )));
            }
        }
        let velocity = drives
            .iter()
            .enumerate()
            .filter(|(_, d)| d.mode == DriveMode::Velocity);
        for (i, _) in velocity.clone() {
            if i >= 3 {
                return Err(invalid(format!(
                    "joint `{}` is velocity-driven: only the base joints (the first three) can be",
                    self.joints[i].name
                )));
            }
        }
        if velocity.count() > 0 {
            let a = self.admittance.as_ref().ok_or_else(|| {
                invalid("velocity-driven joints need an [admittance] table (mass, damping)")
            })?;
            if a.mass.len() != 3 || a.damping.len() != 3 {
                return Err(invalid(
                    "admittance.mass and admittance.damping need 3 entries (base x, y, yaw)",
                ));
            }
            if !a.mass.iter().all(|m| m.is_finite() && *m > 0.0)
                || !a.damping.iter().all(|d| d.is_finite() && *d >= 0.0)
            {
                return Err(invalid(
                    "admittance.mass must be finite and > 0, admittance.damping finite and ≥ 0",
                ));
            }
        }
        match &self.controller {
            ControllerConfig::Hold { kp, kd } => {
                if kp.len() != NV || kd.len() != NV {
                    return Err(invalid(format!(
                        "controller.kp and controller.kd need {NV} entries"
                    )));
                }
                if !kp.iter().chain(kd).all(|g| g.is_finite() && *g >= 0.0) {
                    return Err(invalid(
                        "controller.kp and controller.kd must be finite and ≥ 0",
                    ));
                }
            }
            ControllerConfig::Mpc(m) => {
                m.core(model, 1.0 / self.rate_hz)?;
            }
            ControllerConfig::Gml(g) => {
                let bank = self.bank()?;
                if bank.tasks.is_empty() {
                    return Err(invalid(format!(
                        "controller (gml): no trained mixtures of the {} are baked into this build",
                        bank.robot
                    )));
                }
                g.gml_core(model, self.rate_hz, bank.robot, bank.profile)?;
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::SVector;

    const EXAMPLE: &str = include_str!("../../../configs/mobile_panda.toml");

    fn with(from: &str, to: &str) -> Result<Config, ConfigError> {
        assert!(EXAMPLE.contains(from), "{from}");
        Config::from_toml(&EXAMPLE.replacen(from, to, 1))
    }

    fn message(r: Result<Config, ConfigError>) -> String {
        let e = r.expect_err("config should be refused").to_string();
        assert!(!e.contains('\n'), "one line: {e}");
        e
    }

    #[test]
    fn example_config_is_valid() {
        let c = Config::from_toml(EXAMPLE).unwrap();
        let drives = c.drives().unwrap();
        assert_eq!(drives[3].mode, DriveMode::Torque);
        assert_eq!(drives[0].node.get(), 1);
        assert_eq!(c.model().unwrap().name, MOBILE_PANDA.name);
        assert!((c.period().as_secs_f64() - 1.0 / c.rate_hz).abs() < 1e-9);
    }

    #[test]
    fn unknown_and_missing_keys_are_named() {
        let e = message(with("rate_hz", "rate_hzz"));
        assert!(e.contains("rate_hzz"), "{e}");
        let e = message(with("node = 4\n", "nod = 4\n"));
        assert!(e.contains("nod"), "{e}");
        let e = message(with("sdo_ms = ", "# sdo_ms = "));
        assert!(e.contains("missing field `sdo_ms`"), "{e}");
        let e = message(with("interface = \"vcan0\"", "interface = 3"));
        assert!(e.contains("line 1"), "{e}");
    }

    #[test]
    fn bad_values_are_named() {
        let e = message(with("node = 4\n", "node = 200\n"));
        assert!(e.contains("node 200"), "{e}");
        let e = message(with("node = 4\n", "node = 5\n"));
        assert!(e.contains("share node 5"), "{e}");
        let e = message(with("name = \"panda_joint1\"", "name = \"elbow\""));
        assert!(e.contains("`elbow`") && e.contains("panda_joint1"), "{e}");
        let e = message(with("robot = \"mobile_panda\"", "robot = \"ur5\""));
        assert!(e.contains("ur5"), "{e}");
        let e = message(with("gear_ratio = 100.0", "gear_ratio = -1.0"));
        assert!(e.contains("gear_ratio"), "{e}");
        let e = message(with(
            "heartbeat_timeout_ms = ",
            "heartbeat_timeout_ms = 1 #",
        ));
        assert!(e.contains("heartbeat_timeout_ms"), "{e}");
        let e = message(with(
            "shutdown_ms = 500",
            "shutdown_ms = 500\nfeedback_window = 1.5",
        ));
        assert!(e.contains("timeouts.feedback_window = 1.5"), "{e}");
        let e = message(with("mode = \"torque\"", "mode = \"velocity\""));
        assert!(e.contains("only the base joints"), "{e}");
    }

    #[test]
    fn overrides_set_keys_in_tables_and_strings_and_name_bad_ones() {
        let set = |items: &[&str]| {
            let items: Vec<String> = items.iter().map(|s| s.to_string()).collect();
            with_overrides(EXAMPLE, &items).and_then(|t| Config::from_toml(&t))
        };
        let c = set(&[
            "rate_hz=100.0",
            "timeouts.sdo_ms=1000",
            "realtime_priority=50",
        ])
        .unwrap();
        assert_eq!(c.rate_hz, 100.0);
        assert_eq!(c.timeouts.sdo_ms, 1000);
        assert_eq!(c.realtime_priority, Some(50));
        assert_eq!(c.interface, "vcan0");
        let c = set(&["interface=vcan1"]).unwrap();
        assert_eq!(c.interface, "vcan1");
        for (items, says) in [
            (&["rate_hz"][..], "--set rate_hz: expected KEY=VALUE"),
            (
                &["interface.x=1"][..],
                "--set interface.x=1: `interface` is not a table",
            ),
            (&["timeouts.=1"][..], "--set timeouts.=1: empty key"),
            (&["timeouts.nope=1"][..], "unknown field `nope`"),
        ] {
            let e = set(items).unwrap_err().to_string();
            assert!(e.contains(says), "{items:?}: {e}");
        }
        assert_eq!(with_overrides(EXAMPLE, &[]).unwrap(), EXAMPLE);
    }

    /// `controller.contact_share` takes one share per joint, each in [0, 1]; without it every
    /// joint carries the whole contact load.
    #[test]
    fn contact_shares_are_one_per_joint_in_the_unit_interval() {
        let mpc = include_str!("../../../configs/mobile_panda_mpc.toml");
        let share = |line: &str| {
            let text = mpc.replacen("[controller]\n", &format!("[controller]\n{line}\n"), 1);
            Config::from_toml(&text)
        };
        let core = |c: Config| match &c.controller {
            ControllerConfig::Mpc(m) => m.core(c.model().unwrap(), 0.01).unwrap().contact_share,
            _ => panic!("standard MPC"),
        };
        assert_eq!(core(share("").unwrap()), SVector::<f64, NV>::repeat(1.0));
        let base = "contact_share = [0.0, 0.0, 0.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0]";
        let s = core(share(base).unwrap());
        assert_eq!((s[0], s[2], s[3], s[9]), (0.0, 0.0, 1.0, 1.0));
        let e = message(share("contact_share = [0.0, 0.0, 0.0]"));
        assert!(
            e.contains("controller.contact_share needs 10 entries"),
            "{e}"
        );
        let e = message(share(&base.replacen("1.0]", "1.5]", 1)));
        assert!(e.contains("contact shares must be in [0, 1]"), "{e}");
    }

    #[test]
    fn missing_file_is_one_line() {
        let e = Config::load(Path::new("/nonexistent/robot.toml")).unwrap_err();
        assert!(
            e.to_string()
                .starts_with("cannot read config /nonexistent/robot.toml")
        );
    }
}
