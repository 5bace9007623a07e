//! The full controller tick on `MOBILE_IIWA14` at T = 50 (task errors, estimator update,
//! contact wrench into every node, warm-started 1-iteration BoxFDDP solve, torque out), with
//! the standard-MPC estimator, a known payload (`Fixed`, the contact model active in every
//! node) and gmL-MPC over three hand-made tasks (12 task-error columns, K = 4, a 50-sample
//! window). The loop is closed on the controller's own prediction: each tick measures the
//! state its previous plan predicted, and the reference switches between two configurations
//! every 2 s so the solve keeps working.
//!
//! Criterion reports the median tick; each estimator then runs `TICKS` ticks timed by the
//! tick's own clock and prints the median, p99 and maximum, and the medians of the estimator
//! and solver parts.
//!
//! `cargo bench -p gmlmpc-core --bench controller`

use std::time::{Duration, Instant};

use criterion::{Criterion, criterion_group, criterion_main};
use gmlmpc_codegen::gmm_factor::{FactorisedGmm, MixtureSpec};
use gmlmpc_core::adapt::{
    Bounds, Estimator, Fixed, GmlMpc, GmlMpcConfig, ParamMap, Params, Selection, Standard, Task,
    Update,
};
use gmlmpc_core::contact::PdGains;
use gmlmpc_core::controller::{
    Config, Controller, ErrorColumns, JumpLimits, Measurement, NodeReference, Reference, TickTimes,
    Weights,
};
use gmlmpc_core::gmm::baked::KnownEnvironment;
use gmlmpc_core::gmm::kernel::{MixtureRef, RegressionRef};
use gmlmpc_core::gmm::{Gmm, Gmr};
use gmlmpc_core::multibody::Data;
use gmlmpc_core::robots::MOBILE_IIWA14;
use gmlmpc_sim::ocp::InstantClock;
use nalgebra::{SVector, Vector3, Vector6};

const NV: usize = 10;
const NX: usize = 20;
const EX: usize = 12;
const DA: usize = 7;
const K: usize = 4;
const H: usize = 50;
const TICKS: usize = 2000;
const DT: f64 = 0.01;

/// The end-effector pose error and the base pose and twist errors.
const COLUMNS: [usize; EX] = [0, 1, 2, 3, 4, 5, 12, 13, 14, 15, 16, 17];

fn config() -> Config<NV, EX> {
    Config {
        weights: Weights {
            state: 1.0,
            state_q: SVector::repeat(10.0),
            state_v: SVector::repeat(1.0),
            control: 1e-3,
            ee_placement: 100.0,
            ee_activation: Vector6::repeat(1.0),
            terminal_state: 10.0,
            terminal_ee_placement: 1000.0,
        },
        gains: PdGains::new(Vector6::repeat(100.0), Vector6::repeat(20.0)).unwrap(),
        torque_limits: Config::<NV, EX>::effort_limits(&MOBILE_IIWA14),
        node_dt: DT,
        period: DT,
        max_iterations: 1,
        cold_iterations: 20,
        jump: JumpLimits::NONE,
        columns: ErrorColumns::new(COLUMNS).unwrap(),
    }
}

/// Two held configurations, switching every `every` seconds.
struct Switching {
    a: NodeReference<NV>,
    b: NodeReference<NV>,
    every: f64,
}

impl Reference<NV> for Switching {
    fn at(&self, t: f64) -> NodeReference<NV> {
        if ((t / self.every) as u64).is_multiple_of(2) {
            self.a
        } else {
            self.b
        }
    }
}

fn q_home() -> SVector<f64, NV> {
    SVector::from_column_slice(&[0.0, 0.0, 0.0, 0.0, 0.6, 0.0, -1.4, 0.0, 1.1, 0.0])
}

fn reference() -> Switching {
    let ee = MOBILE_IIWA14.frame_index("ee").unwrap();
    let mut data = Box::new(Data::new());
    let a = NodeReference::hold(&MOBILE_IIWA14, &mut data, ee, &q_home()).unwrap();
    let mut q = q_home();
    q[0] += 0.2;
    q[3] += 0.4;
    q[5] -= 0.3;
    let b = NodeReference::hold(&MOBILE_IIWA14, &mut data, ee, &q).unwrap();
    Switching { a, b, every: 2.0 }
}

/// One task's mixture over `[e_x, a]`: K components near zero errors, predicting a payload of
/// about `mass` kg; covariance `σ² I + u uᵀ` couples the errors and the parameters.
fn mixture(task: usize, mass: f64) -> MixtureSpec {
    let d = EX + DA;
    let means = (0..K)
        .map(|k| {
            let mut m: Vec<f64> = (0..EX)
                .map(|i| 0.02 * ((i + k + task) % 5) as f64 - 0.04)
                .collect();
            m.extend([mass + k as f64, 1.0, 1.0, 1.0, 0.0, 0.0, 9.81 * mass]);
            m
        })
        .collect();
    let covariances = (0..K)
        .map(|k| {
            let u: Vec<f64> = (0..d)
                .map(|i| if i < EX { 0.02 } else { 0.1 } * (1.0 + 0.1 * k as f64))
                .collect();
            let mut c = vec![0.0; d * d];
            for i in 0..d {
                for j in 0..d {
                    c[i * d + j] = u[i] * u[j] + if i == j { 0.01 } else { 0.0 };
                }
            }
            c
        })
        .collect();
    MixtureSpec {
        weights: vec![1.0 / K as f64; K],
        means,
        covariances,
        offset: vec![0.0; d],
        scale: vec![1.0; d],
    }
}

fn mixture_ref(g: &FactorisedGmm) -> MixtureRef<'_> {
    MixtureRef::new(
        g.dim,
        &g.log_weights,
        &g.log_norms,
        &g.means,
        &g.chol_columns,
        &g.inv_diag,
        &g.offset,
        &g.inv_scale,
    )
    .unwrap()
}

/// GMM_A (EX → 7 GMR) and GMM_B (the EX marginal) of one task.
fn task_models(spec: &MixtureSpec) -> (Box<Gmr<EX, DA, K>>, Box<Gmm<EX, K>>) {
    let inputs: Vec<usize> = (0..EX).collect();
    let outputs: Vec<usize> = (EX..EX + DA).collect();
    let r = spec.regression(&inputs, &outputs).unwrap();
    let rr = RegressionRef::new(
        mixture_ref(&r.input),
        r.out_dim,
        &r.out_means,
        &r.cross,
        &r.cond_cov,
        &r.out_offset,
        &r.out_scale,
    )
    .unwrap();
    let gmr = Box::new(Gmr::from_regression_ref(&rr).unwrap());
    let marginal = spec.marginal(&inputs).unwrap();
    let gmm = Box::new(Gmm::from_mixture_ref(&mixture_ref(&marginal)).unwrap());
    (gmr, gmm)
}

/// Runs `n` closed-loop ticks from where the controller is; the tick times.
fn run<E: Estimator<EX>>(
    c: &mut Controller<'static, E, NV, NX, EX, H>,
    reference: &Switching,
    state: &mut (SVector<f64, NX>, f64),
    n: usize,
    clock: &InstantClock,
) -> Vec<TickTimes> {
    (0..n)
        .map(|_| {
            let (x, t) = *state;
            let m = Measurement {
                q: x.fixed_rows::<NV>(0).into_owned(),
                v: x.fixed_rows::<NV>(NV).into_owned(),
                t,
            };
            let out = c.step_with_clock(&m, reference, clock);
            assert_eq!(out.status.fault, None, "tick at t = {t}");
            *state = (c.solver().trajectory().xs[1], t + DT);
            out.status.time
        })
        .collect()
}

fn percentile(sorted: &[u64], p: f64) -> u64 {
    sorted[((sorted.len() - 1) as f64 * p).round() as usize]
}

fn bench_estimator<E: Estimator<EX>>(c: &mut Criterion, name: &str, estimator: E) {
    let ee = MOBILE_IIWA14.frame_index("ee").unwrap();
    let mut ctrl = Box::new(Controller::new(&MOBILE_IIWA14, ee, config(), estimator).unwrap());
    let reference = reference();
    let clock = InstantClock(Instant::now());
    let x0 = SVector::<f64, NX>::from_fn(|i, _| if i < NV { q_home()[i] } else { 0.0 });
    let mut state = (x0, 0.0);
    // A few ticks so the warm start and the estimator's window are settled.
    run(&mut ctrl, &reference, &mut state, 100, &clock);
    c.bench_function(&format!("controller_T{H}/{name}/tick"), |b| {
        b.iter_custom(|iters| {
            let times = run(&mut ctrl, &reference, &mut state, iters as usize, &clock);
            Duration::from_nanos(times.iter().map(|t| t.total_ns).sum())
        })
    });
    let times = run(&mut ctrl, &reference, &mut state, TICKS, &clock);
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
         medians: errors {:.1} µs, estimator {:.1} µs, solver {:.1} µs; task {:?}",
        us(percentile(&total, 0.5)),
        us(percentile(&total, 0.99)),
        us(*total.last().unwrap()),
        us(percentile(&errors, 0.5)),
        us(percentile(&estimator, 0.5)),
        us(percentile(&solver, 0.5)),
        ctrl.estimator().estimate().status.task,
    );
}

fn bench(c: &mut Criterion) {
    bench_estimator(c, "standard", Standard);
    let payload = Params {
        mass: 12.0,
        inertia: [0.02; 3],
        static_force: [0.0, 0.0, 12.0 * 9.81],
        ..Params::ZERO
    };
    let fixed = Fixed::new(payload, Vector3::zeros(), &Bounds::DEFAULT).unwrap();
    bench_estimator(c, "fixed_payload", fixed);
    let models: Vec<_> = [(0, 12.0), (1, 5.0), (2, 8.0)]
        .iter()
        .map(|&(j, m)| task_models(&mixture(j, m)))
        .collect();
    let known = [(0.0, 0.0), (0.0, 0.0), (2.5, 12.0)];
    let tasks: Vec<Task<'_, EX, DA>> = models
        .iter()
        .zip(known)
        .map(|((a, b), (damping, stiffness))| Task {
            gmm_a: &**a,
            gmm_b: &**b,
            known: KnownEnvironment { damping, stiffness },
        })
        .collect();
    let gml = GmlMpc::<_, EX, DA, 50>::new(
        &tasks,
        GmlMpcConfig {
            map: ParamMap::A,
            bounds: Bounds::DEFAULT,
            update: Update { tau: 0.1 },
            selection: Selection {
                consecutive: 5,
                margin: 0.0,
            },
            static_offset: Vector3::zeros(),
        },
    )
    .unwrap();
    bench_estimator(c, "gml_mpc_3_tasks_12d_k4", gml);
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(20);
    targets = bench
}
criterion_main!(benches);
