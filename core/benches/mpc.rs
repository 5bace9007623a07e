//! FDDP and BoxFDDP on the reference problem (`tests/fixtures/ocp/mobile_iiwa14_ocp.json`,
//! mobile_iiwa14, T = 25, 50, 100): time per iteration of a cold solve and of each phase
//! (derivatives, backward pass, forward pass), and a warm-started 1-iteration MPC solve —
//! the numbers to set beside Crocoddyl's in `shared/reference/bench/TIMINGS.md`.
//!
//! `cargo bench -p gmlmpc-core --bench mpc`

use std::time::{Duration, Instant};

use criterion::{Criterion, criterion_group, criterion_main};
use gmlmpc_core::ocp::{
    ActionModel, ControlBounds, FreeFwdEuler, Problem, Reaching, ReachingCosts,
    ReachingTerminalCosts, TerminalCosts,
};
use gmlmpc_core::robots::MOBILE_IIWA14;
use gmlmpc_core::solver::{
    BoxFddpVariant, Clock, FddpVariant, IterationInfo, PhaseTimes, Solver, Trajectory, Variant,
};
use nalgebra::SVector;
use serde_json::Value;

const NV: usize = 10;
const NX: usize = 20;
const NU: usize = 10;

type Running = FreeFwdEuler<'static, ReachingCosts<NX, NU>, NV, NX, NU>;
type Terminal = TerminalCosts<'static, ReachingTerminalCosts<NX>, NV, NX>;

struct StdClock(Instant);

impl Clock for StdClock {
    fn now_ns(&self) -> u64 {
        self.0.elapsed().as_nanos() as u64
    }
}

fn vector<const N: usize>(v: &Value) -> SVector<f64, N> {
    let a = v.as_array().expect("an array");
    SVector::from_fn(|i, _| a[i].as_f64().expect("a number"))
}

fn weight(list: &Value, name: &str) -> f64 {
    let c = list
        .as_array()
        .unwrap()
        .iter()
        .find(|c| c["name"] == name)
        .unwrap();
    c["weight"].as_f64().unwrap()
}

fn problem<const H: usize>() -> Box<Problem<Running, Terminal, NX, NU, H>> {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../tests/fixtures/ocp/mobile_iiwa14_ocp.json"
    );
    let p: Value = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    let (run, term) = (&p["costs"]["running"], &p["costs"]["terminal"]);
    let task = Reaching {
        dt: p["dt"].as_f64().unwrap(),
        x_ref: vector(&p["x_ref"]),
        state_activation: vector(&run[0]["activation_weights"]),
        state_weight: weight(run, "state_reg"),
        u_ref: vector(&p["u_ref"]),
        control_weight: weight(run, "control_reg"),
        target: vector(&p["target"]),
        ee_weight: weight(run, "ee_translation"),
        terminal_state_weight: weight(term, "state_reg"),
        terminal_ee_weight: weight(term, "ee_translation"),
        bounds: ControlBounds {
            lower: vector(&p["control_bounds"]["u_lb"]),
            upper: vector(&p["control_bounds"]["u_ub"]),
        },
    };
    let model = &MOBILE_IIWA14;
    let frame = model.frame_index("ee").unwrap();
    let x0 = vector(&p["x0"]);
    Box::new(
        Problem::new(
            x0,
            [task.running(model, frame); H],
            task.terminal(model, frame),
        )
        .unwrap(),
    )
}

fn bench_horizon<V: Variant, const H: usize>(c: &mut Criterion, solver_name: &str) {
    let mut p = problem::<H>();
    let x0 = *p.x0();
    let u_ref = p.running()[0].costs.1.reference;
    let guess = Trajectory::constant(x0, u_ref);
    let mut solver: Box<Solver<V, NX, NU, H>> = Box::default();
    solver.settings.max_iter = 200;
    let clock = StdClock(Instant::now());
    let cold = |solver: &mut Solver<V, NX, NU, H>,
                p: &mut Problem<Running, Terminal, NX, NU, H>| {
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
    for (phase, pick) in [
        (
            "cold_per_iteration",
            (|t: &PhaseTimes| t.total_ns) as fn(&PhaseTimes) -> u64,
        ),
        ("derivatives_per_iteration", |t| t.derivatives_ns),
        ("backward_per_iteration", |t| t.backward_ns),
        ("forward_per_iteration", |t| t.forward_ns),
    ] {
        group.bench_function(phase, |b| {
            b.iter_custom(|iters| {
                let mut total = 0;
                for _ in 0..iters {
                    let (t, n) = cold(&mut solver, &mut p);
                    total += pick(&t) / n;
                }
                Duration::from_nanos(total)
            })
        });
    }
    // Warm start: from the converged solution, apply u_0, shift, solve with one iteration.
    cold(&mut solver, &mut p);
    let solution = *solver.trajectory();
    let node = p.running()[0];
    let mut data = Box::new(node.create_data());
    let (x1, _) = node.calc(&mut data, &x0, &solution.us[0]).unwrap();
    group.bench_function("warm_1_iteration_solve", |b| {
        b.iter_custom(|iters| {
            let mut total = 0;
            for _ in 0..iters {
                p.set_x0(x1).unwrap();
                solver.set_trajectory(&solution);
                solver.shift();
                solver.settings.max_iter = 1;
                let stats = solver
                    .solve_with(&mut p, false, &clock, &mut |_: &IterationInfo| {})
                    .unwrap();
                total += stats.time.total_ns;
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
criterion_main!(benches);
