//! Profiling driver for the reference problem (`tests/fixtures/ocp/mobile_iiwa14_ocp.json`,
//! T = 50): one cold FDDP/BoxFDDP solve to convergence, then `N` warm-started 1-iteration
//! MPC solves (apply `u_0`, shift, solve). Meant for instruction counts, e.g.
//!
//! `valgrind --tool=callgrind target/release/examples/mpc_profile fddp 20`
//!
//! and prints the per-phase wall-clock times of the solver's own clock.

use std::time::Instant;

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
const H: usize = 50;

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

fn problem() -> Box<Problem<Running, Terminal, NX, NU, H>> {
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
    Box::new(
        Problem::new(
            vector(&p["x0"]),
            [task.running(model, frame); H],
            task.terminal(model, frame),
        )
        .unwrap(),
    )
}

fn run<V: Variant>(n: usize) {
    let mut p = problem();
    let x0 = *p.x0();
    let u_ref = p.running()[0].costs.1.reference;
    let mut solver: Box<Solver<V, NX, NU, H>> = Box::default();
    solver.settings.max_iter = 200;
    solver.set_trajectory(&Trajectory::constant(x0, u_ref));
    let clock = StdClock(Instant::now());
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
