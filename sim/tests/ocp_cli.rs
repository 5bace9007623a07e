//! `gmlmpc-sim ocp` end to end: the reference problem solved from its file for the URDF robot
//! (against Crocoddyl's results), the JSON report, and every bad input refused with one line.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use serde_json::Value;

const FIXTURES: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../tests/fixtures/ocp/");
const URDF: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../models/robots/mobile_iiwa14.urdf"
);

fn problem() -> String {
    format!("{FIXTURES}mobile_iiwa14_ocp.json")
}

fn ocp(problem: &str, urdf: &str, extra: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_gmlmpc-sim"))
        .args(["ocp", "--problem", problem, "--urdf", urdf])
        .args(extra)
        .output()
        .unwrap()
}

fn report(extra: &[&str]) -> Value {
    let out = ocp(&problem(), URDF, &[&["--json"], extra].concat());
    assert!(out.status.success(), "{out:?}");
    serde_json::from_slice(&out.stdout).unwrap()
}

fn crocoddyl(key: &str) -> Value {
    let text = std::fs::read_to_string(format!("{FIXTURES}crocoddyl_results.json")).unwrap();
    let v: Value = serde_json::from_str(&text).unwrap();
    v["cold"][key].clone()
}

/// A scratch directory of this test process.
fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("gmlmpc-ocp-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

/// Runs the command on an edited copy of the fixture (or with extra options) and returns its
/// one stderr line, checking the exit code is 2.
fn refused(name: &str, edit: impl Fn(String) -> String, urdf: &Path, extra: &[&str]) -> String {
    let text = std::fs::read_to_string(problem()).unwrap();
    let edited = edit(text.clone());
    let path = scratch(name);
    std::fs::write(&path, &edited).unwrap();
    let out = ocp(path.to_str().unwrap(), urdf.to_str().unwrap(), extra);
    let stderr = String::from_utf8(out.stderr).unwrap();
    assert_eq!(out.status.code(), Some(2), "{name}: {stderr}");
    assert!(out.stdout.is_empty(), "{name}");
    assert_eq!(stderr.lines().count(), 1, "{name}: {stderr}");
    stderr.trim_end().to_owned()
}

fn json_edit(text: &str, f: impl Fn(&mut Value)) -> String {
    let mut v: Value = serde_json::from_str(text).unwrap();
    f(&mut v);
    v.to_string()
}

#[test]
fn fddp_t50_matches_crocoddyl_and_the_report_has_its_keys() {
    let r = report(&["--solver", "fddp", "--horizon", "50"]);
    let theirs = crocoddyl("FDDP_T50");
    let cost = theirs["cost"].as_f64().unwrap();
    let ours = r["cost"].as_f64().unwrap();
    assert!((ours - cost).abs() < 1e-5 * cost, "{ours} vs {cost}");
    let ee = theirs["final_ee_error_m"].as_f64().unwrap();
    assert!((r["ee_error_m"].as_f64().unwrap() - ee).abs() < 1e-4, "{r}");
    assert_eq!(r["solver"], "fddp");
    assert_eq!(r["horizon"], 50);
    assert_eq!(r["converged"], true);
    assert_eq!(r["limits_hold"], true);
    let ratio = theirs["max_abs_u_over_effort"].as_f64().unwrap();
    assert!(
        (r["max_abs_u_over_limit"].as_f64().unwrap() - ratio).abs() < 1e-3,
        "{r}"
    );
    let iterations = r["iterations"].as_u64().unwrap();
    assert!(iterations > 0);
    let (per, total) = (
        r["ms_per_iteration"].as_f64().unwrap(),
        r["ms_total"].as_f64().unwrap(),
    );
    assert!(total > 0.0 && (per * iterations as f64 - total).abs() < 1e-9 * total);
    assert!(r.get("mpc").is_none());
}

#[test]
fn tight_box_fddp_saturates_within_the_bounds() {
    let r = report(&["--solver", "box-fddp", "--variant", "tight"]);
    let cost = crocoddyl("BoxFDDP_tight_T50")["cost"].as_f64().unwrap();
    let ours = r["cost"].as_f64().unwrap();
    assert!((ours - cost).abs() < 1e-5 * cost, "{ours} vs {cost}");
    assert_eq!(r["limits_hold"], true);
    assert_eq!(r["max_abs_u_over_limit"], 1.0);
}

#[test]
fn mpc_reports_both_iteration_bounds() {
    let r = report(&["--horizon", "10", "--mpc", "5"]);
    let mpc = &r["mpc"];
    assert_eq!(mpc["steps"], 5);
    let runs = mpc["runs"].as_array().unwrap();
    assert_eq!(runs.len(), 2);
    for (run, max_iter) in runs.iter().zip([1, 3]) {
        assert_eq!(run["max_iter"], max_iter);
        let mean = run["iterations_mean"].as_f64().unwrap();
        assert!(mean >= 1.0 && mean <= max_iter as f64, "{run}");
        assert!(run["solve_ms_p90"].as_f64() >= run["solve_ms_median"].as_f64());
        // The arm starts at rest 0.46 m from the target and closes in on it.
        let median = run["ee_tracking_error_m_median"].as_f64().unwrap();
        let last = run["ee_tracking_error_m_final"].as_f64().unwrap();
        assert!(last < median && median < 0.46, "{run}");
    }
}

#[test]
fn text_report_names_its_quantities() {
    let out = ocp(&problem(), URDF, &["--horizon", "10"]);
    assert!(out.status.success(), "{out:?}");
    let text = String::from_utf8(out.stdout).unwrap();
    for word in [
        "iterations",
        "cost",
        "end-effector error",
        "limits hold",
        "per iteration",
    ] {
        assert!(text.contains(word), "{word}: {text}");
    }
}

#[test]
fn bad_inputs_are_one_line_errors() {
    let urdf = Path::new(URDF);
    let same = |t: String| t;
    let e = refused(
        "nan.json",
        |t| t.replacen("\"x0\": [\n  0.0", "\"x0\": [\n  NaN", 1),
        urdf,
        &[],
    );
    assert!(
        e.ends_with("nan.json: x0[0]: is NaN, expected a finite number"),
        "{e}"
    );
    let e = refused(
        "short.json",
        |t| {
            json_edit(&t, |v| {
                v["x_ref"].as_array_mut().unwrap().pop();
            })
        },
        urdf,
        &[],
    );
    assert!(
        e.ends_with("short.json: x_ref: expected 20 numbers, got 19"),
        "{e}"
    );
    let e = refused(
        "swapped.json",
        |t| {
            json_edit(&t, |v| {
                let b = &mut v["control_bounds"];
                let lb = b["u_lb"].clone();
                b["u_lb"] = b["u_ub"].clone();
                b["u_ub"] = lb;
            })
        },
        urdf,
        &[],
    );
    assert!(
        e.contains("swapped.json: control_bounds: u_lb > u_ub at joint 0 (base_x)"),
        "{e}"
    );
    let e = refused(
        "zero.json",
        |t| json_edit(&t, |v| v["main_horizon"] = 0.into()),
        urdf,
        &[],
    );
    assert!(
        e.ends_with("zero.json: main_horizon: is 0, expected ≥ 1"),
        "{e}"
    );
    let e = refused("h0.json", same, urdf, &["--horizon", "0"]);
    assert_eq!(e, "error: --horizon: is 0, expected ≥ 1");
    let e = refused("h201.json", same, urdf, &["--horizon", "201"]);
    assert_eq!(
        e,
        "error: --horizon: is 201, this build solves at most 200 nodes"
    );
    let e = refused("solver.json", same, urdf, &["--solver", "ilqr"]);
    assert_eq!(
        e,
        "error: --solver: unknown solver \"ilqr\" (known: fddp, box-fddp)"
    );
    let e = refused("th.json", same, urdf, &["--th-stop", "-1"]);
    assert!(e.starts_with("error: --th-stop: is -1"), "{e}");
    // A robot with 9 moving joints: the iiwa with its last joint fixed.
    let robot = std::fs::read_to_string(URDF).unwrap().replacen(
        "<joint name=\"iiwa_joint_7\" type=\"revolute\">",
        "<joint name=\"iiwa_joint_7\" type=\"fixed\">",
        1,
    );
    let nine = scratch("nine.urdf");
    std::fs::write(&nine, robot).unwrap();
    let e = refused("nine.json", same, &nine, &[]);
    assert!(
        e.ends_with("nine.urdf: the robot has 9 moving joints, the problem (nv) has 10"),
        "{e}"
    );
}

#[test]
fn mpc_alone_runs_the_file_steps() {
    let r = report(&["--horizon", "10", "--mpc"]);
    assert_eq!(r["mpc"]["steps"], 200);
}

#[test]
fn another_robot_with_ten_joints_solves() {
    let panda = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../models/robots/mobile_panda.urdf"
    );
    let out = ocp(&problem(), panda, &["--horizon", "25", "--json"]);
    assert!(out.status.success(), "{out:?}");
    let r: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(r["converged"], true, "{r}");
    // Not the iiwa's problem: another arm, another optimum.
    let iiwa = crocoddyl("FDDP_T25")["cost"].as_f64().unwrap();
    assert!(
        (r["cost"].as_f64().unwrap() - iiwa).abs() > 1e-3 * iiwa,
        "{r}"
    );
}

/// Horizons no reference was solved for: T = 40 and T = 75 (any T up to the capacity) converge
/// with both solvers, BoxFDDP within the bounds, and the end effector closes in on the target
/// (0.46 m away at the start).
#[test]
fn horizons_between_the_reference_ones_solve() {
    for horizon in ["40", "75"] {
        for solver in ["fddp", "box-fddp"] {
            let r = report(&["--solver", solver, "--horizon", horizon]);
            assert_eq!(r["horizon"].to_string(), horizon, "{r}");
            assert_eq!(r["converged"], true, "{r}");
            assert!(r["ee_error_m"].as_f64().unwrap() < 0.05, "{r}");
            if solver == "box-fddp" {
                assert_eq!(r["limits_hold"], true, "{r}");
            }
        }
    }
}
