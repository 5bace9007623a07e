//! The full controller tick on `MOBILE_IIWA14` at T = 50 (task errors, estimator update,
//! contact wrench into every node, warm-started 1-iteration BoxFDDP solve, torque out), with
//! the standard-MPC estimator, a known payload (`Fixed`, the contact model active in every
//! node) and gmL-MPC over three hand-made tasks (12 task-error columns, K = 4, a 50-sample
//! window), and that gmL-MPC under the do-no-harm monitor (every check on) compensating two
//! periods of latency. The loop is closed on the controller's own prediction: each tick measures the
//! state its previous plan predicted, and the reference switches between two configurations
//! every 2 s so the solve keeps working: stepping, and (`…/smooth/tick`) along 1 s
//! minimum-jerk moves, as the tasks' references do.
//!
//! Criterion reports the median tick; each estimator then runs `TICKS` ticks timed by the
//! tick's own clock and prints the median, p99 and maximum, the medians of the estimator
//! and solver parts, and the ticks whose line search accepted no step.
//!
//! `cargo bench -p gmlmpc-benches --bench controller` (the set-up is in `setup.rs`, shared with the
//! `tick_profile` example)

use std::time::{Duration, Instant};

use criterion::{Criterion, criterion_group, criterion_main};
use gmlmpc_core::adapt::{Estimator, Standard};
use gmlmpc_core::controller::{Reference, TickTimes};
use gmlmpc_sim::ocp::InstantClock;

mod setup;
use setup::{
    EX, H, LATENCY, NV, fixed_payload, gml_models, gml_mpc, gml_tasks, monitored, reference, run,
    settled, smooth_reference,
};

const TICKS: usize = 2000;

fn percentile(sorted: &[u64], p: f64) -> u64 {
    sorted[((sorted.len() - 1) as f64 * p).round() as usize]
}

fn bench_estimator<E: Estimator<EX>, R: Reference<NV>>(
    c: &mut Criterion,
    name: &str,
    estimator: E,
    reference: &R,
    latency: f64,
) {
    let clock = InstantClock(Instant::now());
    let (mut ctrl, mut state) = settled(estimator, reference, latency, &clock);
    c.bench_function(&format!("controller_T{H}/{name}/tick"), |b| {
        b.iter_custom(|iters| {
            let times = run(&mut ctrl, reference, &mut state, iters as usize, &clock);
            Duration::from_nanos(times.iter().map(|s| s.time.total_ns).sum())
        })
    });
    let statuses = run(&mut ctrl, reference, &mut state, TICKS, &clock);
    let stalled = statuses
        .iter()
        .filter(|s| s.solver.is_some_and(|s| s.accepted == 0))
        .count();
    let times: Vec<TickTimes> = statuses.iter().map(|s| s.time).collect();
    let sorted = |f: fn(&TickTimes) -> u64| {
        let mut v: Vec<u64> = times.iter().map(f).collect();
        v.sort_unstable();
        v
    };
    let total = sorted(|t| t.total_ns);
    let estimator = sorted(|t| t.estimator_ns);
    let solver = sorted(|t| t.solver_ns);
    let errors = sorted(|t| t.errors_ns);
    let us = |ns: u64| ns as f64 / 1e3;
    println!(
        "controller_T{H}/{name}: {TICKS} ticks: median {:.1} µs, p99 {:.1} µs, max {:.1} µs; \
         medians: errors {:.1} µs, estimator {:.1} µs, solver {:.1} µs; no step accepted in \
         {stalled} ticks; task {:?}, fallback {:?}",
        us(percentile(&total, 0.5)),
        us(percentile(&total, 0.99)),
        us(*total.last().unwrap()),
        us(percentile(&errors, 0.5)),
        us(percentile(&estimator, 0.5)),
        us(percentile(&solver, 0.5)),
        ctrl.estimator().and_then(|e| e.estimate().status.task),
        ctrl.estimator().and_then(|e| e.estimate().status.fallback),
    );
}

fn bench(c: &mut Criterion) {
    let (stepping, smooth) = (reference(), smooth_reference());
    bench_estimator(c, "standard", Standard, &stepping, 0.0);
    bench_estimator(c, "fixed_payload", fixed_payload(), &stepping, 0.0);
    let models = gml_models();
    let tasks = gml_tasks(&models);
    let gml = "gml_mpc_3_tasks_12d_k4";
    bench_estimator(c, gml, gml_mpc(&tasks), &stepping, 0.0);
    bench_estimator(c, "standard/smooth", Standard, &smooth, 0.0);
    bench_estimator(c, "fixed_payload/smooth", fixed_payload(), &smooth, 0.0);
    bench_estimator(c, &format!("{gml}/smooth"), gml_mpc(&tasks), &smooth, 0.0);
    let compensated = format!("{gml}/monitored/latency_2_periods");
    let monitored_gml = monitored(gml_mpc(&tasks));
    bench_estimator(c, &compensated, monitored_gml.clone(), &stepping, LATENCY);
    let smooth_name = format!("{compensated}/smooth");
    bench_estimator(c, &smooth_name, monitored_gml, &smooth, LATENCY);
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(20);
    targets = bench
}
criterion_main!(benches);
