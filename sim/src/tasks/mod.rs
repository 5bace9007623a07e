//! The three tasks of the paper's section III on the mobile iiwa14
//! ([`MOBILE_IIWA14`](gmlmpc_core::robots::MOBILE_IIWA14); the mobile Panda's variants are in
//! [`Robot`]), each with its initial state, its true environment and plant settings, its reference and its
//! error metric:
//!
//! - **carry** ([`TaskKind::Carry`]): follow a joint-space minimum-jerk trajectory of the arm
//!   from posture A to posture B (base still) carrying a 0.1 m cube of unknown mass fixed to
//!   the flange ([`Environment::Payload`]); metric: the RMS over the seven arm joints of
//!   `q_d(t) − q(t)`.
//! - **push** ([`TaskKind::Push`]): drive the base 1 m forward along a minimum-jerk profile
//!   (arm posture held) pushing a 1 m cube of mass m on a floor with friction μ
//!   ([`Environment::Cube`], grasped at the middle of its near face); metric: the RMS over the
//!   three base joints of `q̇_d(t) − q̇(t)`.
//! - **door** ([`TaskKind::Door`]): open a door held at its handle ([`Environment::Door`]) to
//!   [`DOOR_GOAL`] along a minimum-jerk opening angle `θ_d(t)`, the whole body following the
//!   handle's arc (inverse kinematics, [`ik`]); metric: `|θ_d(t) − θ(t)|`.
//!
//! Every reference starts at rest at the initial state, moves during
//! [`Timing::motion`] after [`Timing::start`], and holds its end for [`Timing::hold`]. The
//! end-effector reference is the forward kinematics of the joint reference
//! ([`TaskReference`]), so the two never disagree. [`Task::truth`] maps the environment to
//! the SMD parameters of eq. (3) ([`truth`]), what the oracle controller is given.
//!
//! ```
//! use gmlmpc_sim::plant::Environment;
//! use gmlmpc_sim::tasks::{Task, TaskKind, Timing};
//!
//! let task = Task::new(TaskKind::Carry, Environment::Payload { mass: 12.0 }, Timing::FAST)?;
//! let plant = task.plant()?;
//! assert_eq!(task.error(&plant)?, 0.0); // starts on its reference
//! assert_eq!(task.truth().params.static_force[2], 12.0 * 9.81);
//! # Ok::<(), gmlmpc_sim::tasks::TaskError>(())
//! ```

mod error;
pub(crate) mod ik;
mod reference;
mod robot;
mod trajectory;
pub mod truth;

pub use error::TaskError;
pub use gmlmpc_core::reference::{JointSample, MinJerk};
pub use reference::{ReferenceSample, TaskReference};
pub use robot::{PANDA_PULL_DISTANCE, PANDA_READY, PANDA_TIMING, Robot};
pub use trajectory::JointTrajectory;
pub use truth::{TrueEnvironment, true_environment};

use std::fmt;
use std::str::FromStr;

use gmlmpc_core::reference::TrackingMetric;
use gmlmpc_core::spatial::{Motion, Se3, exp3};
use nalgebra::{SVector, Vector3};

use crate::plant::{Environment, Plant, PlantConfig, PlantEngine, RobotState};

/// Joints of the mobile iiwa14 (base x, y, yaw, then the arm's seven).
pub const NV: usize = 10;
pub use gmlmpc_core::reference::BASE_JOINTS;

/// Carry: arm posture A (rad), end effector about 0.8 m ahead of the base and 0.55 m up.
pub const CARRY_A: [f64; 7] = [0.0, 0.6, 0.0, -1.4, 0.0, 1.1, 0.0];
/// Carry: arm posture B (rad), the arm turned 0.8 rad about its first joint and raised.
pub const CARRY_B: [f64; 7] = [0.8, 0.3, 0.0, -1.5, 0.0, 1.3, 0.0];
/// Push: arm posture (rad), flange pointing forward (+x) at about (0.78, 0, 0.5) m, the middle
/// of the cube's near face.
pub const PUSH_ARM: [f64; 7] = [0.0, 1.32, 0.0, -1.15, 0.0, -0.9, 0.0];
/// Push: base displacement along x (m).
pub const PUSH_DISTANCE: f64 = 1.0;
/// Door: arm posture (rad), flange pointing forward at about (0.76, 0, 0.9) m, on the handle.
pub const DOOR_ARM: [f64; 7] = [0.0, 0.68, 0.0, -1.25, 0.0, -0.35, 0.0];
/// Door: the opening angle to reach (rad), 30°.
pub const DOOR_GOAL: f64 = core::f64::consts::FRAC_PI_6;
/// Step of the door's inverse-kinematics table (s).
const DOOR_IK_STEP: f64 = 1.0e-3;

/// Which task.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum TaskKind {
    /// Carry a payload along an arm trajectory.
    Carry,
    /// Push a cube to a base position.
    Push,
    /// Open a door to an angle.
    Door,
}

impl TaskKind {
    /// Every task, in the paper's order.
    pub const ALL: [TaskKind; 3] = [TaskKind::Carry, TaskKind::Push, TaskKind::Door];

    /// The command-line and record name: `carry`, `push`, `door`.
    pub fn name(self) -> &'static str {
        match self {
            TaskKind::Carry => "carry",
            TaskKind::Push => "push",
            TaskKind::Door => "door",
        }
    }

    /// What [`Task::error`] measures, with its unit.
    pub fn metric(self) -> &'static str {
        match self {
            TaskKind::Carry => "arm joint-position RMS error (rad)",
            TaskKind::Push => "base joint-velocity RMS error (m/s, rad/s)",
            TaskKind::Door => "door-angle error (rad)",
        }
    }
}

impl fmt::Display for TaskKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for TaskKind {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, String> {
        TaskKind::ALL
            .into_iter()
            .find(|k| k.name() == s)
            .ok_or_else(|| format!("unknown task `{s}` (expected carry, push or door)"))
    }
}

/// When the reference moves: rest for `start`, move for `motion`, hold for `hold` (s).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Timing {
    /// Rest at the initial state before the motion (s, ≥ 0).
    pub start: f64,
    /// Duration of the motion (s, > 0).
    pub motion: f64,
    /// Rest at the goal after the motion (s, ≥ 0).
    pub hold: f64,
}

impl Timing {
    /// The experiments' timing: 0.5 s at rest, 4 s of motion, 3.5 s at the goal (8 s).
    pub const DEFAULT: Timing = Timing {
        start: 0.5,
        motion: 4.0,
        hold: 3.5,
    };

    /// A short run for tests: 0.2 s, 1.5 s of motion, 1.3 s at the goal (3 s).
    pub const FAST: Timing = Timing {
        start: 0.2,
        motion: 1.5,
        hold: 1.3,
    };

    /// Push: 0.5 s at rest, 7 s of motion, 0.5 s at the goal (8 s), so that the base is still
    /// moving through the last third of the run (its metric is the base velocity error; at
    /// rest at the goal static friction holds the cube and every controller reads zero).
    pub const PUSH: Timing = Timing {
        start: 0.5,
        motion: 7.0,
        hold: 0.5,
    };

    /// The experiments' timing of a task: [`Timing::PUSH`] for push, [`Timing::DEFAULT`]
    /// otherwise.
    pub fn for_task(kind: TaskKind) -> Timing {
        match kind {
            TaskKind::Push => Timing::PUSH,
            TaskKind::Carry | TaskKind::Door => Timing::DEFAULT,
        }
    }

    /// The whole run (s).
    pub fn duration(&self) -> f64 {
        self.start + self.motion + self.hold
    }

    /// The timing with the hold changed so that the run lasts `duration` (s); `Err` when that
    /// is shorter than the rest and the motion.
    pub fn with_duration(self, duration: f64) -> Result<Timing, TaskError> {
        let hold = duration - self.start - self.motion;
        if !(hold.is_finite() && hold >= 0.0) {
            return Err(TaskError::InvalidParameter(
                "duration must cover the rest and the motion of the reference",
            ));
        }
        Ok(Timing { hold, ..self })
    }

    fn validate(&self) -> Result<(), TaskError> {
        let ok = |x: f64, min_exclusive: bool| {
            x.is_finite() && if min_exclusive { x > 0.0 } else { x >= 0.0 }
        };
        if ok(self.start, false) && ok(self.motion, true) && ok(self.hold, false) {
            Ok(())
        } else {
            Err(TaskError::InvalidParameter(
                "timing: start and hold must be ≥ 0, motion > 0, all finite",
            ))
        }
    }

    fn profile(&self) -> MinJerk {
        MinJerk {
            start: self.start,
            duration: self.motion,
        }
    }
}

impl Default for Timing {
    fn default() -> Self {
        Timing::DEFAULT
    }
}

/// One task: everything a closed-loop run needs besides the controller.
#[derive(Clone, Debug)]
pub struct Task {
    robot: Robot,
    kind: TaskKind,
    environment: Environment,
    plant: PlantConfig,
    x0: RobotState<NV>,
    reference: TaskReference<NV>,
    timing: Timing,
    truth: TrueEnvironment,
}

/// A configuration with the base at the origin and the arm at `arm`.
fn configuration(arm: &[f64; 7]) -> SVector<f64, NV> {
    SVector::from_fn(|i, _| {
        if i < BASE_JOINTS {
            0.0
        } else {
            arm[i - BASE_JOINTS]
        }
    })
}

impl Task {
    /// The task `kind` in `environment` with `timing`, default plant settings.
    /// [`TaskError::WrongEnvironment`] for an environment of another task (carry: `None` or
    /// `Payload`; push: `None` (the base alone) or `Cube`; door: `Door`), [`TaskError::Plant`]
    /// for invalid environment parameters.
    pub fn new(
        kind: TaskKind,
        environment: Environment,
        timing: Timing,
    ) -> Result<Task, TaskError> {
        Self::with_plant(kind, environment, timing, PlantConfig::default())
    }

    /// [`Task::new`] with explicit plant settings (integration step, control period, noise,
    /// coupling, door geometry).
    pub fn with_plant(
        kind: TaskKind,
        environment: Environment,
        timing: Timing,
        plant: PlantConfig,
    ) -> Result<Task, TaskError> {
        Self::on_robot(Robot::MobileIiwa14, kind, environment, timing, plant)
    }

    /// [`Task::with_plant`] on `robot` (its postures, [`Robot`]); the mobile Panda has no door
    /// task ([`TaskError::InvalidParameter`]).
    pub fn on_robot(
        robot: Robot,
        kind: TaskKind,
        environment: Environment,
        timing: Timing,
        plant: PlantConfig,
    ) -> Result<Task, TaskError> {
        timing.validate()?;
        let fits = matches!(
            (kind, environment),
            (
                TaskKind::Carry,
                Environment::None | Environment::Payload { .. }
            ) | (TaskKind::Push, Environment::None | Environment::Cube { .. })
                | (TaskKind::Door, Environment::Door { .. })
        );
        if !fits {
            return Err(TaskError::WrongEnvironment { task: kind.name() });
        }
        let model = robot.model();
        let ee = model
            .frame_index("ee")
            .ok_or(TaskError::InvalidParameter("the robot has no `ee` frame"))?;
        let profile = timing.profile();
        let postures = robot.postures();
        let (q0, trajectory) = match kind {
            TaskKind::Carry => {
                let from = configuration(&postures.carry_from);
                let to = configuration(&postures.carry_to);
                (from, JointTrajectory::MinJerk { from, to, profile })
            }
            TaskKind::Push => {
                let from = configuration(&postures.push_arm);
                let mut to = from;
                to[0] += postures.push_distance;
                (from, JointTrajectory::MinJerk { from, to, profile })
            }
            TaskKind::Door => {
                let arm = postures.door_arm.ok_or(TaskError::InvalidParameter(
                    "the mobile Panda has no door task",
                ))?;
                let q0 = configuration(&arm);
                (q0, door_trajectory(model, &q0, ee, &plant, &timing)?)
            }
        };
        let x0 = RobotState {
            q: q0,
            v: SVector::zeros(),
        };
        let gravity = (-model.gravity[2]).max(0.0);
        let push_direction = [postures.push_distance.signum(), 0.0];
        let truth = true_environment(
            &environment,
            gravity,
            push_direction,
            &plant.door,
            DOOR_GOAL,
        );
        // The plant checks the environment's and its own parameters.
        Plant::with_config(model, environment, &x0, plant)?;
        Ok(Task {
            robot,
            kind,
            environment,
            plant,
            x0,
            reference: TaskReference::new(model, ee, trajectory),
            timing,
            truth,
        })
    }

    /// The robot.
    pub fn robot(&self) -> Robot {
        self.robot
    }

    /// Which task.
    pub fn kind(&self) -> TaskKind {
        self.kind
    }

    /// The true environment.
    pub fn environment(&self) -> &Environment {
        &self.environment
    }

    /// The plant settings.
    pub fn plant_config(&self) -> &PlantConfig {
        &self.plant
    }

    /// The initial robot state (at rest on the reference).
    pub fn initial_state(&self) -> &RobotState<NV> {
        &self.x0
    }

    /// The reference.
    pub fn reference(&self) -> &TaskReference<NV> {
        &self.reference
    }

    /// The reference's timing.
    pub fn timing(&self) -> &Timing {
        &self.timing
    }

    /// The length of a run (s).
    pub fn duration(&self) -> f64 {
        self.timing.duration()
    }

    /// The environment's SMD parameters at the end effector ([`truth`]).
    pub fn truth(&self) -> &TrueEnvironment {
        &self.truth
    }

    /// A fresh plant at the initial state in the true environment.
    pub fn plant(&self) -> Result<Plant<NV>, TaskError> {
        Ok(Plant::with_config(
            self.robot.model(),
            self.environment,
            &self.x0,
            self.plant,
        )?)
    }

    /// The task's error metric (see the [module](self) docs) for the plant's true state at its
    /// current time.
    pub fn error<P: PlantEngine<NV> + ?Sized>(&self, plant: &P) -> Result<f64, TaskError> {
        let t = plant.time();
        if let Some(e) = self.joint_error(t, plant.state()) {
            return Ok(e);
        }
        let angle = plant
            .door_angle()
            .ok_or(TaskError::WrongEnvironment { task: "door" })?;
        let (s, _, _) = self.timing.profile().sample(t);
        Ok((self.plant.door.initial_angle + DOOR_GOAL * s - angle).abs())
    }

    /// The error metric of carry and push (see the [module](self) docs) for the robot in
    /// `state` at time `t`, e.g. a measured one; `None` for the door, whose metric is the
    /// door's angle.
    pub fn joint_error(&self, t: f64, state: &RobotState<NV>) -> Option<f64> {
        let metric = match self.kind {
            TaskKind::Carry => TrackingMetric::ArmPosition,
            TaskKind::Push => TrackingMetric::BaseVelocity,
            TaskKind::Door => return None,
        };
        let desired = self.reference.trajectory().sample(t);
        Some(metric.error(&desired, &state.q, &state.v))
    }
}

/// The whole-body joint trajectory that carries the handle along the door's arc from its
/// initial angle θ₀ to θ₀ + [`DOOR_GOAL`] on the minimum-jerk profile, the gripper turning
/// with the leaf about the vertical. The hinge is where the plant puts it: the handle at the
/// end effector's initial position.
fn door_trajectory(
    model: &'static gmlmpc_core::multibody::Model<NV>,
    q0: &SVector<f64, NV>,
    ee: usize,
    plant: &PlantConfig,
    timing: &Timing,
) -> Result<JointTrajectory<NV>, TaskError> {
    let mut data = Box::new(gmlmpc_core::multibody::Data::<NV>::new());
    gmlmpc_core::algorithms::forward_kinematics(model, &mut data, q0);
    let start = gmlmpc_core::algorithms::frame_placement(model, &data, ee)?;
    let g = &plant.door;
    let r = g.handle_radius;
    let leaf = |theta: f64| {
        let (s, c) = (g.closed_direction + theta).sin_cos();
        Vector3::new(c, s, 0.0)
    };
    let hinge = start.translation - leaf(g.initial_angle) * r;
    let profile = timing.profile();
    let path = |t: f64| {
        let (s, ds, _) = profile.sample(t);
        let turn = DOOR_GOAL * s;
        let theta = g.initial_angle + turn;
        let d = leaf(theta);
        let tangent = Vector3::new(-d.y, d.x, 0.0);
        let placement = Se3::new(
            exp3(&Vector3::new(0.0, 0.0, turn)) * start.rotation,
            hinge + d * r,
        );
        let rate = DOOR_GOAL * ds;
        (
            placement,
            Motion::new(tangent * (r * rate), Vector3::new(0.0, 0.0, rate)),
        )
    };
    let samples = ik::track_path(model, ee, q0, path, DOOR_IK_STEP, timing.duration())?;
    Ok(JointTrajectory::Sampled {
        step: DOOR_IK_STEP,
        samples,
    })
}

#[cfg(test)]
mod tests;
