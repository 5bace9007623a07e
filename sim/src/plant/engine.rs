//! What the closed loop needs of a plant, whichever physics engine integrates it: the
//! [`PlantEngine`] trait, implemented by the built-in [`Plant`] and, with the cargo feature
//! `mujoco`, by [`MujocoPlant`](crate::mujoco::MujocoPlant); and [`Engine`], the choice
//! between them (`--engine builtin|mujoco`).
//!
//! Every engine keeps the contract of [`Plant::step`]: one torque command held for a duration
//! (zero-order hold), clamped to each joint's effort limit, integrated in equal substeps no
//! longer than [`PlantConfig::dt`]; on `Err` the state is the one before the call. Both start
//! from the same [`PlantConfig`] (coupling, cube offset, door geometry, sensor noise), so that
//! a task's reference, metric and true environment are those of either engine.

use core::fmt;
use core::str::FromStr;

use gmlmpc_core::multibody::Model;
use gmlmpc_core::spatial::Force;
use nalgebra::SVector;

use super::{Environment, Measurement, Plant, PlantConfig, PlantError, RobotState};

/// A simulated robot in its environment, as the closed loop and the task metrics read it.
pub trait PlantEngine<const NV: usize> {
    /// Holds `tau_cmd` (clamped to the effort limits) for `duration` seconds, in equal
    /// substeps no longer than [`PlantConfig::dt`]. On `Err` the state is the one before the
    /// call ([`PlantError::Diverged`] when the state blew up).
    fn step(&mut self, tau_cmd: &SVector<f64, NV>, duration: f64) -> Result<(), PlantError>;
    /// The measured joint state: the true one with the configured sensor noise.
    fn measure(&mut self) -> Measurement<NV>;
    /// Simulated time (s).
    fn time(&self) -> f64;
    /// The true robot state.
    fn state(&self) -> &RobotState<NV>;
    /// The environment being simulated.
    fn environment(&self) -> &Environment;
    /// The torque applied during the last step (the command after clamping).
    fn applied_torque(&self) -> &SVector<f64, NV>;
    /// The wrench of the environment on the end effector in the last substep, at the `ee`
    /// origin in world axes (linear force first): the coupling force of the cube or the door,
    /// zero for free motion and a payload.
    fn contact_wrench(&self) -> &Force;
    /// Centre position (m) and velocity (m/s) of the cube on the floor, with a cube.
    fn cube_state(&self) -> Option<([f64; 2], [f64; 2])>;
    /// Door opening angle θ (rad), with a door.
    fn door_angle(&self) -> Option<f64>;
    /// Door opening rate θ̇ (rad/s), with a door.
    fn door_rate(&self) -> Option<f64>;
    /// The generalized gravity `g(q)` at the current state (payload included): the torque that
    /// holds the robot still in free space.
    fn gravity_torque(&mut self) -> Result<SVector<f64, NV>, PlantError>;
}

impl<const NV: usize> PlantEngine<NV> for Plant<NV> {
    fn step(&mut self, tau_cmd: &SVector<f64, NV>, duration: f64) -> Result<(), PlantError> {
        Plant::step(self, tau_cmd, duration)
    }
    fn measure(&mut self) -> Measurement<NV> {
        Plant::measure(self)
    }
    fn time(&self) -> f64 {
        Plant::time(self)
    }
    fn state(&self) -> &RobotState<NV> {
        Plant::state(self)
    }
    fn environment(&self) -> &Environment {
        Plant::environment(self)
    }
    fn applied_torque(&self) -> &SVector<f64, NV> {
        Plant::applied_torque(self)
    }
    fn contact_wrench(&self) -> &Force {
        Plant::contact_wrench(self)
    }
    fn cube_state(&self) -> Option<([f64; 2], [f64; 2])> {
        Plant::cube_state(self)
    }
    fn door_angle(&self) -> Option<f64> {
        Plant::door_angle(self)
    }
    fn door_rate(&self) -> Option<f64> {
        Plant::door_rate(self)
    }
    fn gravity_torque(&mut self) -> Result<SVector<f64, NV>, PlantError> {
        Plant::gravity_torque(self)
    }
}

/// Which physics engine integrates the plant.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Engine {
    /// The project's own plant ([`Plant`]): semi-implicit Euler, ABA, implicit Coulomb
    /// friction of the cube and the door.
    #[default]
    Builtin,
    /// MuJoCo 3.17.0 ([`MujocoPlant`](crate::mujoco::MujocoPlant)), with the cargo feature
    /// `mujoco`.
    Mujoco,
}

impl Engine {
    /// Every engine.
    pub const ALL: [Engine; 2] = [Engine::Builtin, Engine::Mujoco];

    /// The command-line and record name: `builtin`, `mujoco`.
    pub fn name(self) -> &'static str {
        match self {
            Engine::Builtin => "builtin",
            Engine::Mujoco => "mujoco",
        }
    }

    /// Whether this build has the engine (MuJoCo needs the cargo feature `mujoco`).
    pub fn is_available(self) -> bool {
        match self {
            Engine::Builtin => true,
            Engine::Mujoco => cfg!(feature = "mujoco"),
        }
    }

    /// A plant of `model` on this engine in `environment`, starting at `x0`, with `config`
    /// (see [`Plant::with_config`]). [`PlantError::EngineUnavailable`] for MuJoCo in a build
    /// without the feature `mujoco`.
    pub fn plant<const NV: usize>(
        self,
        model: &Model<NV>,
        environment: Environment,
        x0: &RobotState<NV>,
        config: PlantConfig,
    ) -> Result<Box<dyn PlantEngine<NV>>, PlantError> {
        match self {
            Engine::Builtin => Ok(Box::new(Plant::with_config(
                model,
                environment,
                x0,
                config,
            )?)),
            #[cfg(feature = "mujoco")]
            Engine::Mujoco => Ok(Box::new(crate::mujoco::MujocoPlant::with_config(
                model,
                environment,
                x0,
                config,
            )?)),
            #[cfg(not(feature = "mujoco"))]
            Engine::Mujoco => Err(PlantError::EngineUnavailable("mujoco")),
        }
    }
}

impl fmt::Display for Engine {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Engine {
    type Err = String;

    /// `builtin` or `mujoco`; `mujoco` in a build without the feature is refused with a
    /// message naming it.
    fn from_str(s: &str) -> Result<Self, String> {
        let engine = Engine::ALL
            .into_iter()
            .find(|e| e.name() == s)
            .ok_or_else(|| format!("unknown engine `{s}` (expected builtin or mujoco)"))?;
        if engine.is_available() {
            Ok(engine)
        } else {
            Err(format!(
                "the {s} engine needs gmlmpc-sim built with `--features {s}` (see docs/mujoco.md)"
            ))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use gmlmpc_core::robots::MOBILE_IIWA14;

    #[test]
    fn engines_parse_by_name_and_mujoco_needs_its_feature() {
        assert_eq!("builtin".parse::<Engine>(), Ok(Engine::Builtin));
        assert!("bullet".parse::<Engine>().unwrap_err().contains("unknown"));
        let x0 = RobotState {
            q: SVector::zeros(),
            v: SVector::zeros(),
        };
        let config = PlantConfig::default();
        let built = Engine::Mujoco.plant(&MOBILE_IIWA14, Environment::None, &x0, config);
        if cfg!(feature = "mujoco") {
            assert_eq!("mujoco".parse::<Engine>(), Ok(Engine::Mujoco));
            assert!(built.is_ok());
        } else {
            let e = "mujoco".parse::<Engine>().unwrap_err();
            assert!(e.contains("--features mujoco"), "{e}");
            assert_eq!(built.err(), Some(PlantError::EngineUnavailable("mujoco")));
        }
    }
}
