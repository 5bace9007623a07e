//! `gmlmpc-sim run` end to end: bad input refused with one line and exit code 2, a diverged
//! plant reported with exit code 3 (the short closed-loop run of `docs/sim-cli.md` is in
//! `doc_commands.rs`).

use std::process::{Command, Output};

fn run(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_gmlmpc-sim"))
        .arg("run")
        .args(args)
        .output()
        .unwrap()
}

#[test]
fn bad_input_is_one_line_and_exit_code_2() {
    for (args, says) in [
        (
            vec!["--task", "fly", "--controller", "standard"],
            "unknown task `fly`",
        ),
        (
            vec!["--task", "carry", "--controller", "pid"],
            "unknown controller `pid`",
        ),
        (
            vec!["--task", "carry", "--controller", "standard", "--mu", "0.5"],
            "--mu does not apply to the carry task",
        ),
        (
            vec!["--task", "door", "--controller", "standard", "--mass", "-1"],
            "mass must be finite and > 0",
        ),
        (
            vec![
                "--task",
                "push",
                "--controller",
                "standard",
                "--duration",
                "2",
            ],
            "--duration",
        ),
        (
            vec![
                "--task",
                "carry",
                "--controller",
                "standard",
                "--horizon",
                "201",
            ],
            "horizon 201 is not in 1..=200",
        ),
        (
            vec!["--task", "carry", "--controller", "gml"],
            "needs trained mixtures",
        ),
    ]
    .into_iter()
    // With the pretrained models baked, gmL-MPC runs: the refusal is for a build without.
    .filter(|(args, _)| {
        !args.contains(&"gml") || gmlmpc_core::gmm::baked::mobile_iiwa14::TASKS.is_empty()
    }) {
        let out = run(&args);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {stderr}");
        assert!(stderr.contains(says), "{args:?}: {stderr}");
        assert_eq!(stderr.lines().count(), 1, "{args:?}: {stderr}");
    }
}

#[test]
fn a_diverged_plant_exits_with_code_3() {
    let out = run(&[
        "--task",
        "carry",
        "--controller",
        "standard",
        "--mass",
        "2000",
        "--duration",
        "4.5",
        "--horizon",
        "10",
    ]);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert_eq!(out.status.code(), Some(3), "{out:?}");
    assert!(stdout.contains("PLANT DIVERGED"), "{stdout}");
}
