//! The settings of a closed-loop run: rates, horizon, cost weights and gains of the MPC.

use gmlmpc_core::contact::PdGains;
use gmlmpc_core::controller::{Config, ErrorColumns, JumpLimits, Weights};
use gmlmpc_core::multibody::Model;
use nalgebra::{SVector, Vector6};

use super::RunError;
use super::link::LinkConfig;
use super::profile::PlantProfile;
use crate::plant::{Engine, InertialMismatch, JointFriction, SensorNoise};
use crate::tasks::{BASE_JOINTS, NV, Robot, TaskKind};

/// The longest horizon (running nodes) of a run: the capacity the controller is built with;
/// any horizon from 1 to it runs.
pub const HORIZON_CAPACITY: usize = 200;

/// Settings of a run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RunConfig {
    /// Largest integration step of the plant (s). Default 1 ms (1 kHz).
    pub plant_dt: f64,
    /// Controller period (s), the zero-order hold of each command. Default: the mobile
    /// iiwa14 bank's profile's (`rate_hz` of its `bank.toml`).
    pub period: f64,
    /// Running nodes of the MPC, `1 ..= HORIZON_CAPACITY`. Default: the mobile iiwa14 bank's
    /// profile's.
    pub horizon: usize,
    /// Time step of the MPC's nodes (s). Default: the mobile iiwa14 bank's profile's.
    pub node_dt: f64,
    /// Cost weights.
    pub weights: Weights<NV>,
    /// Gains of the PD surrogate of eq. (4).
    pub gains: PdGains,
    /// Solver iterations per warm-started tick. Default 1 (real-time iteration).
    pub max_iterations: usize,
    /// Solver iterations of the first tick (cold). Default 20.
    pub cold_iterations: usize,
    /// Line-search steps of a warm tick. Default [`Config::LINE_SEARCH_STEPS`].
    pub line_search_steps: usize,
    /// Sensor noise, `None` for exact measurements (deterministic for its seed either way).
    pub noise: Option<SensorNoise>,
    /// Plausibility limits between consecutive measurements.
    pub jump: JumpLimits,
    /// The named profile these imperfections come from ([`PlantProfile::apply`]), for reports.
    pub profile: PlantProfile,
    /// The plant's joint friction.
    pub friction: Option<JointFriction>,
    /// The plant's inertial parameters against the controller's model.
    pub mismatch: Option<InertialMismatch>,
    /// Encoders, drives and delays between controller and plant.
    pub link: LinkConfig,
    /// Whether the controller predicts the measured state over the link's delay
    /// ([`Config::latency`]).
    pub compensate_latency: bool,
    /// The physics engine of the plant. Default [`Engine::Builtin`].
    pub engine: Engine,
}

impl Default for RunConfig {
    fn default() -> Self {
        let base_arm = |base: f64, arm: f64| {
            SVector::<f64, NV>::from_fn(|i, _| if i < 3 { base } else { arm })
        };
        let profile = Robot::MobileIiwa14.profile();
        RunConfig {
            plant_dt: 1.0e-3,
            period: profile.period(),
            horizon: profile.horizon,
            node_dt: profile.node_dt,
            weights: Weights {
                state: 1.0,
                state_q: base_arm(1000.0, 1000.0),
                state_v: base_arm(1.0, 1.0),
                control: 1.0e-3,
                ee_placement: 100.0,
                ee_activation: Vector6::new(1.0, 1.0, 1.0, 0.1, 0.1, 0.1),
                terminal_state: 10.0,
                terminal_ee_placement: 100.0,
            },
            gains: PdGains {
                kp: Vector6::repeat(25.0),
                kd: Vector6::repeat(10.0),
            },
            max_iterations: 1,
            cold_iterations: 20,
            line_search_steps: Config::<NV, 1>::LINE_SEARCH_STEPS,
            noise: None,
            jump: JumpLimits {
                position: 1.0,
                velocity: 100.0,
            },
            profile: PlantProfile::Ideal,
            friction: None,
            mismatch: None,
            link: LinkConfig::IDEAL,
            compensate_latency: false,
            engine: Engine::Builtin,
        }
    }
}

impl RunConfig {
    /// The settings of a task: the default, except that push tracks the base by its velocity
    /// alone (base position weights 0, base velocity weights 1000), the paper's "reach a
    /// desired state" with the base velocity as its metric. (With the base position tracked
    /// too, the position error's feedback compensates the unknown friction, and standard
    /// MPC's velocity error would vanish.)
    pub fn for_task(kind: TaskKind) -> Self {
        let mut config = RunConfig::default();
        if kind == TaskKind::Push {
            for i in 0..BASE_JOINTS {
                config.weights.state_q[i] = 0.0;
                config.weights.state_v[i] = 1000.0;
            }
        }
        config
    }

    /// The settings of a task on `robot`: the rate, horizon and node step of its bank's
    /// profile ([`Robot::profile`], which its models are trained with) over
    /// [`RunConfig::for_task`] on the iiwa14; on the Panda those of its hardware-in-the-loop
    /// run, [`Weights::default`] with state activations 1 on `q` and 0.1 on `v`, 10 cold
    /// iterations.
    pub fn for_robot(robot: Robot, kind: TaskKind) -> Self {
        let profile = robot.profile();
        let timing = RunConfig {
            period: profile.period(),
            horizon: profile.horizon,
            node_dt: profile.node_dt,
            ..Self::for_task(kind)
        };
        match robot {
            Robot::MobileIiwa14 => timing,
            Robot::MobilePanda => RunConfig {
                weights: Weights {
                    state_q: SVector::repeat(1.0),
                    state_v: SVector::repeat(0.1),
                    ..Weights::default()
                },
                cold_iterations: 10,
                ..timing
            },
        }
    }

    /// The controller's configuration of these settings for `model` (its effort limits) with
    /// the estimator observing `columns`.
    pub fn controller_config<const EX: usize>(
        &self,
        model: &Model<NV>,
        columns: ErrorColumns<EX>,
    ) -> Config<NV, EX> {
        Config {
            weights: self.weights,
            gains: self.gains,
            torque_limits: Config::<NV, EX>::effort_limits(model),
            horizon: self.horizon,
            node_dt: self.node_dt,
            period: self.period,
            max_iterations: self.max_iterations,
            cold_iterations: self.cold_iterations,
            line_search_steps: self.line_search_steps,
            jump: self.jump,
            columns,
            latency: if self.compensate_latency {
                self.latency()
            } else {
                0.0
            },
            // The simulated robot is torque-driven, base included.
            contact_share: SVector::repeat(1.0),
        }
    }

    /// Substeps of the plant in one controller period and their length (s).
    pub fn substeps(&self) -> (usize, f64) {
        let n = ((self.period / self.plant_dt - 1e-9).ceil() as usize).max(1);
        (n, self.period / n as f64)
    }

    /// The delay from a sample to the torque it causes (s): the link's transport delays as the
    /// loop rounds them, plus the current loop's time constant (a first-order lag of `T_c`
    /// delays a slow signal by `T_c`).
    pub fn latency(&self) -> f64 {
        let (n, h) = self.substeps();
        let (m, c) = self.link.delay_substeps(n);
        (m + c) as f64 * h + self.link.drives.map_or(0.0, |d| d.current_loop)
    }

    /// These settings with 10 nodes (a 0.2 s horizon): the test-friendly variant.
    pub fn fast(self) -> Self {
        RunConfig {
            horizon: 10,
            ..self
        }
    }

    /// The checks the controller does not do itself: rates and horizon.
    pub(crate) fn validate(&self) -> Result<(), RunError> {
        let positive = |x: f64| x.is_finite() && x > 0.0;
        if !(positive(self.plant_dt) && positive(self.period) && positive(self.node_dt)) {
            return Err(RunError::InvalidConfig(
                "plant step, controller period and node step must be finite and > 0",
            ));
        }
        if self.plant_dt > self.period {
            return Err(RunError::InvalidConfig(
                "the plant step must not exceed the controller period",
            ));
        }
        if let Some(what) = self.link.invalid() {
            return Err(RunError::InvalidConfig(what));
        }
        if !(1..=HORIZON_CAPACITY).contains(&self.horizon) {
            return Err(RunError::Horizon(self.horizon));
        }
        Ok(())
    }
}
