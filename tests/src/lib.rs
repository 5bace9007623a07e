//! Host-side integration tests across the gmlmpc crates; the tests live in `tests/tests/`.
//!
//! This library holds what several tests share: turning codegen's run-time sized factorisations
//! into core's const-generic mixtures, and an evaluator over those for the fixture checks;
//! running the docs' commands as written ([`doc_command`], which the binary crates' tests
//! include too); and the recorded closed-loop run the firmware replays.

pub mod doc_command;
pub mod firmware_replay;
pub mod gmm_const;
