//! Which mobile manipulator a task runs on: the mobile iiwa14 of the paper's simulations, or
//! the mobile Panda of its real experiment (section III-C), and each robot's postures.
//!
//! On the Panda the tasks are those of the hardware-in-the-loop run over CAN (`gmlmpc run`
//! against `gmlmpc-vdrives`): carrying is holding the "ready" posture [`PANDA_READY`] with the
//! payload on the flange, and the cart is pulled by the base, [`PANDA_PULL_DISTANCE`] backwards,
//! the arm holding [`PANDA_READY`]. The Panda has no door task.

use std::fmt;
use std::str::FromStr;

use gmlmpc_core::gmm::baked::{self, BankProfile};
use gmlmpc_core::multibody::Model;
use gmlmpc_core::robots::{MOBILE_IIWA14, MOBILE_PANDA};

use super::{CARRY_A, CARRY_B, DOOR_ARM, NV, PUSH_ARM, PUSH_DISTANCE, TaskKind, Timing};

/// The Panda's "ready" posture on a base at the origin (base x, y, yaw, then the arm's seven).
pub const PANDA_READY: [f64; NV] = [0.0, 0.0, 0.0, 0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785];

/// The Panda's pull: base displacement along x (m), negative: backwards, pulling the cart.
pub const PANDA_PULL_DISTANCE: f64 = -0.3;

/// The Panda's timing of every task: 0.5 s at rest, 2.5 s of motion (pull), 1 s at the end
/// (4 s, short enough for the hardware-in-the-loop run in an emulated VM).
pub const PANDA_TIMING: Timing = Timing {
    start: 0.5,
    motion: 2.5,
    hold: 1.0,
};

/// A robot baked into core.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub enum Robot {
    /// The mobile iiwa14, the paper's simulated robot (the experiments' default).
    #[default]
    MobileIiwa14,
    /// The mobile Panda, the paper's real robot.
    MobilePanda,
}

/// Where a task starts and goes on one robot: arm postures (rad) and the base's displacement.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Postures {
    pub carry_from: [f64; 7],
    pub carry_to: [f64; 7],
    pub push_arm: [f64; 7],
    pub push_distance: f64,
    pub door_arm: Option<[f64; 7]>,
}

impl Robot {
    /// Every robot.
    pub const ALL: [Robot; 2] = [Robot::MobileIiwa14, Robot::MobilePanda];

    /// The model's name in core (`mobile_iiwa14`, `mobile_panda`), also the command-line name.
    pub fn name(self) -> &'static str {
        match self {
            Robot::MobileIiwa14 => "mobile_iiwa14",
            Robot::MobilePanda => "mobile_panda",
        }
    }

    /// How the robot's baked bank must be run: the profile of its `bank.toml`
    /// (`gmm::baked::<robot>::PROFILE`).
    pub fn profile(self) -> &'static BankProfile {
        match self {
            Robot::MobileIiwa14 => &baked::mobile_iiwa14::PROFILE,
            Robot::MobilePanda => &baked::mobile_panda::PROFILE,
        }
    }

    /// The baked model.
    pub fn model(self) -> &'static Model<NV> {
        match self {
            Robot::MobileIiwa14 => &MOBILE_IIWA14,
            Robot::MobilePanda => &MOBILE_PANDA,
        }
    }

    /// The reference's timing of `kind` on this robot: [`Timing::for_task`] on the iiwa14,
    /// [`PANDA_TIMING`] on the Panda.
    pub fn timing(self, kind: TaskKind) -> Timing {
        match self {
            Robot::MobileIiwa14 => Timing::for_task(kind),
            Robot::MobilePanda => PANDA_TIMING,
        }
    }

    pub(crate) fn postures(self) -> Postures {
        match self {
            Robot::MobileIiwa14 => Postures {
                carry_from: CARRY_A,
                carry_to: CARRY_B,
                push_arm: PUSH_ARM,
                push_distance: PUSH_DISTANCE,
                door_arm: Some(DOOR_ARM),
            },
            Robot::MobilePanda => {
                let mut ready = [0.0; 7];
                ready.copy_from_slice(&PANDA_READY[3..]);
                Postures {
                    carry_from: ready,
                    carry_to: ready,
                    push_arm: ready,
                    push_distance: PANDA_PULL_DISTANCE,
                    door_arm: None,
                }
            }
        }
    }
}

impl fmt::Display for Robot {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Robot {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, String> {
        Robot::ALL
            .into_iter()
            .find(|r| r.name() == s)
            .ok_or_else(|| format!("unknown robot `{s}` (expected mobile_iiwa14 or mobile_panda)"))
    }
}
