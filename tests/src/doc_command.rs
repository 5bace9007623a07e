//! Running a command of the docs as written: the arguments after ` -- ` of a documented
//! `cargo run … -- ARGS` line, run by the crate's own binary from the repository's root. The
//! binary crates' `tests/doc_commands.rs` include this file (`#[path]`), so that each runs the
//! commands of its page; `tests/tests/doc_commands.rs` checks that every documented command is
//! run somewhere.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The repository's root (every workspace crate is one folder below it).
pub fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// The arguments after ` -- ` of a documented `cargo run` command, single quotes removed.
pub fn doc_args(command: &str) -> Vec<String> {
    let (_, args) = command
        .split_once(" -- ")
        .expect("a `cargo run … -- ARGS` command");
    args.split_whitespace()
        .map(|a| a.trim_matches('\'').to_owned())
        .collect()
}

/// Runs `command`'s arguments with `binary` from the root (with a `target/` folder there for
/// the outputs the docs write), logging off.
pub fn run_doc(binary: &str, command: &str) -> Output {
    std::fs::create_dir_all(root().join("target")).expect("target/");
    Command::new(binary)
        .args(doc_args(command))
        .current_dir(root())
        .env("RUST_LOG", "off")
        .output()
        .expect("the binary runs")
}

/// [`run_doc`], asserting success.
pub fn run_doc_ok(binary: &str, command: &str) -> Output {
    let out = run_doc(binary, command);
    assert!(out.status.success(), "{command}: {out:?}");
    out
}

/// Runs `command` with `binary` where its CAN interface `vcan0` is absent: it must exit with
/// code 3, naming the interface. Not run where `vcan0` is up (it would wait for drives).
pub fn fails_without_the_interface(binary: &str, command: &str) {
    if Path::new("/sys/class/net/vcan0").exists() {
        eprintln!("vcan0 is up here: `{command}` would wait for drives; not run");
        return;
    }
    let out = run_doc(binary, command);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(3), "{command}: {stderr}");
    assert!(stderr.contains("vcan0"), "{command}: {stderr}");
}
