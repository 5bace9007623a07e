//! Host-side integration tests across the gmlmpc crates; the tests live in `tests/tests/`.
//!
//! This library holds what several tests share: turning codegen's run-time sized factorisations
//! into core's const-generic mixtures, an evaluator over those for the fixture checks, and the
//! recorded closed-loop run the firmware replays.

pub mod firmware_replay;
pub mod gmm_const;
