//! Profiling driver for the reference problem (`tests/fixtures/ocp/mobile_iiwa14_ocp.json`,
//! T = 50): one cold FDDP/BoxFDDP solve to convergence, then `N` warm-started 1-iteration
//! MPC solves (apply `u_0`, shift, solve). Meant for instruction counts, e.g.
//!
//! `valgrind --tool=callgrind target/release/examples/mpc_profile fddp 20`
//!
//! and prints the per-phase wall-clock times of the solver's own clock.

use std::time::Instant;

use gmlmpc_benches::{NU, NX, next_state, warm_solve};
use gmlmpc_core::solver::{
    BoxFddpVariant, FddpVariant, IterationInfo, PhaseTimes, Solver, Trajectory, Variant,
};
use gmlmpc_sim::ocp::{InstantClock, ReachingProblem, reference_problem};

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
    let next = next_state(&p, &solver, &x0);
    let mut sum = PhaseTimes::default();
    let mut cost = 0.0;
    for _ in 0..n {
        let s = warm_solve(&mut p, &mut solver, &next, &clock);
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
