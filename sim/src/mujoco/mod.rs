//! The MuJoCo plant (cargo feature `mujoco`): the same robot and environments as the built-in
//! [`Plant`](crate::plant::Plant), integrated by MuJoCo 3.17.0 behind the same
//! [`PlantEngine`] contract, so that every closed loop and experiment runs on either engine
//! (`--engine mujoco`; linking: `scripts/mujoco-env`, docs/mujoco.md).
//!
//! # The model
//!
//! The MJCF is written at run time ([`MujocoPlant::mjcf`]) from the project's
//! [`Model`](gmlmpc_core::multibody::Model), the table baked from the robot's URDF that the
//! built-in plant and the controller use: one body per joint at the joint's placement in its
//! parent's frame, the joint (`hinge` or `slide`) on the joint's axis with its position
//! `range` (`limited`), an `inertial` with the body's mass, centre of mass and full inertia, the
//! `ee` site at the `ee` frame, and one `motor` per joint (gear 1, `ctrlrange` ± the effort
//! limit). The robot has no geoms, so its links collide with nothing (the built-in plant has no
//! contacts either). A plant profile's imperfections in the plant are written into the model
//! too: the inertial mismatch ([`PlantConfig::mismatch`]) perturbs the table before it is
//! written, as the built-in plant perturbs its own, and the joint friction
//! ([`PlantConfig::friction`]) is each joint's `frictionloss` (the Coulomb torque, its
//! constraint's time constant two steps) and `damping` (the viscous coefficient). The environments, placed from the end effector's initial position exactly
//! as the built-in plant places them ([`PlantConfig::cube_offset`],
//! [`DoorGeometry`](crate::plant::DoorGeometry)):
//!
//! - carry: a 0.1 m box of the payload's mass, a body welded (no joint) to the end effector's
//!   body at the `ee` frame, one face on the flange, not colliding;
//! - push: a 1 m box with a free joint on a floor plane, both geoms with MuJoCo's friction μ
//!   and `condim="3"` (MuJoCo's soft contacts and elliptic friction cone); the grasp point at
//!   the middle of its near face, at the end effector's initial height;
//! - door: a 0.1 × 1.0 × 2.2 m box leaf (not colliding) on a `hinge` about z with MuJoCo's own
//!   `damping` (b), `stiffness` (κ) with `springref="0"` (the closed door) and `frictionloss`
//!   `μ m g W / 2` for the floor friction (the built-in plant's Coulomb torque); the handle
//!   at the handle radius along the leaf.
//!
//! # The coupling
//!
//! The cube's grasp point and the door's handle are held at the end effector by the same
//! horizontal spring–damper as on the built-in plant ([`Coupling`](crate::plant::Coupling)),
//! evaluated on MuJoCo's site positions and velocities at the start of each step and applied
//! by `mj_applyFT` (to the end-effector body at the `ee` site, and its opposite to the
//! environment's body at the anchor site) through `qfrc_applied`. Not an equality weld: a
//! weld's force comes from MuJoCo's constraint impedance (`solref`, `solimp`), a coupling
//! other than the built-in plant's, which would confound a comparison of the two engines;
//! the spring–damper also makes the contact wrench known exactly.
//!
//! # Integration and solver
//!
//! `integrator="Euler"`: MuJoCo's semi-implicit Euler (`v ← v + h q̈`, `q ← q + h v`, joint
//! damping implicit), the built-in plant's scheme. A [`PlantEngine::step`] holds the torque
//! in `n` equal substeps `h = duration / n ≤ PlantConfig::dt` (1 ms by default), as the built-in
//! plant does: MuJoCo's `timestep` is set to `h` for the hold, and each substep is
//! `mj_step1`, the coupling force, `mj_step2`. Constraints (contacts, friction loss, joint
//! limits): the `Newton` solver, at most 100 iterations, tolerance 1e-10, the elliptic
//! friction cone, MuJoCo's default `solref`/`solimp`. A step diverges when MuJoCo flags an
//! unstable position, velocity or acceleration (it would reset the state) or a speed exceeds
//! [`PlantConfig::max_speed`]; the step is then rolled back, as on the built-in plant.
//!
//! # Where the engines differ
//!
//! Free motion and gravity are the same rigid-body dynamics and the same scheme. MuJoCo
//! enforces the joint ranges (soft limits), the built-in plant does not. The cube's floor
//! contact, the door's friction loss and the joints' Coulomb friction are MuJoCo's soft
//! constraints (a small creep below the breakaway force), the built-in plant's are the exact
//! set-valued Coulomb law; MuJoCo's cube
//! has all six degrees of freedom (it may yaw or tip), the built-in one slides in the plane.

mod mjcf;
#[cfg(test)]
mod tests;

use std::sync::{Mutex, Once};

use gmlmpc_core::algorithms::{forward_kinematics, frame_placement};
use gmlmpc_core::multibody::{Data, Model};
use gmlmpc_core::spatial::Force;
use mujoco_rs::prelude::{MjData, MjModel};
use mujoco_rs::wrappers::mj_model::MjtObjBase;
use nalgebra::{SVector, Vector2, Vector3};

use crate::plant::sensor::Sensor;
use crate::plant::{
    Environment, Measurement, PlantConfig, PlantEngine, PlantError, RobotState, World,
    clamp_to_effort, hold_substeps, is_sane, measurement, validate_setup,
};

/// MuJoCo's warnings of an unstable simulation (it resets the state after them).
const UNSTABLE: [mujoco_rs::mujoco_c::mjtWarning; 3] = [
    mujoco_rs::mujoco_c::mjtWarning::mjWARN_BADQPOS,
    mujoco_rs::mujoco_c::mjtWarning::mjWARN_BADQVEL,
    mujoco_rs::mujoco_c::mjtWarning::mjWARN_BADQACC,
];

/// Serialises MuJoCo's XML parser and compiler across threads.
static COMPILER: Mutex<()> = Mutex::new(());

/// Routes MuJoCo's messages to the `log` crate (instead of the console and a log file in the
/// working directory), once, before the first model is compiled.
fn route_messages() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        // SAFETY: `install_logging_hook` must not run while another thread uses MuJoCo. Every
        // use of MuJoCo in this crate goes through `MujocoPlant::with_config`, which calls this
        // first; `Once` blocks every other caller until the hook is installed.
        #[allow(unsafe_code)]
        unsafe {
            mujoco_rs::prelude::install_logging_hook()
        };
    });
}

/// MuJoCo's indices of what the plant reads and pushes.
#[derive(Clone, Copy, Debug)]
struct Ids {
    /// The `ee` site and the body carrying it.
    ee: (usize, usize),
    /// The anchor site and its body, with a cube or a held door.
    anchor: Option<(usize, usize)>,
    /// The address in `qpos` and `qvel` of the cube's free joint or the door's hinge.
    object: Option<(usize, usize)>,
}

/// What a rolled-back step restores.
#[derive(Clone, Debug)]
struct Snapshot<const NV: usize> {
    qpos: Vec<f64>,
    qvel: Vec<f64>,
    warmstart: Vec<f64>,
    time: f64,
    state: RobotState<NV>,
    world: World,
    wrench: Force,
    applied: SVector<f64, NV>,
}

/// The robot and its environment on MuJoCo (see the [module](self) documentation).
pub struct MujocoPlant<const NV: usize> {
    data: MjData<Box<MjModel>>,
    mjcf: String,
    robot: Model<NV>,
    environment: Environment,
    config: PlantConfig,
    ids: Ids,
    state: RobotState<NV>,
    world: World,
    wrench: Force,
    applied: SVector<f64, NV>,
    sensor: Option<Sensor>,
    qfrc: Vec<f64>,
}

impl<const NV: usize> MujocoPlant<NV> {
    /// A MuJoCo plant of `model` (which must have an `ee` frame, its joints in depth-first
    /// order) in `environment`, starting at `x0`, with `config`: the same setup as
    /// [`Plant::with_config`](crate::plant::Plant::with_config).
    pub fn with_config(
        model: &Model<NV>,
        environment: Environment,
        x0: &RobotState<NV>,
        config: PlantConfig,
    ) -> Result<Self, PlantError> {
        let ee = validate_setup(model, &environment, x0, &config)?;
        let robot = config.mismatch.map_or(*model, |m| m.apply(model));
        let model = &robot;
        let mut fk = Box::new(Data::new());
        forward_kinematics(model, &mut fk, &x0.q);
        let p = frame_placement(model, &fk, ee)?.translation;
        let gravity = (-model.gravity[2]).max(0.0);
        let world = World::initial(&environment, &config, Vector2::new(p.x, p.y), gravity);
        let mjcf = mjcf::write(&mjcf::Scene {
            model,
            ee,
            environment: &environment,
            world: &world,
            grasp_height: p.z,
            timestep: config.dt,
            friction: config.friction,
        });
        route_messages();
        let compiled = {
            let _lock = COMPILER.lock().unwrap_or_else(|e| e.into_inner());
            MjModel::from_xml_string(&mjcf)
        };
        let mj = compiled.map_err(|e| {
            log::error!("MuJoCo refused the generated MJCF: {e}");
            PlantError::Engine("MuJoCo refused the generated model")
        })?;
        let ids = Ids::of(&mj, model, &world)?;
        let mut data = MjData::new(Box::new(mj));
        data.qpos_mut()[..NV].copy_from_slice(x0.q.as_slice());
        data.qvel_mut()[..NV].copy_from_slice(x0.v.as_slice());
        if let (World::Door(door, _), Some((q, _))) = (&world, ids.object) {
            data.qpos_mut()[q] = door.angle;
        }
        let nv = data.qvel().len();
        let mut plant = MujocoPlant {
            data,
            mjcf,
            robot: *model,
            environment,
            config,
            ids,
            state: *x0,
            world,
            wrench: Force::ZERO,
            applied: SVector::zeros(),
            sensor: config.noise.map(Sensor::new),
            qfrc: vec![0.0; nv],
        };
        plant.read_state();
        Ok(plant)
    }

    /// The MJCF MuJoCo compiled.
    pub fn mjcf(&self) -> &str {
        &self.mjcf
    }

    /// MuJoCo's model and data, for checks and inspection.
    pub fn mujoco(&self) -> &MjData<Box<MjModel>> {
        &self.data
    }

    /// Sum of MuJoCo's warnings of an unstable simulation so far.
    fn unstable_warnings(&self) -> i32 {
        let w = self.data.warning();
        UNSTABLE.iter().map(|&k| w[k as usize].number).sum()
    }

    /// The robot's state and the environment's from MuJoCo's `qpos` and `qvel`.
    fn read_state(&mut self) {
        let (qpos, qvel) = (self.data.qpos(), self.data.qvel());
        self.state = RobotState {
            q: SVector::from_column_slice(&qpos[..NV]),
            v: SVector::from_column_slice(&qvel[..NV]),
        };
        let Some((q, v)) = self.ids.object else {
            return;
        };
        match &mut self.world {
            World::Cube(cube) => {
                cube.position = Vector2::new(qpos[q], qpos[q + 1]);
                cube.velocity = Vector2::new(qvel[v], qvel[v + 1]);
            }
            World::Door(door, _) => {
                door.angle = qpos[q];
                door.rate = qvel[v];
            }
            World::Free => {}
        }
    }

    /// Position and velocity (world axes) of a site, after `mj_step1`.
    fn site_motion(&self, site: usize) -> (Vector3<f64>, Vector3<f64>) {
        let p = Vector3::from(self.data.site_xpos()[site]);
        let v = self
            .data
            .object_velocity(MjtObjBase::mjOBJ_SITE, site, false);
        (p, Vector3::new(v[3], v[4], v[5]))
    }

    /// One substep: MuJoCo's position and velocity stages, the coupling force pushed into
    /// `qfrc_applied`, then its acceleration stage and semi-implicit Euler.
    fn substep(&mut self) -> Result<(), PlantError> {
        self.data.step1();
        self.qfrc.iter_mut().for_each(|x| *x = 0.0);
        let mut f = Vector3::zeros();
        if let Some((site, body)) = self.ids.anchor {
            let (p, pv) = self.site_motion(self.ids.ee.0);
            let (a, va) = self.site_motion(site);
            f = self.config.coupling.force(
                &p,
                &pv,
                Vector2::new(a.x, a.y),
                Vector2::new(va.x, va.y),
            );
            let zero = [0.0; 3];
            let fail = |_| PlantError::Engine("mj_applyFT refused a body");
            self.data
                .apply_ft(&f.into(), &zero, &p.into(), self.ids.ee.1, &mut self.qfrc)
                .map_err(fail)?;
            self.data
                .apply_ft(&(-f).into(), &zero, &a.into(), body, &mut self.qfrc)
                .map_err(fail)?;
        }
        self.wrench = Force::new(f, Vector3::zeros());
        self.data.qfrc_applied_mut().copy_from_slice(&self.qfrc);
        self.data.step2();
        Ok(())
    }

    fn snapshot(&self) -> Snapshot<NV> {
        Snapshot {
            qpos: self.data.qpos().to_vec(),
            qvel: self.data.qvel().to_vec(),
            warmstart: self.data.qacc_warmstart().to_vec(),
            time: self.data.time(),
            state: self.state,
            world: self.world,
            wrench: self.wrench,
            applied: self.applied,
        }
    }

    fn restore(&mut self, s: Snapshot<NV>) {
        self.data.qpos_mut().copy_from_slice(&s.qpos);
        self.data.qvel_mut().copy_from_slice(&s.qvel);
        self.data.qacc_warmstart_mut().copy_from_slice(&s.warmstart);
        self.data.set_time(s.time);
        (self.state, self.world, self.wrench, self.applied) =
            (s.state, s.world, s.wrench, s.applied);
    }
}

impl Ids {
    /// The indices in MuJoCo's model `mj` of the MJCF written for `robot` and `world`;
    /// [`PlantError::Engine`] when the robot's joints are not MuJoCo's first, in order.
    fn of<const NV: usize>(
        mj: &MjModel,
        robot: &Model<NV>,
        world: &World,
    ) -> Result<Ids, PlantError> {
        let (qadr, dadr) = (mj.jnt_qposadr(), mj.jnt_dofadr());
        let in_order = robot.joints.iter().enumerate().all(|(i, j)| {
            mj.name_to_id(MjtObjBase::mjOBJ_JOINT, j.name)
                .is_some_and(|id| qadr[id] as usize == i && dadr[id] as usize == i)
        });
        if !in_order {
            return Err(PlantError::Engine(
                "the robot's joints are not in depth-first order",
            ));
        }
        let missing = PlantError::Engine("the generated model lacks a named element");
        let site = |name| mj.name_to_id(MjtObjBase::mjOBJ_SITE, name).ok_or(missing);
        let ee = site(mjcf::EE_SITE)?;
        let body_of = |s: usize| mj.site_bodyid()[s] as usize;
        let joint = |name| {
            mj.name_to_id(MjtObjBase::mjOBJ_JOINT, name)
                .map(|id| (qadr[id] as usize, dadr[id] as usize))
                .ok_or(missing)
        };
        let (anchor, object) = match world {
            World::Free => (None, None),
            World::Cube(_) => (Some(site(mjcf::ANCHOR_SITE)?), Some(joint(mjcf::CUBE)?)),
            World::Door(_, held) => {
                let anchor = if *held {
                    Some(site(mjcf::ANCHOR_SITE)?)
                } else {
                    None
                };
                (anchor, Some(joint(mjcf::DOOR)?))
            }
        };
        Ok(Ids {
            ee: (ee, body_of(ee)),
            anchor: anchor.map(|s| (s, body_of(s))),
            object,
        })
    }
}

impl<const NV: usize> PlantEngine<NV> for MujocoPlant<NV> {
    fn step(&mut self, tau_cmd: &SVector<f64, NV>, duration: f64) -> Result<(), PlantError> {
        let n = hold_substeps(tau_cmd, duration, self.config.dt)?;
        let tau = clamp_to_effort(&self.robot, tau_cmd);
        if n == 0 {
            return Ok(());
        }
        let h = duration / n as f64;
        let saved = self.snapshot();
        let warnings = self.unstable_warnings();
        self.data.model_opt_mut().timestep = h;
        self.data.ctrl_mut().copy_from_slice(tau.as_slice());
        self.applied = tau;
        for k in 1..=n {
            if let Err(e) = self.substep() {
                self.restore(saved);
                return Err(e);
            }
            // Count the time by substeps, as the built-in plant does.
            let time = saved.time + h * k as f64;
            self.data.set_time(time);
            self.read_state();
            if self.unstable_warnings() != warnings
                || !is_sane(&self.state, &self.world, self.config.max_speed)
            {
                self.restore(saved);
                return Err(PlantError::Diverged { time });
            }
        }
        Ok(())
    }

    fn measure(&mut self) -> Measurement<NV> {
        measurement(&mut self.sensor, &self.state, self.data.time())
    }

    fn time(&self) -> f64 {
        self.data.time()
    }

    fn state(&self) -> &RobotState<NV> {
        &self.state
    }

    fn environment(&self) -> &Environment {
        &self.environment
    }

    fn applied_torque(&self) -> &SVector<f64, NV> {
        &self.applied
    }

    fn contact_wrench(&self) -> &Force {
        &self.wrench
    }

    fn cube_state(&self) -> Option<([f64; 2], [f64; 2])> {
        self.world.cube_state()
    }

    fn door_angle(&self) -> Option<f64> {
        self.world.door().map(|d| d.angle)
    }

    fn door_rate(&self) -> Option<f64> {
        self.world.door().map(|d| d.rate)
    }

    /// MuJoCo's bias force `qfrc_bias = C(q, 0)` at the current positions with zero
    /// velocities (`mj_fwdPosition`, `mj_fwdVelocity`), the velocities restored after.
    fn gravity_torque(&mut self) -> Result<SVector<f64, NV>, PlantError> {
        let qvel = self.data.qvel().to_vec();
        self.data.qvel_mut().iter_mut().for_each(|v| *v = 0.0);
        self.data.fwd_position();
        self.data.fwd_velocity();
        let g = SVector::from_column_slice(&self.data.qfrc_bias()[..NV]);
        self.data.qvel_mut().copy_from_slice(&qvel);
        Ok(g)
    }
}
