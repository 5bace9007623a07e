//! The `gmlmpc` commands of `docs/gmlmpc-cli.md`, run as written (the arguments after `--`),
//! from the repository's root. This machine's kernel has no CAN, so each one must fail the
//! way the page says: exit code 3, naming the configured interface (`scripts/hil-vcan` runs
//! them against virtual drives in the vcan VM). `tests/tests/doc_commands.rs` checks that
//! every documented command is run somewhere.

#[path = "../../tests/src/doc_command.rs"]
#[allow(dead_code)]
mod doc_command;

/// The documented `command`, run by this crate's binary with no CAN interface.
fn fails_without_the_interface(command: &str) {
    doc_command::fails_without_the_interface(env!("CARGO_BIN_EXE_gmlmpc"), command);
}

#[test]
fn the_documented_master_needs_its_interface() {
    fails_without_the_interface(
        "cargo run --release -p gmlmpc-adapter-linux -- run --config configs/mobile_panda.toml --duration 10",
    );
}

#[test]
fn the_documented_gml_master_reads_its_reference_then_needs_its_interface() {
    fails_without_the_interface(
        "cargo run --release -p gmlmpc-adapter-linux -- run --config configs/mobile_panda_gml.toml --reference configs/references/mobile_panda_pull.csv --set controller.metric=base_velocity --duration 10",
    );
}

/// A bad reference file is refused before the bus is touched: exit code 2, one line naming
/// the file, its row and column.
#[test]
fn a_bad_reference_file_is_refused_with_its_row_and_column() {
    let dir = std::env::temp_dir().join(format!("gmlmpc-cli-ref-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let good = std::fs::read_to_string(
        doc_command::root().join("configs/references/mobile_panda_pull.csv"),
    )
    .unwrap();
    let bad = dir.join("bad.csv");
    std::fs::write(&bad, good.replacen(",0,", ",zero,", 1)).unwrap();
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_gmlmpc"))
        .args([
            "run",
            "--config",
            "configs/mobile_panda_gml.toml",
            "--reference",
        ])
        .arg(&bad)
        .current_dir(doc_command::root())
        .env("RUST_LOG", "off")
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert_eq!(stderr.lines().count(), 1, "{stderr}");
    assert!(
        stderr.contains("bad.csv: row 2, column 2 (base_x): `zero` is not a number"),
        "{stderr}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}
