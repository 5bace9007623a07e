//! The reference problem at horizons of any length up to the capacity (issue 16, item 5):
//! `gmlmpc-sim`'s solve of the problem file at T = 40 and T = 75, for which the shared
//! reference has no Crocoddyl solve, is the solve of the same problem at a larger capacity
//! (same iterations, same cost), and at T = 50 a capacity of 200 reproduces Crocoddyl as the
//! exact capacity does.

use std::path::Path;

use gmlmpc_core::robots::MOBILE_IIWA14;
use gmlmpc_sim::ocp::{HORIZON_CAPACITY, Options, ProblemFile, Report, SolverKind, run_in};
use serde_json::Value;

const FIXTURES: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../tests/fixtures/ocp/");

fn file() -> ProblemFile {
    ProblemFile::load(Path::new(&format!("{FIXTURES}mobile_iiwa14_ocp.json"))).unwrap()
}

/// The cold solve of the reference problem at `horizon` nodes by a problem and solver of
/// capacity `H`, on a thread with room for them.
fn solve<const H: usize>(solver: SolverKind, horizon: usize) -> Report {
    std::thread::Builder::new()
        .stack_size(512 << 20)
        .spawn(move || {
            let file = file();
            let model = &MOBILE_IIWA14;
            let frame_id = model.frame_index(&file.ee_frame).unwrap();
            let options = Options {
                solver,
                horizon,
                bounds: file.task.bounds,
                th_stop: None,
                max_iter: 200,
                mpc_steps: None,
            };
            run_in::<H>(model, frame_id, &file, &options).unwrap()
        })
        .unwrap()
        .join()
        .unwrap()
}

/// Iterations and cost of two solves agree (iterations exactly, cost to 1e-12 relative), and
/// so do the stopping criterion, the end-effector error and the controls' use of the limits.
fn assert_same(a: &Report, b: &Report) {
    assert_eq!((a.horizon, a.iterations), (b.horizon, b.iterations));
    assert_eq!((a.converged, a.limits_hold), (b.converged, b.limits_hold));
    assert!((a.cost - b.cost).abs() <= 1e-12 * b.cost, "{a:?} vs {b:?}");
    for (x, y) in [
        (a.stop, b.stop),
        (a.ee_error_m, b.ee_error_m),
        (a.max_abs_u_over_limit, b.max_abs_u_over_limit),
    ] {
        assert!(
            (x - y).abs() <= 1e-12 * y.abs().max(1e-300),
            "{a:?} vs {b:?}"
        );
    }
}

/// Converged, the end effector near the target, BoxFDDP's controls within the bounds.
fn assert_solved(r: &Report) {
    assert!(r.converged, "{r:?}");
    assert!(r.limits_hold || r.solver == "fddp", "{r:?}");
    assert!(r.ee_error_m < 0.05, "{r:?}");
}

#[test]
fn t40_and_t75_solve_as_at_a_larger_capacity() {
    for kind in [SolverKind::Fddp, SolverKind::BoxFddp] {
        let at_capacity = solve::<HORIZON_CAPACITY>(kind, 40);
        assert_solved(&at_capacity);
        assert_same(&solve::<50>(kind, 40), &at_capacity);
        let at_capacity = solve::<HORIZON_CAPACITY>(kind, 75);
        assert_solved(&at_capacity);
        assert_same(&solve::<100>(kind, 75), &at_capacity);
        // The exact capacity too: a problem of 75 nodes in a type of 75.
        assert_same(&solve::<75>(kind, 75), &at_capacity);
    }
}

/// T = 50 in a problem of capacity 200 against Crocoddyl 3.2.1, with the tolerances of
/// `ocp_reference.rs` (cost 1e-9 relative for FDDP, iterations within ±25 %), and against
/// the exact capacity.
#[test]
fn t50_in_the_largest_capacity_reproduces_crocoddyl() {
    let text = std::fs::read_to_string(format!("{FIXTURES}crocoddyl_results.json")).unwrap();
    let reference: Value = serde_json::from_str(&text).unwrap();
    for (kind, key, rel) in [
        (SolverKind::Fddp, "FDDP_T50", 1e-9),
        (SolverKind::BoxFddp, "BoxFDDP_T50", 1e-9),
    ] {
        let r = solve::<HORIZON_CAPACITY>(kind, 50);
        let theirs = &reference["cold"][key];
        let cost = theirs["cost"].as_f64().unwrap();
        let iterations = theirs["iterations"].as_u64().unwrap() as f64;
        assert!(r.converged, "{key}: {r:?}");
        assert!(
            (r.cost - cost).abs() < rel * cost,
            "{key}: {} vs {cost}",
            r.cost
        );
        assert!(
            (r.iterations as f64 - iterations).abs() <= 0.25 * iterations,
            "{key}: {} vs {iterations} iterations",
            r.iterations
        );
        let ee = theirs["final_ee_error_m"].as_f64().unwrap();
        assert!((r.ee_error_m - ee).abs() < 1e-4, "{key}: {r:?}");
        assert_same(&solve::<50>(kind, 50), &r);
    }
}
