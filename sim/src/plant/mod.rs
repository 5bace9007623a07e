//! The plant: the mobile manipulator and the true environment behind its end effector, which
//! the controller does not know (`docs/architecture.md`; the paper's section III).
//!
//! # Integration
//!
//! Semi-implicit Euler (symplectic Euler for a separable Hamiltonian) at a fixed substep
//! `h ≤ dt` (1 ms by default):
//! `v ← v + h q̈(q, v, τ, f_ext)`, `q ← q + h v`, with `q̈` from the articulated-body algorithm
//! ([`aba_fext`]), and the same scheme for the cube and the door. Chosen over RK4 because
//! (i) the friction of the cube and the door is the set-valued Coulomb law, integrated
//! implicitly inside the step (exact stiction with no regularising velocity); a non-smooth
//! right-hand side takes RK4's order away, and a stiff regularisation would need a far
//! smaller step; (ii) on the conservative parts its energy error is first order in `h` and
//! small at 1 kHz (the energy tests measure it and check that it halves with `h`), with no
//! artificial damping; (iii) one ABA per substep instead of four. The default hold of
//! 1/150 s is 7 substeps of 0.95 ms. The stiff coupling spring is inside its stability region at 1 kHz (see
//! [`Coupling`]).
//!
//! # Zero-order hold
//!
//! [`Plant::step`] holds one torque command for a duration, split into equal substeps no
//! longer than [`PlantConfig::dt`]; [`Plant::hold`] does so for one control period
//! (1/150 s by default). The command is clamped to each joint's effort limit first (a limit
//! ≤ 0 in the model means none).
//!
//! # Coupling to the environment
//!
//! The environment acts on the robot through a force `f` (world axes) at the origin of the
//! `ee` frame — the payload instead enters the plant-side model as extra inertia of the
//! end-effector body (exact; see [`Environment::Payload`]). The algorithms take external
//! forces per joint in the joint's LOCAL frame, so with `oMj` the world placement of the
//! joint `j` carrying `ee` and `p` the `ee` origin in the world, the plant passes
//! `fext[j] = oMj⁻¹ · (f, p × f)`: the world-origin spatial force `(f, p × f)` moved into the
//! joint frame (`Se3::act_inv_force`), every other `fext` zero. The equal and opposite force
//! `−f` acts on the cube's grasp point or the door's handle.
//!
//! # Example
//!
//! ```
//! use gmlmpc_core::robots::MOBILE_IIWA14;
//! use gmlmpc_sim::plant::{Environment, Plant, RobotState};
//! use nalgebra::SVector;
//!
//! let x0 = RobotState { q: SVector::from([0.0, 0.0, 0.0, 0.0, 0.5, 0.0, -1.2, 0.0, 0.8, 0.0]),
//!                       v: SVector::zeros() };
//! let env = Environment::Door { mass: 5.0, damping: 2.5, stiffness: 12.0, mu: 0.0 };
//! let mut plant = Plant::new(&MOBILE_IIWA14, env, &x0)?;
//! let tau = plant.gravity_torque()?; // hold the arm against gravity
//! for _ in 0..15 {
//!     plant.hold(&tau)?;             // one 150 Hz control period at 1 kHz
//! }
//! let y = plant.measure();           // what the controller sees
//! assert!((plant.time() - 0.1).abs() < 1e-12 && y.q.iter().all(|x| x.is_finite()));
//! assert!(plant.door_angle().unwrap().abs() < 0.01);
//! # Ok::<(), gmlmpc_sim::plant::PlantError>(())
//! ```

mod config;
mod cube;
mod door;
mod engine;
mod error;
mod friction;
mod mismatch;
mod payload;
mod rng;
pub(crate) mod sensor;
#[cfg(test)]
mod tests;

pub use config::{Coupling, DoorGeometry, Environment, PlantConfig, SensorNoise};
pub use cube::CUBE_EDGE;
pub use door::{DOOR_HEIGHT, DOOR_THICKNESS, DOOR_WIDTH};
pub use engine::{Engine, PlantEngine};
pub use error::PlantError;
pub use friction::JointFriction;
pub use mismatch::InertialMismatch;
pub use payload::PAYLOAD_EDGE;
pub use rng::SplitMix64;

use gmlmpc_core::algorithms::{
    ReferenceFrame, aba_fext, compute_minverse, crba, forward_kinematics, forward_kinematics_acc,
    frame_placement, frame_velocity, generalized_gravity,
};
use gmlmpc_core::multibody::{Data, Model};
use gmlmpc_core::spatial::Force;
use nalgebra::{SVector, Vector2, Vector3};

pub(crate) use cube::Cube;
pub(crate) use door::Door;
use sensor::Sensor;

/// Most substeps one [`Plant::step`] takes (a longer hold is refused, not run for hours).
const MAX_SUBSTEPS: f64 = 1.0e9;

/// The robot's joint positions and velocities.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RobotState<const NV: usize> {
    /// Joint positions (rad or m), URDF order, base first.
    pub q: SVector<f64, NV>,
    /// Joint velocities (rad/s or m/s).
    pub v: SVector<f64, NV>,
}

/// What the robot's sensors report (see [`SensorNoise`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Measurement<const NV: usize> {
    /// Simulated time of the measurement (s).
    pub time: f64,
    /// Measured joint positions.
    pub q: SVector<f64, NV>,
    /// Measured joint velocities.
    pub v: SVector<f64, NV>,
}

/// Mechanical energy of the plant (J), potential energies relative to the world origin and
/// the environment's rest state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Energy {
    /// `½ vᵀ M(q) v` of the robot (payload included).
    pub robot_kinetic: f64,
    /// `−Σ m_i gᵀ c_i` over the robot's bodies (payload included).
    pub robot_potential: f64,
    /// Kinetic energy of the cube or the door, the door's hinge spring and the coupling spring.
    pub environment: f64,
}

impl Energy {
    /// The total.
    pub fn total(&self) -> f64 {
        self.robot_kinetic + self.robot_potential + self.environment
    }
}

/// The external force of the algorithms' convention (spatial force on joint `j`'s body, in
/// its LOCAL frame) for a force `f` in world axes applied at the world point `p`:
/// `oMj⁻¹ · (f, p × f)`. Needs the joint placements `data.omi` at the current `q`.
fn point_force_in_joint<const NV: usize>(
    data: &Data<NV>,
    j: usize,
    p: &Vector3<f64>,
    f: &Vector3<f64>,
) -> Force {
    data.omi[j].act_inv_force(&Force::new(*f, p.cross(f)))
}

/// Checks what every engine's plant checks of its setup (the model, its `ee` frame, the
/// settings, the environment, a finite initial state) and returns the index of the `ee` frame.
pub(crate) fn validate_setup<const NV: usize>(
    model: &Model<NV>,
    environment: &Environment,
    x0: &RobotState<NV>,
    config: &PlantConfig,
) -> Result<usize, PlantError> {
    model.validate().map_err(PlantError::Model)?;
    config.validate()?;
    environment.validate()?;
    if !(x0.q.iter().chain(x0.v.iter()).all(|x| x.is_finite())) {
        return Err(PlantError::NonFiniteState);
    }
    model.frame_index("ee").ok_or(PlantError::NoEndEffector)
}

/// The number of equal substeps no longer than `dt` of a hold of `tau_cmd` for `duration`
/// (0 for a zero duration), after checking both: a non-finite command, a negative or
/// non-finite duration, or more than 10⁹ substeps are refused.
pub(crate) fn hold_substeps<const NV: usize>(
    tau_cmd: &SVector<f64, NV>,
    duration: f64,
    dt: f64,
) -> Result<usize, PlantError> {
    if let Some(joint) = tau_cmd.iter().position(|t| !t.is_finite()) {
        return Err(PlantError::NonFiniteCommand { joint });
    }
    if !(duration.is_finite() && duration >= 0.0) {
        return Err(PlantError::InvalidDuration);
    }
    let substeps = (duration / dt - 1e-9).ceil().max(0.0);
    if substeps > MAX_SUBSTEPS {
        return Err(PlantError::InvalidDuration);
    }
    Ok(substeps as usize)
}

/// `tau` clamped to each joint's effort limit of `model` (a limit ≤ 0 means none).
pub(crate) fn clamp_to_effort<const NV: usize>(
    model: &Model<NV>,
    tau: &SVector<f64, NV>,
) -> SVector<f64, NV> {
    SVector::from_fn(|i, _| {
        let e = model.joints[i].limits.effort;
        if e > 0.0 { tau[i].clamp(-e, e) } else { tau[i] }
    })
}

/// Whether the robot's state and the environment's are finite, their speeds within
/// `max_speed` (rad/s or m/s).
pub(crate) fn is_sane<const NV: usize>(
    state: &RobotState<NV>,
    world: &World,
    max_speed: f64,
) -> bool {
    let speed = |x: &f64| x.is_finite() && x.abs() <= max_speed;
    let robot = state.q.iter().all(|x| x.is_finite()) && state.v.iter().all(speed);
    let world = match world {
        World::Free => true,
        World::Cube(c) => c.position.iter().all(|x| x.is_finite()) && c.velocity.iter().all(speed),
        World::Door(d, _) => d.angle.is_finite() && speed(&d.rate),
    };
    robot && world
}

/// What `sensor` (exact without one) reports of the true `state` at `time`.
pub(crate) fn measurement<const NV: usize>(
    sensor: &mut Option<Sensor>,
    state: &RobotState<NV>,
    time: f64,
) -> Measurement<NV> {
    let (q, v) = match sensor {
        Some(s) => s.measure(&state.q, &state.v),
        None => (state.q, state.v),
    };
    Measurement { time, q, v }
}

/// The true environment's state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum World {
    /// Nothing coupled (free motion or a payload, which lives in the model).
    Free,
    Cube(Cube),
    /// The door and whether the end effector holds it.
    Door(Door, bool),
}

impl World {
    /// Centre position (m) and velocity (m/s) of the cube, with a cube.
    pub(crate) fn cube_state(&self) -> Option<([f64; 2], [f64; 2])> {
        match self {
            World::Cube(c) => Some((c.position.into(), c.velocity.into())),
            _ => None,
        }
    }

    /// The door, with a door.
    pub(crate) fn door(&self) -> Option<&Door> {
        match self {
            World::Door(d, _) => Some(d),
            _ => None,
        }
    }

    /// The environment at rest, placed from the end effector's initial (x, y) `grasp` so that
    /// the coupling spring starts at rest (see [`PlantConfig::cube_offset`],
    /// [`DoorGeometry`]); `gravity` (m/s², ≥ 0) loads the door's floor friction.
    pub(crate) fn initial(
        environment: &Environment,
        config: &PlantConfig,
        grasp: Vector2<f64>,
        gravity: f64,
    ) -> World {
        match *environment {
            Environment::None | Environment::Payload { .. } => World::Free,
            Environment::Cube { mass, mu } => {
                let offset = Vector2::from(config.cube_offset);
                World::Cube(Cube {
                    mass,
                    mu,
                    position: grasp + offset,
                    velocity: Vector2::zeros(),
                    grasp: -offset,
                })
            }
            Environment::Door {
                mass,
                damping,
                stiffness,
                mu,
            } => {
                let g = &config.door;
                let (s, c) = (g.closed_direction + g.initial_angle).sin_cos();
                let door = Door {
                    inertia: Door::hinge_inertia(mass),
                    damping,
                    stiffness,
                    friction_torque: mu * mass * gravity * DOOR_WIDTH / 2.0,
                    hinge: grasp - Vector2::new(c, s) * g.handle_radius,
                    closed_direction: g.closed_direction,
                    handle_radius: g.handle_radius,
                    angle: g.initial_angle,
                    rate: 0.0,
                };
                World::Door(door, g.held)
            }
        }
    }
}

/// The simulated robot and its environment (see the [module](self) documentation).
#[derive(Clone, Debug)]
pub struct Plant<const NV: usize> {
    /// Plant-side model: the robot plus the payload, if any.
    model: Model<NV>,
    data: Box<Data<NV>>,
    config: PlantConfig,
    environment: Environment,
    ee: usize,
    gravity: f64,
    state: RobotState<NV>,
    world: World,
    time: f64,
    fext: [Force; NV],
    wrench: Force,
    applied: SVector<f64, NV>,
    sensor: Option<Sensor>,
}

impl<const NV: usize> Plant<NV> {
    /// A plant of `model` (which must have an `ee` frame) in `environment`, starting at `x0`,
    /// with the default [`PlantConfig`].
    pub fn new(
        model: &Model<NV>,
        environment: Environment,
        x0: &RobotState<NV>,
    ) -> Result<Self, PlantError> {
        Self::with_config(model, environment, x0, PlantConfig::default())
    }

    /// A plant with explicit settings. The cube or door is placed from the end effector's
    /// initial position (see [`PlantConfig::cube_offset`], [`DoorGeometry`]), so the coupling
    /// spring starts at rest.
    pub fn with_config(
        model: &Model<NV>,
        environment: Environment,
        x0: &RobotState<NV>,
        config: PlantConfig,
    ) -> Result<Self, PlantError> {
        let ee = validate_setup(model, &environment, x0, &config)?;
        let robot = match &config.mismatch {
            Some(m) => m.apply(model),
            None => *model,
        };
        let model = match environment {
            Environment::Payload { mass } if mass > 0.0 => payload::with_payload(&robot, ee, mass),
            _ => robot,
        };
        let gravity = (-model.gravity[2]).max(0.0);
        let mut data = Box::new(Data::new());
        forward_kinematics(&model, &mut data, &x0.q);
        let p = frame_placement(&model, &data, ee)?.translation;
        let world = World::initial(&environment, &config, Vector2::new(p.x, p.y), gravity);
        Ok(Plant {
            model,
            data,
            config,
            environment,
            ee,
            gravity,
            state: *x0,
            world,
            time: 0.0,
            fext: [Force::ZERO; NV],
            wrench: Force::ZERO,
            applied: SVector::zeros(),
            sensor: config.noise.map(Sensor::new),
        })
    }

    /// Holds `tau_cmd` (clamped to the effort limits) for `duration` seconds, in equal
    /// substeps no longer than [`PlantConfig::dt`] (at most 10⁹ of them). On `Err` the state is
    /// the one before the call.
    pub fn step(&mut self, tau_cmd: &SVector<f64, NV>, duration: f64) -> Result<(), PlantError> {
        let n = hold_substeps(tau_cmd, duration, self.config.dt)?;
        let tau = clamp_to_effort(&self.model, tau_cmd);
        if n == 0 {
            return Ok(());
        }
        let h = duration / n as f64;
        let saved = (self.state, self.world, self.time, self.wrench, self.applied);
        self.applied = tau;
        for k in 1..=n {
            if let Err(e) = self.substep(&tau, h) {
                (self.state, self.world, self.time, self.wrench, self.applied) = saved;
                return Err(e);
            }
            // Count the time by substeps, not by sums of `h`, to keep it exact over long runs.
            self.time = saved.2 + h * k as f64;
            if !self.is_sane() {
                let time = self.time;
                (self.state, self.world, self.time, self.wrench, self.applied) = saved;
                return Err(PlantError::Diverged { time });
            }
        }
        Ok(())
    }

    /// Holds `tau_cmd` for one control period ([`PlantConfig::control_period`]).
    pub fn hold(&mut self, tau_cmd: &SVector<f64, NV>) -> Result<(), PlantError> {
        self.step(tau_cmd, self.config.control_period)
    }

    /// One semi-implicit Euler substep of the robot and its environment.
    fn substep(&mut self, tau: &SVector<f64, NV>, h: f64) -> Result<(), PlantError> {
        let RobotState { q, v } = self.state;
        forward_kinematics_acc(&self.model, &mut self.data, &q, &v, &SVector::zeros());
        let p = frame_placement(&self.model, &self.data, self.ee)?.translation;
        let pv = frame_velocity(
            &self.model,
            &self.data,
            self.ee,
            ReferenceFrame::LocalWorldAligned,
        )?
        .linear;
        let f = self.coupling_force(&p, &pv);
        let j = self.model.frames[self.ee].joint;
        self.fext[j] = point_force_in_joint(&self.data, j, &p, &f);
        self.wrench = Force::new(f, Vector3::zeros());
        let mut ddq = *aba_fext(&self.model, &mut self.data, &q, &v, tau, &self.fext);
        if let Some(friction) = self.config.friction {
            ddq += self.friction_acceleration(&friction, &q, &(v + ddq * h), h)?;
        }
        let v = v + ddq * h;
        self.state = RobotState { q: q + v * h, v };
        let reaction = -Vector2::new(f.x, f.y);
        match &mut self.world {
            World::Free => {}
            World::Cube(cube) => cube.step(reaction, self.gravity, h),
            World::Door(door, _) => door.step(reaction, h),
        }
        Ok(())
    }

    /// `M⁻¹ τ_f`, the acceleration of the joints' friction torques over a substep of `h` that
    /// reaches `v_free` without them (see [`JointFriction`]'s module).
    fn friction_acceleration(
        &mut self,
        friction: &JointFriction,
        q: &SVector<f64, NV>,
        v_free: &SVector<f64, NV>,
        h: f64,
    ) -> Result<SVector<f64, NV>, PlantError> {
        let effort =
            SVector::<f64, NV>::from_fn(|i, _| self.model.joints[i].limits.effort.max(0.0));
        let minv = compute_minverse(&self.model, &mut self.data, q)?;
        let d = SVector::<f64, NV>::from_fn(|i, _| h * minv[(i, i)]);
        let tau_f = friction::implicit_torques(
            v_free,
            &d,
            &(effort * friction.coulomb),
            &(effort * friction.viscous),
        );
        Ok(minv * tau_f)
    }

    /// The force of the environment on the end effector (world axes) for an end effector at
    /// `p` moving at `pv`.
    fn coupling_force(&self, p: &Vector3<f64>, pv: &Vector3<f64>) -> Vector3<f64> {
        let (a, va) = match &self.world {
            World::Cube(cube) => cube.anchor(),
            World::Door(door, true) => door.anchor(),
            World::Free | World::Door(_, false) => return Vector3::zeros(),
        };
        self.config.coupling.force(p, pv, a, va)
    }

    /// Finite and within the divergence bound.
    fn is_sane(&self) -> bool {
        is_sane(&self.state, &self.world, self.config.max_speed)
    }

    /// The measured joint state: the true one with the configured noise and quantisation.
    pub fn measure(&mut self) -> Measurement<NV> {
        measurement(&mut self.sensor, &self.state, self.time)
    }

    /// Simulated time (s).
    pub fn time(&self) -> f64 {
        self.time
    }

    /// The true robot state.
    pub fn state(&self) -> &RobotState<NV> {
        &self.state
    }

    /// The environment being simulated.
    pub fn environment(&self) -> &Environment {
        &self.environment
    }

    /// The settings.
    pub fn config(&self) -> &PlantConfig {
        &self.config
    }

    /// The plant-side model (the robot plus the payload, if any): the truth, not for the
    /// controller.
    pub fn model(&self) -> &Model<NV> {
        &self.model
    }

    /// The torque applied during the last step (the command after clamping).
    pub fn applied_torque(&self) -> &SVector<f64, NV> {
        &self.applied
    }

    /// The wrench the environment applied to the end effector in the last substep, at the
    /// `ee` origin in world axes (LOCAL_WORLD_ALIGNED; linear force first, then the moment,
    /// which is zero for a point contact). Zero for free motion and a payload.
    pub fn contact_wrench(&self) -> &Force {
        &self.wrench
    }

    /// Centre position (m) and velocity (m/s) of the cube on the floor, with a cube.
    pub fn cube_state(&self) -> Option<([f64; 2], [f64; 2])> {
        self.world.cube_state()
    }

    /// Door opening angle θ (rad), with a door.
    pub fn door_angle(&self) -> Option<f64> {
        self.world.door().map(|d| d.angle)
    }

    /// Door opening rate θ̇ (rad/s), with a door.
    pub fn door_rate(&self) -> Option<f64> {
        self.world.door().map(|d| d.rate)
    }

    /// The generalized gravity `g(q)` of the plant-side model at the current state: the torque
    /// that holds the robot (with its payload) still in free space.
    pub fn gravity_torque(&mut self) -> Result<SVector<f64, NV>, PlantError> {
        Ok(*generalized_gravity(
            &self.model,
            &mut self.data,
            &self.state.q,
        ))
    }

    /// Mechanical energy of the robot and its environment, for checks: with no damping,
    /// friction or torque it is conserved by the true dynamics.
    pub fn energy(&mut self) -> Result<Energy, PlantError> {
        let RobotState { q, v } = self.state;
        let kinetic = 0.5 * v.dot(&(crba(&self.model, &mut self.data, &q) * v));
        forward_kinematics(&self.model, &mut self.data, &q);
        let g = Vector3::from(self.model.gravity);
        let potential: f64 = (0..NV)
            .map(|i| {
                let b = &self.model.joints[i].inertia;
                let c = self.data.omi[i].act_point(&Vector3::from(b.com));
                -b.mass * g.dot(&c)
            })
            .sum();
        let p = frame_placement(&self.model, &self.data, self.ee)?.translation;
        let spring = |a: Vector2<f64>| {
            0.5 * self.config.coupling.stiffness * (Vector2::new(p.x, p.y) - a).norm_squared()
        };
        let environment = match &self.world {
            World::Free => 0.0,
            World::Cube(c) => c.energy() + spring(c.anchor().0),
            World::Door(d, true) => d.energy() + spring(d.anchor().0),
            World::Door(d, false) => d.energy(),
        };
        Ok(Energy {
            robot_kinetic: kinetic,
            robot_potential: potential,
            environment,
        })
    }
}
