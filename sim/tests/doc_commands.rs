//! The `gmlmpc-sim` commands of `docs/sim-cli.md`, run as written (the arguments after `--`),
//! from the repository's root; `tests/tests/doc_commands.rs` checks that every documented
//! command is run somewhere.

#[path = "../../tests/src/doc_command.rs"]
#[allow(dead_code)]
mod doc_command;

use doc_command::{root, run_doc_ok as run};

#[test]
fn the_documented_closed_loop_run_prints_its_metric_and_writes_its_csv() {
    let out = run(
        env!("CARGO_BIN_EXE_gmlmpc-sim"),
        "cargo run --release -p gmlmpc-sim -- run --task carry --controller oracle --mass 12 --duration 4.5 --horizon 10 --csv target/carry.csv",
    );
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        stdout.contains("arm joint-position RMS error (rad)"),
        "{stdout}"
    );
    assert!(stdout.contains("rmse "), "{stdout}");
    let text = std::fs::read_to_string(root().join("target/carry.csv")).unwrap();
    // 4.5 s at 150 Hz: 675 ticks and a header.
    assert_eq!(text.lines().count(), 676);
}

#[test]
fn the_documented_ocp_solve_converges_and_runs_its_mpc() {
    let out = run(
        env!("CARGO_BIN_EXE_gmlmpc-sim"),
        "cargo run --release -p gmlmpc-sim -- ocp --problem tests/fixtures/ocp/mobile_iiwa14_ocp.json --urdf models/robots/mobile_iiwa14.urdf --mpc 20",
    );
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(stdout.contains("cold solve: converged"), "{stdout}");
    assert!(stdout.contains("mpc: 20 warm-started solves"), "{stdout}");
}

#[test]
fn the_committed_results_are_what_gmlmpc_results_renders_from_their_summary() {
    let out = run(
        env!("CARGO_BIN_EXE_gmlmpc-results"),
        "cargo run --release -p gmlmpc-sim --bin gmlmpc-results -- --check docs/experiments",
    );
    assert!(String::from_utf8_lossy(&out.stdout).starts_with("up to date"));
}

/// `--committed mujoco` puts the committed MuJoCo runs after the folders' others: the committed
/// summary's built-in runs in a folder of their own (with the plots) and the MuJoCo ones taken
/// as committed render the committed docs; a folder that has MuJoCo runs itself is refused.
#[test]
fn the_committed_mujoco_runs_stand_in_for_a_machine_without_mujoco() {
    let docs = root().join("docs/experiments");
    let dir = std::env::temp_dir().join(format!("gmlmpc-results-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let all: Vec<serde_json::Value> =
        serde_json::from_str(&std::fs::read_to_string(docs.join("summary.json")).unwrap()).unwrap();
    let builtin: Vec<_> = all.iter().filter(|r| r["engine"] != "mujoco").collect();
    assert!(
        builtin.len() < all.len(),
        "the committed summary has MuJoCo runs"
    );
    let json = serde_json::to_string_pretty(&builtin).unwrap();
    std::fs::write(dir.join("summary.json"), json).unwrap();
    for entry in std::fs::read_dir(&docs).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "png") {
            std::fs::copy(&path, dir.join(path.file_name().unwrap())).unwrap();
        }
    }
    let results = |args: &[&str]| {
        std::process::Command::new(env!("CARGO_BIN_EXE_gmlmpc-results"))
            .args(args)
            .current_dir(root())
            .output()
            .unwrap()
    };
    let d = dir.to_str().unwrap();
    let out = results(&["--check", d, "--committed", "mujoco"]);
    assert!(out.status.success(), "{out:?}");
    assert!(String::from_utf8_lossy(&out.stdout).starts_with("up to date"));
    let out = results(&["--check", "docs/experiments", "--committed", "mujoco"]);
    assert_eq!(out.status.code(), Some(2), "{out:?}");
    assert!(String::from_utf8_lossy(&out.stderr).contains("has mujoco runs"));
    std::fs::remove_dir_all(&dir).unwrap();
}
