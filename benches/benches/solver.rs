//! FDDP and BoxFDDP on a random LQ problem of the reference size (NX = 20, NU = 10, H = 50):
//! one solver iteration and its phases (derivatives, backward pass, forward pass), timed by
//! the solver's own phase clock.
//!
//! `cargo bench -p gmlmpc-benches --bench solver`

use std::hint::black_box;
use std::time::Instant;

use criterion::{Criterion, criterion_group, criterion_main};
use gmlmpc_benches::{NU, NX, bench_phases};
use gmlmpc_core::ocp::{ActionModelLq, ControlBounds, Problem, TerminalCostLq};
use gmlmpc_core::solver::{
    BoxFddpVariant, FddpVariant, IterationInfo, PhaseTimes, Solver, Trajectory, Variant,
};
use gmlmpc_sim::ocp::InstantClock;
use nalgebra::{SMatrix, SVector};

const H: usize = 50;

type Lq = ActionModelLq<NX, NU>;
type LqProblem = Problem<Lq, TerminalCostLq<NX>, NX, NU, H>;

/// A deterministic pseudo-random number in [−1, 1).
fn uniform(state: &mut u64) -> f64 {
    *state = state
        .wrapping_mul(6364136223846793005)
        .wrapping_add(1442695040888963407);
    (*state >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
}

fn problem(bounds: Option<ControlBounds<NU>>) -> Box<LqProblem> {
    let mut s = 7u64;
    let mut m = |scale: f64| SMatrix::<f64, 30, 30>::from_fn(|_, _| scale * uniform(&mut s));
    let l = m(1.0);
    let w = l.transpose() * l + SMatrix::<f64, 30, 30>::identity();
    let ab = m(0.1);
    let node = ActionModelLq {
        a: SMatrix::<f64, NX, NX>::identity() + ab.fixed_view::<NX, NX>(0, 0),
        b: ab.fixed_view::<NX, NU>(0, NX).into_owned() * 10.0,
        c: ab.fixed_view::<NX, 1>(0, 29).into_owned(),
        q: w.fixed_view::<NX, NX>(0, 0).into_owned(),
        r: w.fixed_view::<NU, NU>(NX, NX).into_owned(),
        n: w.fixed_view::<NX, NU>(0, NX).into_owned(),
        q_lin: ab.fixed_view::<NX, 1>(0, 28).into_owned() * 10.0,
        r_lin: ab.fixed_view::<NU, 1>(0, 27).into_owned() * 10.0,
        bounds,
    };
    let terminal = TerminalCostLq {
        q: w.fixed_view::<NX, NX>(0, 0).into_owned() * 10.0,
        q_lin: SVector::zeros(),
    };
    let x0 = SVector::<f64, NX>::from_fn(|i, _| (i as f64 * 0.37).sin());
    Box::new(Problem::new(x0, [node; H], terminal).expect("a valid problem"))
}

/// The rollout of zero controls from `x0`: a feasible initial guess.
fn rollout(p: &LqProblem) -> Trajectory<NX, NU, H> {
    let node = &p.running()[0];
    let mut traj = Trajectory::constant(*p.x0(), SVector::zeros());
    let mut x = *p.x0();
    for t in 0..H {
        traj.xs_mut()[t] = x;
        x = node.a * x + node.c;
    }
    traj.x_terminal = x;
    traj
}

/// Benchmarks one iteration from the feasible guess and each of its phases.
fn bench_iteration<V: Variant>(c: &mut Criterion, name: &str, bounds: Option<ControlBounds<NU>>) {
    let mut p = problem(bounds);
    let guess = rollout(&p);
    let mut solver: Box<Solver<V, NX, NU, H>> = Box::default();
    solver.settings.max_iter = 1;
    let clock = InstantClock(Instant::now());
    let run = |solver: &mut Solver<V, NX, NU, H>, p: &mut LqProblem| -> PhaseTimes {
        solver.set_trajectory(&guess);
        let stats = solver
            .solve_with(p, true, &clock, &mut |_: &IterationInfo| {})
            .expect("the LQ problem solves");
        black_box(stats.cost);
        stats.time
    };
    let mut group = c.benchmark_group(name);
    let names = ["iteration", "derivatives", "backward_pass", "forward_pass"];
    bench_phases(&mut group, names, || (run(&mut solver, &mut p), 1));
    group.finish();
}

fn fddp(c: &mut Criterion) {
    bench_iteration::<FddpVariant>(c, "fddp_lq_20x10x50", None);
}

fn box_fddp(c: &mut Criterion) {
    // Bounds that clamp part of the first step, so the box QP does real work.
    let bounds = ControlBounds {
        lower: SVector::repeat(-0.05),
        upper: SVector::repeat(0.05),
    };
    bench_iteration::<BoxFddpVariant>(c, "box_fddp_lq_20x10x50", Some(bounds));
}

criterion_group!(benches, fddp, box_fddp);
criterion_main!(benches);
