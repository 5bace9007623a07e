//! FDDP and BoxFDDP on the reference problem (`tests/fixtures/ocp/mobile_iiwa14_ocp.json`,
//! mobile_iiwa14, T = 25, 50, 100): time per iteration of a cold solve and of each phase
//! (derivatives, backward pass, forward pass), and a warm-started 1-iteration MPC solve —
//! the numbers to set beside Crocoddyl's in `shared/reference/bench/TIMINGS.md`.
//!
//! `cargo bench -p gmlmpc-benches --bench mpc`

use std::time::{Duration, Instant};

use criterion::{Criterion, criterion_group};
use gmlmpc_benches::{NU, NX, bench_phases, next_state, warm_solve};
use gmlmpc_core::solver::{
    BoxFddpVariant, FddpVariant, IterationInfo, Solver, Trajectory, Variant,
};
use gmlmpc_sim::ocp::{InstantClock, ReachingProblem, reference_problem};

/// The reference problem, read by `gmlmpc-sim`'s problem-file loader.
fn problem<const H: usize>() -> Box<ReachingProblem<'static, H>> {
    reference_problem::<H>().expect("the reference problem")
}

fn bench_horizon<V: Variant, const H: usize>(c: &mut Criterion, solver_name: &str) {
    let mut p = problem::<H>();
    let x0 = *p.x0();
    let u_ref = p.running()[0].costs.1.reference;
    let guess = Trajectory::constant(x0, u_ref);
    let mut solver: Box<Solver<V, NX, NU, H>> = Box::default();
    solver.settings.max_iter = 200;
    let clock = InstantClock(Instant::now());
    let cold = |solver: &mut Solver<V, NX, NU, H>, p: &mut ReachingProblem<'static, H>| {
        p.set_x0(x0).unwrap();
        solver.settings.max_iter = 200;
        solver.set_trajectory(&guess);
        let stats = solver
            .solve_with(p, false, &clock, &mut |_: &IterationInfo| {})
            .unwrap();
        (stats.time, stats.iterations as u64)
    };
    let mut group = c.benchmark_group(format!("mpc_T{H}/{solver_name}"));
    group.sample_size(10);
    let names = [
        "cold_per_iteration",
        "derivatives_per_iteration",
        "backward_per_iteration",
        "forward_per_iteration",
    ];
    bench_phases(&mut group, names, || cold(&mut solver, &mut p));
    // Warm start: from the converged solution, apply u_0, shift, solve with one iteration.
    cold(&mut solver, &mut p);
    let next = next_state(&p, &solver, &x0);
    group.bench_function("warm_1_iteration_solve", |b| {
        b.iter_custom(|iters| {
            let mut total = 0;
            for _ in 0..iters {
                total += warm_solve(&mut p, &mut solver, &next, &clock).time.total_ns;
            }
            Duration::from_nanos(total)
        })
    });
    group.finish();
}

fn fddp(c: &mut Criterion) {
    bench_horizon::<FddpVariant, 25>(c, "fddp");
    bench_horizon::<FddpVariant, 50>(c, "fddp");
    bench_horizon::<FddpVariant, 100>(c, "fddp");
}

fn box_fddp(c: &mut Criterion) {
    bench_horizon::<BoxFddpVariant, 25>(c, "box_fddp");
    bench_horizon::<BoxFddpVariant, 50>(c, "box_fddp");
    bench_horizon::<BoxFddpVariant, 100>(c, "box_fddp");
}

criterion_group!(benches, fddp, box_fddp);

/// `criterion_main!` on a thread with room for the problems: a `Problem` of `H` nodes holds
/// `H` multibody workspaces (19 kB each) and is built by value before it is boxed, which at
/// T = 100 overflowed the main thread's 8 MiB.
fn main() {
    std::thread::Builder::new()
        .stack_size(256 << 20)
        .spawn(|| {
            benches();
            Criterion::default().configure_from_args().final_summary();
        })
        .expect("the benchmark thread")
        .join()
        .expect("the benchmarks");
}
