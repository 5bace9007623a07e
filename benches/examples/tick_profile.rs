//! Profiling driver for the controller tick: the `controller` bench's set-up (`MOBILE_IIWA14`,
//! T = 50, 1 iteration, closed on the controller's own prediction), `SETTLE` ticks and then
//! `N` ticks with the standard-MPC estimator, the known 12 kg payload or gmL-MPC, on the
//! stepping reference or (a third argument `smooth`) the minimum-jerk one. Meant for
//! instruction counts, which are repeatable on a loaded machine where times are not:
//!
//! `valgrind --tool=callgrind target/release/examples/tick_profile payload 100 [smooth]`
//!
//! (the count of the `N` ticks is the difference to a run with `N = 0`). Prints the median
//! and p99 tick time, the solver's statistics over the `N` ticks (ticks whose line search
//! accepted no step or a shorter one than 1, each halving one more rollout; FDDP iterations in
//! total and at most per tick), which are deterministic
//! where times are not, and the last torque and predicted state in full, so that two builds
//! can be checked for the same results.

use std::time::Instant;

use gmlmpc_core::adapt::{Estimator, Standard};
use gmlmpc_core::controller::Reference;
use gmlmpc_sim::ocp::InstantClock;

#[path = "../benches/controller/setup.rs"]
#[allow(dead_code)]
mod setup;
use setup::{
    EX, NV, fixed_payload, gml_models, gml_mpc, gml_tasks, reference, run, settled,
    smooth_reference,
};

fn profile<E: Estimator<EX>>(estimator: E, n: usize, smooth: bool) {
    if smooth {
        profile_on(estimator, n, &smooth_reference())
    } else {
        profile_on(estimator, n, &reference())
    }
}

fn profile_on<E: Estimator<EX>, R: Reference<NV>>(estimator: E, n: usize, reference: &R) {
    let clock = InstantClock(Instant::now());
    let (mut ctrl, mut state) = settled(estimator, reference, 0.0, &clock);
    let statuses = run(&mut ctrl, reference, &mut state, n, &clock);
    let solves: Vec<_> = statuses.iter().filter_map(|s| s.solver).collect();
    println!(
        "solver: {} of {n} ticks accepted no step, {} a step below 1; {} iterations, at most {} \
         per tick",
        solves.iter().filter(|s| s.accepted == 0).count(),
        solves
            .iter()
            .filter(|s| s.accepted > 0 && s.step < 1.0)
            .count(),
        solves.iter().map(|s| s.iterations).sum::<usize>(),
        solves.iter().map(|s| s.iterations).max().unwrap_or(0),
    );
    let mut times: Vec<u64> = statuses.iter().map(|s| s.time.total_ns).collect();
    times.sort_unstable();
    if let (Some(median), Some(p99)) = (
        times.get(times.len() / 2),
        times.get((times.len().saturating_sub(1) * 99) / 100),
    ) {
        println!(
            "{n} ticks: median {:.1} µs, p99 {:.1} µs",
            *median as f64 / 1e3,
            *p99 as f64 / 1e3
        );
    }
    println!("u0 = {:?}", ctrl.solver().trajectory().us()[0].as_slice());
    println!("x1 = {:?}", state.0.as_slice());
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let n = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(100);
    let smooth = match args.get(3).map(String::as_str) {
        None => false,
        Some("smooth") => true,
        Some(other) => {
            eprintln!(
                "error: unknown reference `{other}` (smooth, or nothing for the stepping one)"
            );
            std::process::exit(2);
        }
    };
    match args.get(1).map(String::as_str) {
        Some("standard") => profile(Standard, n, smooth),
        Some("gml") => {
            let models = gml_models();
            profile(gml_mpc(&gml_tasks(&models)), n, smooth)
        }
        Some("payload") | None => profile(fixed_payload(), n, smooth),
        Some(other) => {
            eprintln!("error: unknown estimator `{other}` (standard, payload or gml)");
            std::process::exit(2);
        }
    }
}
