//! The reference problem of `tests/fixtures/ocp/` (Crocoddyl 3.2.1 on mobile_iiwa14): built
//! from its JSON by `gmlmpc-sim`'s problem-file loader, solved cold by `gmlmpc-core`'s solvers,
//! compared with Crocoddyl's results.

use std::path::Path;

use nalgebra::SVector;
use serde_json::Value;

use gmlmpc_core::multibody::Model;
use gmlmpc_core::ocp::{ActionModel, TerminalModel};
use gmlmpc_core::robots::MOBILE_IIWA14;
use gmlmpc_core::solver::{
    BoxFddpVariant, FddpVariant, IterationInfo, NoClock, Solver, Stats, Trajectory, Variant,
};
use gmlmpc_sim::ocp::{ProblemFile, ReachingProblem};

const NV: usize = 10;
const NX: usize = 20;
const NU: usize = 10;

fn fixture(name: &str) -> Value {
    let path = String::from(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../tests/fixtures/ocp/"
    )) + name;
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

fn vector<const N: usize>(v: &Value) -> SVector<f64, N> {
    let a = v.as_array().unwrap();
    assert_eq!(a.len(), N);
    SVector::from_fn(|i, _| a[i].as_f64().unwrap())
}

/// The reference problem at horizon `H`, built from the problem file by `gmlmpc-sim`'s loader.
fn problem<const H: usize>(tight: bool) -> Box<ReachingProblem<'static, H>> {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../tests/fixtures/ocp/mobile_iiwa14_ocp.json"
    );
    let file = ProblemFile::load(Path::new(path)).unwrap();
    let model: &'static Model<NV> = &MOBILE_IIWA14;
    let frame_id = model.frame_index(&file.ee_frame).unwrap();
    let bounds = file.bounds(tight.then_some("tight")).unwrap();
    file.problem::<H>(model, frame_id, bounds).unwrap()
}

/// What a cold solve returned.
struct Outcome<const H: usize> {
    stats: Stats,
    history: Vec<IterationInfo>,
    trajectory: Trajectory<NX, NU, H>,
    /// `‖p_ee(x_H) − p*‖`.
    ee_error: f64,
}

/// Cold solve from the problem's initial guess, with the iteration history.
fn solve<V: Variant, const H: usize>(tight: bool, th_stop: Option<f64>) -> Outcome<H> {
    let mut p = problem::<H>(tight);
    let u_ref = p.running()[0].costs.1.reference;
    let mut solver: Box<Solver<V, NX, NU, H>> = Box::default();
    solver.settings.max_iter = 200;
    if let Some(t) = th_stop {
        solver.settings.th_stop = t;
    }
    solver.set_trajectory(&Trajectory::constant(*p.x0(), u_ref));
    let mut history = Vec::new();
    let stats = solver
        .solve_with(&mut p, false, &NoClock, &mut |i: &IterationInfo| {
            history.push(*i)
        })
        .unwrap();
    let trajectory = *solver.trajectory();
    let t = p.terminal();
    let mut data = Box::new(t.create_data());
    t.calc(&mut data, &trajectory.x_terminal).unwrap();
    let ee_error = (data.frame.translation - t.costs.1.target).norm();
    Outcome {
        stats,
        history,
        trajectory,
        ee_error,
    }
}

/// Final cost within `rel` of Crocoddyl's, end-effector error within 1e-4 m, converged, and
/// (if `iterations`) the iteration count within ±25 %.
fn check<const H: usize>(o: &Outcome<H>, key: &str, rel: f64, iterations: bool) {
    let r = fixture("crocoddyl_results.json");
    let r = &r["cold"][key];
    let cost = r["cost"].as_f64().unwrap();
    let ee = r["final_ee_error_m"].as_f64().unwrap();
    let expected = r["iterations"].as_u64().unwrap() as f64;
    let stats = &o.stats;
    let it = stats.iterations as f64;
    std::eprintln!(
        "{key}: cost {} vs {cost}, iterations {it} vs {expected}, ee error {} vs {ee}",
        stats.cost,
        o.ee_error
    );
    assert!(stats.converged(), "{key}: {stats:?}");
    assert!(
        (stats.cost - cost).abs() / cost < rel,
        "{key}: cost {} vs {cost}",
        stats.cost
    );
    assert!(
        (o.ee_error - ee).abs() < 1e-4,
        "{key}: ee error {} vs {ee}",
        o.ee_error
    );
    assert!(
        !iterations || (it - expected).abs() <= 0.25 * expected,
        "{key}: {it} vs {expected} iterations"
    );
}

/// The T = 50 trajectories agree with Crocoddyl's entry-wise to `tol` relative to each
/// trajectory's largest entry (states and controls separately).
fn check_trajectory(o: &Outcome<50>, key: &str, tol: f64) {
    let r = fixture("crocoddyl_results.json");
    let (xs, us) = (&r["cold"][key]["xs"], &r["cold"][key]["us"]);
    let theirs_x: Vec<SVector<f64, NX>> = (0..=50).map(|t| vector(&xs[t])).collect();
    let theirs_u: Vec<SVector<f64, NU>> = (0..50).map(|t| vector(&us[t])).collect();
    let x_scale = theirs_x.iter().map(|x| x.amax()).fold(0.0, f64::max);
    let u_scale = theirs_u.iter().map(|u| u.amax()).fold(0.0, f64::max);
    for t in 0..=50 {
        let e = (o.trajectory.state(t).unwrap() - theirs_x[t]).amax();
        assert!(e <= tol * x_scale, "{key}: x[{t}] off by {e:e}");
    }
    for t in 0..50 {
        let e = (o.trajectory.us()[t] - theirs_u[t]).amax();
        assert!(e <= tol * u_scale, "{key}: u[{t}] off by {e:e}");
    }
}

/// Runs `f` on a thread with a stack large enough for the problems built here.
fn big_stack(f: impl FnOnce() + Send + 'static) {
    std::thread::Builder::new()
        .stack_size(256 << 20)
        .spawn(f)
        .unwrap()
        .join()
        .unwrap();
}

#[test]
fn fddp_t50_reproduces_crocoddyl() {
    big_stack(|| {
        let o = solve::<FddpVariant, 50>(false, None);
        assert!(
            (o.stats.initial_cost - 108.9375).abs() < 1e-9,
            "{}",
            o.stats.initial_cost
        );
        assert!(
            (o.history[0].stop - 106.84260095991787).abs() < 1e-6,
            "{:?}",
            o.history[0]
        );
        assert_eq!(o.history[0].step, 1.0);
        assert!(
            (o.history[0].cost - 11.442206020090202).abs() < 1e-6,
            "{:?}",
            o.history[0]
        );
        check(&o, "FDDP_T50", 1e-9, true);
        check_trajectory(&o, "FDDP_T50", 1e-6);
        // The second direction matches Crocoddyl's to 1e-13, but the cost after its full
        // step is sensitive to round-off: reordering the backward pass's products moves it by
        // 7e-6 relative (Crocoddyl 6.7813310, here 6.78126…6.78130); the iterates re-converge.
        assert!(
            (o.history[1].stop - 8.916848657256448).abs() < 1e-9,
            "{:?}",
            o.history[1]
        );
        assert!(
            (o.history[1].cost - 6.78133098969911).abs() < 1e-4 * 6.8,
            "{:?}",
            o.history[1]
        );
    });
}

#[test]
fn box_fddp_t50_reproduces_crocoddyl() {
    big_stack(|| {
        let o = solve::<BoxFddpVariant, 50>(false, None);
        // Identical to Crocoddyl's iterates (to ~1e-12), every one of them.
        let r = fixture("crocoddyl_results.json");
        let theirs = r["cold"]["BoxFDDP_T50"]["history"].as_array().unwrap();
        assert_eq!(o.history.len(), theirs.len());
        for (ours, theirs) in o.history.iter().zip(theirs) {
            let cost = theirs["cost"].as_f64().unwrap();
            assert!(
                (ours.cost - cost).abs() < 1e-9 * cost,
                "{ours:?} vs {theirs}"
            );
            assert_eq!(ours.step, theirs["step_length"].as_f64().unwrap());
        }
        check(&o, "BoxFDDP_T50", 1e-9, true);
        check_trajectory(&o, "BoxFDDP_T50", 1e-6);
        let o = solve::<BoxFddpVariant, 50>(false, Some(1e-9));
        // Converges to the same optimum, but in 58 iterations where Crocoddyl needs 21.
        check(&o, "BoxFDDP_T50_thstop1e-9", 1e-8, false);
    });
}

#[test]
fn box_fddp_tight_bounds_reproduce_crocoddyl() {
    big_stack(|| {
        let p = problem::<50>(true);
        let b = p.running()[0].bounds.unwrap();
        let o = solve::<BoxFddpVariant, 50>(true, None);
        check(&o, "BoxFDDP_tight_T50", 1e-7, true);
        assert!(o.trajectory.us().iter().all(|u| b.contains(u)));
        let o = solve::<BoxFddpVariant, 50>(true, Some(1e-9));
        check(&o, "BoxFDDP_tight_T50_thstop1e-9", 1e-7, true);
        let traj = o.trajectory;
        assert!(traj.us().iter().all(|u| b.contains(u)));
        let saturated = traj.us().iter().filter(|u| u[0] == b.upper[0]).count();
        assert!(saturated > 0, "base_x should saturate");
    });
}

#[test]
fn other_horizons_reproduce_crocoddyl() {
    big_stack(|| {
        let o = solve::<FddpVariant, 25>(false, None);
        check(&o, "FDDP_T25", 1e-9, true);
        let o = solve::<FddpVariant, 100>(false, None);
        check(&o, "FDDP_T100", 1e-9, true);
        // BoxFDDP at its loose default th_stop (5e-5): the last accepted step may differ.
        let o = solve::<BoxFddpVariant, 25>(false, None);
        check(&o, "BoxFDDP_T25", 1e-5, true);
        let o = solve::<BoxFddpVariant, 100>(false, None);
        check(&o, "BoxFDDP_T100", 1e-5, true);
        let o = solve::<BoxFddpVariant, 25>(true, None);
        check(&o, "BoxFDDP_tight_T25", 1e-5, true);
        let o = solve::<BoxFddpVariant, 100>(true, None);
        check(&o, "BoxFDDP_tight_T100", 1e-5, true);
    });
}

#[test]
fn warm_started_receding_horizon_solves_stay_feasible_and_cheap() {
    big_stack(|| {
        // Cold solve, then a few MPC ticks: apply u_0, shift, re-solve with 1 and 3 iterations.
        let mut p = problem::<50>(false);
        let u_ref = p.running()[0].costs.1.reference;
        let mut solver: Box<Solver<FddpVariant, NX, NU, 50>> = Box::default();
        solver.settings.max_iter = 200;
        solver.set_trajectory(&Trajectory::constant(*p.x0(), u_ref));
        let cold = solver.solve(&mut p, false).unwrap();
        assert!(cold.converged());
        let node = p.running()[0];
        let mut data = Box::new(node.create_data());
        for (tick, iterations) in [1usize, 3, 1, 3, 1].into_iter().enumerate() {
            let traj = *solver.trajectory();
            let (x1, _) = node.calc(&mut data, p.x0(), &traj.us()[0]).unwrap();
            p.set_x0(x1).unwrap();
            solver.shift();
            solver.settings.max_iter = iterations;
            let stats = solver.solve(&mut p, false).unwrap();
            assert_eq!(stats.iterations, iterations, "tick {tick}");
            // The shifted guess is nearly optimal: the gaps (at the repeated last node) close
            // and the expected decrease left is tiny next to the cold start's.
            assert!(
                stats.feasible && stats.gap_norm < 1e-12,
                "tick {tick}: {stats:?}"
            );
            assert!(
                stats.stop < 1e-3 * cold.initial_cost,
                "tick {tick}: {stats:?}"
            );
        }
    });
}
