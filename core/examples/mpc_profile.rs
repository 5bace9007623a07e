//! Profiling driver for the reference problem (`tests/fixtures/ocp/mobile_iiwa14_ocp.json`,
//! T = 50): one cold FDDP/BoxFDDP solve to convergence, then `N` warm-started 1-iteration
//! MPC solves (apply `u_0`, shift, solve). Meant for instruction counts, e.g.
//!
//! `valgrind --tool=callgrind target/release/examples/mpc_profile fddp 20`
//!
//! and prints the per-phase wall-clock times of the solver's own clock.

use std::time::Instant;

use gmlmpc_core::ocp::ActionModel;
use gmlmpc_core::solver::{
    BoxFddpVariant, FddpVariant, IterationInfo, PhaseTimes, Solver, Trajectory, Variant,
};
use gmlmpc_sim::ocp::{InstantClock, ReachingProblem, reference_problem};

const NX: usize = 20;
const NU: usize = 10;
const H: usize = 50;

/// The reference problem, read by `gmlmpc-sim`'s problem-file loader.
fn problem() -> Box<ReachingProblem<'static, H>> {
    reference_problem::<H>().expect("the reference problem")
}

fn run<V: Variant>(n: usize) {
    let mut p = problem();
    let x0 = *p.x0();
    let u_ref = p.running()[0].costs.1.reference;
    let mut solver: Box<Solver<V, NX, NU, H>> = Box::default();
    solver.settings.max_iter = 200;
    solver.set_trajectory(&Trajectory::constant(x0, u_ref));
    let clock = InstantClock(Instant::now());
    let cold = solver
        .solve_with(&mut p, false, &clock, &mut |_: &IterationInfo| {})
        .unwrap();
    let it = cold.iterations as u64;
    let per = |t: &PhaseTimes, n: u64| {
        format!(
            "total {:.3} ms, derivatives {:.3}, backward {:.3}, forward {:.3}",
            t.total_ns as f64 / n as f64 / 1e6,
            t.derivatives_ns as f64 / n as f64 / 1e6,
            t.backward_ns as f64 / n as f64 / 1e6,
            t.forward_ns as f64 / n as f64 / 1e6
        )
    };
    println!(
        "cold: {} iterations, cost {:.12e}; per iteration {}",
        it,
        cold.cost,
        per(&cold.time, it)
    );
    let solution = *solver.trajectory();
    let node = p.running()[0];
    let mut data = Box::new(node.create_data());
    let (x1, _) = node.calc(&mut data, &x0, &solution.us[0]).unwrap();
    let mut sum = PhaseTimes::default();
    let mut cost = 0.0;
    for _ in 0..n {
        p.set_x0(x1).unwrap();
        solver.set_trajectory(&solution);
        solver.shift();
        solver.settings.max_iter = 1;
        let s = solver
            .solve_with(&mut p, false, &clock, &mut |_: &IterationInfo| {})
            .unwrap();
        cost = s.cost;
        sum.total_ns += s.time.total_ns;
        sum.derivatives_ns += s.time.derivatives_ns;
        sum.backward_ns += s.time.backward_ns;
        sum.forward_ns += s.time.forward_ns;
    }
    println!(
        "warm 1-iteration solve (x{n}), cost {cost:.12e}: {}",
        per(&sum, n as u64)
    );
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let n = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(200);
    match args.get(1).map(String::as_str) {
        Some("box") => run::<BoxFddpVariant>(n),
        _ => run::<FddpVariant>(n),
    }
}
