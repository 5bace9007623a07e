//! The `gmlmpc-vdrives` commands of `docs/gmlmpc-cli.md`, run as written (the arguments after `--`),
//! from the repository's root. This machine's kernel has no CAN, so each one must fail the
//! way the page says: exit code 3, naming the configured interface (`scripts/hil-vcan` runs
//! them against virtual drives in the vcan VM). `tests/tests/doc_commands.rs` checks that
//! every documented command is run somewhere.

#[path = "../../tests/src/doc_command.rs"]
#[allow(dead_code)]
mod doc_command;

/// The documented `command`, run by this crate's binary with no CAN interface.
fn fails_without_the_interface(command: &str) {
    doc_command::fails_without_the_interface(env!("CARGO_BIN_EXE_gmlmpc-vdrives"), command);
}

#[test]
fn the_documented_virtual_drives_need_their_interface() {
    fails_without_the_interface(
        "cargo run --release -p gmlmpc-vdrives -- --config configs/mobile_panda.toml --task carry --duration 12",
    );
}

#[test]
fn the_documented_gml_virtual_drives_need_their_interface() {
    fails_without_the_interface(
        "cargo run --release -p gmlmpc-vdrives -- --config configs/mobile_panda_gml.toml --task pull --duration 12",
    );
}
