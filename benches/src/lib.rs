//! # gmlmpc-benches
//!
//! The criterion benchmarks of `gmlmpc-core` (`benches/`: `dynamics`, `gmm`, `solver`, `mpc`,
//! `controller`) and its profiling drivers (`examples/`: `mpc_profile`, `tick_profile`), in a
//! crate of their own so that core's tests do not build the simulator and the trainer whose
//! reference problem and mixtures they use. `cargo bench -p gmlmpc-benches --bench NAME`.
//!
//! This library holds the set-ups they share.

use std::time::Duration;

use criterion::BenchmarkGroup;
use criterion::measurement::WallTime;
use gmlmpc_core::ocp::ActionModel;
use gmlmpc_core::solver::{Clock, IterationInfo, PhaseTimes, Solver, Stats, Trajectory, Variant};
use gmlmpc_sim::ocp::ReachingProblem;
use nalgebra::SVector;

/// State and control sizes of the reference problem (the mobile iiwa14's 10 joints).
pub const NX: usize = 20;
/// See [`NX`].
pub const NU: usize = 10;

/// The solver's phases, as its own clock splits an iteration: the whole, the derivatives, the
/// backward pass, the forward pass.
const PHASES: [fn(&PhaseTimes) -> u64; 4] = [
    |t| t.total_ns,
    |t| t.derivatives_ns,
    |t| t.backward_ns,
    |t| t.forward_ns,
];

/// One benchmark per phase of [`PHASES`], named by `names` in that order: each sample runs
/// `solve`, which returns the phase times of a solve and its iterations, and counts the phase's
/// time per iteration.
pub fn bench_phases(
    group: &mut BenchmarkGroup<WallTime>,
    names: [&str; 4],
    mut solve: impl FnMut() -> (PhaseTimes, u64),
) {
    for (name, pick) in names.into_iter().zip(PHASES) {
        group.bench_function(name, |b| {
            b.iter_custom(|iters| {
                let mut total = 0;
                for _ in 0..iters {
                    let (t, n) = solve();
                    total += pick(&t) / n;
                }
                Duration::from_nanos(total)
            })
        });
    }
}

/// The receding horizon's next state after a solve from `x0`: the solver's `u_0` applied
/// through the first node, with the solution to shift.
pub fn next_state<V: Variant, const H: usize>(
    p: &ReachingProblem<'static, H>,
    solver: &Solver<V, NX, NU, H>,
    x0: &SVector<f64, NX>,
) -> (SVector<f64, NX>, Trajectory<NX, NU, H>) {
    let solution = *solver.trajectory();
    let node = p.running()[0];
    let mut data = Box::new(node.create_data());
    let (x1, _) = node
        .calc(&mut data, x0, &solution.us()[0])
        .expect("the first node");
    (x1, solution)
}

/// One warm-started MPC solve: from `x1`, the `solution` shifted, one iteration.
pub fn warm_solve<V: Variant, const H: usize>(
    p: &mut ReachingProblem<'static, H>,
    solver: &mut Solver<V, NX, NU, H>,
    (x1, solution): &(SVector<f64, NX>, Trajectory<NX, NU, H>),
    clock: &impl Clock,
) -> Stats {
    p.set_x0(*x1).expect("a finite state");
    solver.set_trajectory(solution);
    solver.shift();
    solver.settings.max_iter = 1;
    solver
        .solve_with(p, false, clock, &mut |_: &IterationInfo| {})
        .expect("the warm solve")
}
