//! Named plant profiles: the imperfections of a real mobile manipulator, as presets of a
//! [`RunConfig`]'s plant and link.
//!
//! | | `ideal` | `realistic` | `harsh` |
//! |---|---|---|---|
//! | encoders | exact | 2²⁰ counts/rev, base 10 µm, velocity by differencing through a 100 Hz filter | 2¹⁹ counts/rev, base 20 µm, 100 Hz |
//! | position white noise σ | 0 | 6 µrad (µm on the base) | 12 µrad |
//! | latency | 0 | ½ period to the controller, ½ back (one period in all) | 1 + 1 periods |
//! | torque | exact | 1/1000 of the effort limit, 1 ms current loop | the same step, 2 ms |
//! | joint friction | none | Coulomb 1 % and viscous 0.5 %/(rad/s) of the effort limit | 2 % and 1 % |
//! | inertial mismatch | none | mass ±5 %, CoM ±1 cm, inertia ±10 % per body | ±10 %, ±2 cm, ±20 % |
//!
//! Where the values come from:
//!
//! - **Encoders.** 20-bit absolute encoders (2²⁰ counts per revolution) are the class that
//!   torque-controlled 7-axis arms carry on their joints' output side; the iiwa14's and the
//!   Panda's controllers interpolate their joint states at 1 kHz (KUKA Sunrise FRI and Franka
//!   FCI, both 1 ms cycles), the plant's rate here. Velocity is not measured but differenced,
//!   through the drive's filter, as on most servo drives.
//! - **Latency.** On a CANopen bus at 1 Mbit/s with synchronous PDOs the drives sample at SYNC
//!   and apply the controller's answer at the next SYNC: one period from sample to torque.
//!   `harsh` doubles it.
//! - **Torque.** CiA 402's target torque (0x6071) is an integer in thousandths of the rated
//!   torque (0x6076), here the effort limit; a first-order torque loop of 1 ms is a bandwidth of
//!   160 Hz, below what joint current loops reach and near what joint torque loops do.
//! - **Friction.** Gaz, Cognetti, Oliva, Robuffo Giordano and De Luca, "Dynamic identification
//!   of the Franka Emika Panda robot with retrieval of feasible parameters using penalty-based
//!   optimization", IEEE RA-L 4(4), 2019, identify Coulomb levels of 0.3–1.3 N·m on the Panda's
//!   joints (effort limits 12–87 N·m): 1 % of the limit on the large joints, more on the wrist.
//!   Harmonic-drive joints such as the iiwa's have Coulomb friction of the order of one
//!   per cent of the rated torque.
//! - **Inertial mismatch.** The same identification, and Stürz, Affolter and Smith, "Parameter
//!   identification of the KUKA LBR iiwa robot including constraints for physical feasibility",
//!   IFAC-PapersOnLine 50(1), 2017, find identified link masses, centres of mass and inertias
//!   off the manufacturer's (or CAD) values by several per cent, centimetres and tens of per
//!   cent respectively.
//!
//! `harsh` doubles the noise and the mismatch (friction included) and uses two periods of
//! delay. Every profile's seeded draws (the mismatch, the noise) come from the run's seed.

use core::fmt;

use super::RunConfig;
use super::link::{Drives, Encoders, Latency, LinkConfig};
use crate::plant::{InertialMismatch, JointFriction, SensorNoise};

/// A named set of plant and link imperfections.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum PlantProfile {
    /// Exact sensors, no delay, the controller's model: the paper's simulation.
    Ideal,
    /// A real mobile manipulator (see the [module](self) table).
    Realistic,
    /// Twice the noise and the mismatch of `Realistic`, two periods of delay.
    Harsh,
}

impl PlantProfile {
    /// Every profile.
    pub const ALL: [PlantProfile; 3] = [Self::Ideal, Self::Realistic, Self::Harsh];

    /// The lower-case name (`ideal`, `realistic`, `harsh`).
    pub fn name(self) -> &'static str {
        match self {
            Self::Ideal => "ideal",
            Self::Realistic => "realistic",
            Self::Harsh => "harsh",
        }
    }

    /// The profile named `name`.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|p| p.name() == name)
    }

    /// How much of `Realistic`'s noise, friction and mismatch the profile has.
    fn scale(self) -> f64 {
        match self {
            Self::Ideal => 0.0,
            Self::Realistic => 1.0,
            Self::Harsh => 2.0,
        }
    }

    /// `config` with this profile's imperfections, their draws seeded by `seed`, and latency
    /// compensation on when there is a delay. `Ideal` changes nothing.
    pub fn apply(self, config: RunConfig, seed: u64) -> RunConfig {
        let s = self.scale();
        if s == 0.0 {
            return RunConfig {
                profile: self,
                ..config
            };
        }
        let delay = match self {
            Self::Harsh => 1.0,
            _ => 0.5,
        };
        let link = LinkConfig {
            encoders: Some(Encoders {
                counts_per_rev: (1u64 << 20) as f64 / s,
                linear_resolution: 1.0e-5 * s,
                velocity_cutoff: 100.0,
            }),
            drives: Some(Drives {
                torque_step: 1.0e-3,
                current_loop: 1.0e-3 * s,
            }),
            latency: Latency {
                measurement: delay,
                command: delay,
            },
        };
        RunConfig {
            profile: self,
            noise: Some(SensorNoise {
                q_std: 6.0e-6 * s,
                v_std: 0.0,
                q_resolution: 0.0,
                v_resolution: 0.0,
                seed: mix(seed, 1),
            }),
            friction: Some(JointFriction {
                coulomb: 0.01 * s,
                viscous: 0.005 * s,
            }),
            mismatch: Some(InertialMismatch {
                mass: 0.05 * s,
                com: 0.01 * s,
                inertia: 0.1 * s,
                seed: mix(seed, 2),
            }),
            link,
            compensate_latency: true,
            ..config
        }
    }
}

impl fmt::Display for PlantProfile {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// Stream `k` of seed `seed`: one seed feeds independent draws.
fn mix(seed: u64, k: u64) -> u64 {
    seed.wrapping_mul(0x9E37_79B9_7F4A_7C15).wrapping_add(k)
}
