//! Host-side integration tests across the gmlmpc crates; the tests live in `tests/tests/`.
