//! The `gmlmpc` commands of `docs/gmlmpc-cli.md`, run as written (the arguments after `--`),
//! from the repository's root. This machine's kernel has no CAN, so each one must fail the
//! way the page says: exit code 3, naming the configured interface (`scripts/hil-vcan` runs
//! them against virtual drives in the vcan VM). `tests/tests/doc_commands.rs` checks that
//! every documented command is run somewhere.

#[path = "../../tests/src/doc_command.rs"]
#[allow(dead_code)]
mod doc_command;

use doc_command::run_doc;
use std::path::Path;

/// Runs the command where its interface is absent: exit code 3, the interface named.
fn fails_without_the_interface(command: &str) {
    if Path::new("/sys/class/net/vcan0").exists() {
        eprintln!("vcan0 is up here: `{command}` would wait for drives; not run");
        return;
    }
    let out = run_doc(env!("CARGO_BIN_EXE_gmlmpc"), command);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(3), "{command}: {stderr}");
    assert!(stderr.contains("vcan0"), "{command}: {stderr}");
}

#[test]
fn the_documented_virtual_drives_need_their_interface() {
    fails_without_the_interface(
        "cargo run --release -p gmlmpc-adapter-linux -- vdrive --config configs/mobile_panda.toml --task carry --duration 12",
    );
}

#[test]
fn the_documented_master_needs_its_interface() {
    fails_without_the_interface(
        "cargo run --release -p gmlmpc-adapter-linux -- run --config configs/mobile_panda.toml --duration 10",
    );
}
