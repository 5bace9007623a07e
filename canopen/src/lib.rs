//! # gmlmpc-canopen
//!
//! CiA 402 drives over CANopen (CiA 301), as pure functions and small state machines on
//! [`embedded_can::Frame`]: no I/O, no allocation, no panics on any frame. `#![no_std]`
//! without `alloc`, like `gmlmpc-core`, which it does not depend on.
//!
//! The adapter owns the sockets and the clock; a microcontroller port can reuse this codec as it
//! is. Encoders return a [`CanFrame`] (convert it with [`CanFrame::to_frame`]); decoders take any
//! `embedded_can::Frame` and return `Result<_, DecodeError>`.
//!
//! | module | what |
//! |---|---|
//! | [`cob_id`] | the pre-defined connection set: node ids, functions, identifier classification |
//! | [`nmt`] | NMT commands and heartbeats |
//! | [`sync`] | SYNC frames and the SYNC producer |
//! | [`sdo`] | expedited SDO upload, download and abort, client and server side |
//! | [`pdo`] | the cyclic PDOs, their mapping tables and the SDO writes that install them |
//! | [`emcy`] | emergency messages |
//! | [`cia402`] | statusword, controlword, power state machine, bring-up sequencer |
//! | [`units`] | increments, velocity units and per mille ↔ SI, with saturation |
//! | [`od`] | object-dictionary addresses |
//!
//! # The cycle
//!
//! Bring-up (once, per drive): NMT to pre-operational, SDO writes of the mode (0x6060 = 10 for
//! CST, 9 for CSV) and of the PDO mappings ([`pdo::PdoMapping::configuration`]), NMT start, then
//! the [`cia402::BringUp`] sequencer to operation enabled. Then every period:
//!
//! ```text
//! master ── RPDO1 (controlword, target torque) ──► each drive   (held until the SYNC)
//! master ── SYNC ─────────────────────────────────► every drive  (latch set-points, sample)
//! master ◄── TPDO1 (statusword, position) ───────── each drive
//! master ◄── TPDO2 (velocity, torque) ───────────── each drive
//! ```
//!
//! Because the RPDOs have a synchronous transmission type, the set-points of all axes take
//! effect together at the SYNC, and the TPDOs all sample at the same instant.
//!
//! # Example
//!
//! One cycle of one torque-driven joint, node 5:
//!
//! ```
//! use gmlmpc_canopen::cia402::{Command, PowerState, Statusword};
//! use gmlmpc_canopen::pdo::{CstSetpoint, PdoMessage, StatusPosition, VelocityTorque};
//! use gmlmpc_canopen::sync::Sync;
//! use gmlmpc_canopen::units::{Axis, JointScaling, ScalingParams};
//! use gmlmpc_canopen::NodeId;
//! use embedded_can::Frame;
//!
//! let node = NodeId::new(5)?;
//! let joint = JointScaling::new(ScalingParams {
//!     axis: Axis::Revolute,
//!     resolution: 524_288.0,          // increments per motor turn
//!     gear_ratio: 100.0,
//!     velocity_resolution: 524_288.0, // velocity in increments/s
//!     inverted: false,
//!     offset: 0.0,
//!     rated_torque: 1500.0,           // 0x6076, mN·m
//!     torque_limit: 87.0,             // N·m at the joint
//!     velocity_limit: 2.175,          // rad/s
//! })?;
//!
//! // 1. RPDO1: keep operation enabled, command 15 N·m (100 ‰ of 100 × 1.5 N·m).
//! let rpdo = CstSetpoint {
//!     controlword: Command::EnableOperation.controlword(),
//!     target_torque: joint.torque_command(15.0)?,
//! }
//! .encode(node);
//! assert_eq!(rpdo.data(), &[0x0F, 0x00, 0x64, 0x00]);
//!
//! // 2. SYNC.
//! let sync = Sync { counter: None }.encode();
//! assert!(sync.data().is_empty());
//!
//! // 3. The drive's TPDOs (made up here as a drive would send them).
//! let tpdo1 = StatusPosition { statusword: 0x1637, position: 834_430 }.encode(node);
//! let tpdo2 = VelocityTorque { velocity: -8_344, torque: 100 }.encode(node);
//!
//! let fb1 = StatusPosition::decode(node, &tpdo1)?;
//! let fb2 = VelocityTorque::decode(node, &tpdo2)?;
//! assert_eq!(Statusword(fb1.statusword).state()?, PowerState::OperationEnabled);
//! let q = joint.position(fb1.position); // 834 430 / (524 288 · 100 / 2π) ≈ 0.1 rad
//! let v = joint.velocity(fb2.velocity); // ≈ −0.001 rad/s
//! let tau = joint.torque(fb2.torque);   // 100 ‰ of 100 · 1.5 N·m = 15 N·m
//! assert!((q - 0.1).abs() < 1e-6 && (v + 0.001).abs() < 1e-6 && (tau - 15.0).abs() < 1e-12);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

#![no_std]
#![forbid(unsafe_code)]

#[cfg(test)]
extern crate std;

pub mod cia402;
pub mod cob_id;
pub mod emcy;
mod error;
mod frame;
mod message;
pub mod nmt;
pub mod od;
pub mod pdo;
pub mod sdo;
pub mod sync;
pub mod units;

#[cfg(test)]
mod proptests;

pub use cob_id::{CobId, Function, NodeId, PdoNum};
pub use error::DecodeError;
pub use frame::CanFrame;
pub use message::Message;
