//! `gmlmpc-sim calibrate` end to end on a small held-out collection written here: the report,
//! and bad collections refused with one line naming the file, row and column.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use gmlmpc_core::controller::E_X_NAMES;

fn calibrate(data: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_gmlmpc-sim"))
        .args(["calibrate", "--data"])
        .arg(data)
        .output()
        .unwrap()
}

/// A collection with one standard-MPC carry episode of `ticks` ticks at 150 Hz, every task
/// error `value`.
fn collection(name: &str, ticks: usize, value: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(name);
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(
        dir.join("models.csv"),
        "name,task,model,damping,stiffness\ncarry,carry,0,0,0\n",
    )
    .unwrap();
    let mut csv = format!("model,variation,alpha,t,{}\n", E_X_NAMES.join(","));
    for k in 0..ticks {
        let e_x = vec![value; E_X_NAMES.len()].join(",");
        csv += &format!("0,0,0,{},{e_x}\n", k as f64 / 150.0);
    }
    std::fs::write(dir.join("carry.csv"), csv).unwrap();
    dir
}

#[test]
fn reports_the_rule_on_the_episodes() {
    let out = calibrate(&collection("calibrate-ok", 90, "0"));
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{out:?}");
    assert!(stdout.contains("calibrated: margin = "), "{stdout}");
    // One carry episode, at rest: every task explains it alike, or carry commits.
    assert!(stdout.contains("| calibrated | carry | 1 |"), "{stdout}");
    assert!(
        stdout.contains("[profile.gml.selection.switch]"),
        "{stdout}"
    );
}

#[test]
fn a_bad_collection_is_one_line_and_exit_code_1() {
    let out = calibrate(&collection("calibrate-bad", 3, "x"));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{out:?}");
    assert_eq!(stderr.lines().count(), 1, "{stderr}");
    assert!(
        stderr.contains("carry.csv: row 2, column 5: `x` is not a number"),
        "{stderr}"
    );
    let out = calibrate(Path::new("no/such/folder"));
    assert_eq!(out.status.code(), Some(1), "{out:?}");
    assert!(String::from_utf8_lossy(&out.stderr).contains("models.csv"));
}
