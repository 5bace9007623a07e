//! The controller tick's benchmark set-up, shared by the `controller` bench and the
//! `tick_profile` example: `MOBILE_IIWA14` at T = 50 with three estimators (standard MPC, a
//! known 12 kg payload, gmL-MPC over three hand-made 12-D tasks), closed on the controller's
//! own prediction while the reference switches between two configurations every 2 s, either
//! stepping ([`Switching`]) or along 1 s minimum-jerk moves as the tasks' references do
//! ([`SmoothSwitching`]); gmL-MPC also under the do-no-harm monitor with two periods of
//! latency compensated.

use gmlmpc_codegen::gmm_factor::MixtureSpec;
use gmlmpc_core::adapt::{
    Bounds, Estimator, Fixed, GmlMpc, GmlMpcConfig, MonitorConfig, Monitored, ParamMap, Params,
    Prediction, RateLimits, Selection, Switch, Task, Update,
};
use gmlmpc_core::contact::PdGains;
use gmlmpc_core::controller::{
    Config, Controller, ErrorColumns, JumpLimits, Measurement, NodeReference, Reference, Status,
    Weights,
};
use gmlmpc_core::gmm::baked::KnownEnvironment;
use gmlmpc_core::gmm::{Gmm, Gmr};
use gmlmpc_core::multibody::Data;
use gmlmpc_core::robots::MOBILE_IIWA14;
use gmlmpc_core::solver::Clock;
use gmlmpc_models_gen::gmm_fixture::{InverseForm, mixture_ref, regression_ref};
use gmlmpc_sim::tasks::{JointTrajectory, MinJerk, TaskReference};
use nalgebra::{SVector, Vector3, Vector6};

pub const NV: usize = 10;
pub const NX: usize = 20;
pub const EX: usize = 12;
pub const DA: usize = 7;
pub const K: usize = 4;
pub const H: usize = 50;
pub const DT: f64 = 0.01;
/// The delay of the compensated variants: two periods, the `harsh` plant's.
pub const LATENCY: f64 = 2.0 * DT;
/// Ticks run before anything is measured, so the warm start and the estimator's window are
/// settled.
pub const SETTLE: usize = 100;

/// The controller of the benchmark.
pub type Ctrl<E> = Controller<'static, E, NV, NX, EX, H>;

/// The end-effector pose error and the base pose and twist errors.
const COLUMNS: [usize; EX] = [0, 1, 2, 3, 4, 5, 12, 13, 14, 15, 16, 17];

/// The controller's settings, with `latency` (s) of delay compensated (0: off).
pub fn config(latency: f64) -> Config<NV, EX> {
    Config {
        weights: Weights::default(),
        gains: PdGains::new(Vector6::repeat(100.0), Vector6::repeat(20.0)).unwrap(),
        torque_limits: Config::<NV, EX>::effort_limits(&MOBILE_IIWA14),
        horizon: H,
        node_dt: DT,
        period: DT,
        max_iterations: 1,
        cold_iterations: 20,
        line_search_steps: Config::<NV, EX>::LINE_SEARCH_STEPS,
        jump: JumpLimits::NONE,
        columns: ErrorColumns::new(COLUMNS).unwrap(),
        latency,
        contact_share: SVector::repeat(1.0),
    }
}

/// Two held configurations, switching every `every` seconds.
pub struct Switching {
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

/// The second configuration: the base 0.2 m ahead, two arm joints moved.
fn q_other() -> SVector<f64, NV> {
    let mut q = q_home();
    q[0] += 0.2;
    q[3] += 0.4;
    q[5] -= 0.3;
    q
}

/// The reference stepping between the two configurations every 2 s.
pub fn reference() -> Switching {
    let ee = MOBILE_IIWA14.frame_index("ee").unwrap();
    let mut data = Box::new(Data::new());
    let a = NodeReference::hold(&MOBILE_IIWA14, &mut data, ee, &q_home()).unwrap();
    let b = NodeReference::hold(&MOBILE_IIWA14, &mut data, ee, &q_other()).unwrap();
    Switching { a, b, every: 2.0 }
}

/// The two configurations of [`reference`], each held until a switch every `every` seconds
/// starts a minimum-jerk move of `MOVE` seconds to the other (the first at `every`).
pub struct SmoothSwitching {
    there: TaskReference<NV>,
    back: TaskReference<NV>,
    every: f64,
}

/// Duration of each of [`SmoothSwitching`]'s moves (s).
const MOVE: f64 = 1.0;

impl Reference<NV> for SmoothSwitching {
    fn at(&self, t: f64) -> NodeReference<NV> {
        let switches = (t / self.every).floor().max(0.0);
        let since = t - switches * self.every;
        if switches as u64 % 2 == 1 {
            self.there.at(since)
        } else if switches == 0.0 {
            self.back.at(MOVE)
        } else {
            self.back.at(since)
        }
    }
}

/// The smooth variant of [`reference`].
pub fn smooth_reference() -> SmoothSwitching {
    let ee = MOBILE_IIWA14.frame_index("ee").unwrap();
    let profile = MinJerk {
        start: 0.0,
        duration: MOVE,
    };
    let (a, b) = (q_home(), q_other());
    let moving = |from, to| {
        TaskReference::new(
            &MOBILE_IIWA14,
            ee,
            JointTrajectory::MinJerk { from, to, profile },
        )
    };
    SmoothSwitching {
        there: moving(a, b),
        back: moving(b, a),
        every: 2.0,
    }
}

/// The known 12 kg payload (the contact model active in every node).
pub fn fixed_payload() -> Fixed {
    let payload = Params {
        mass: 12.0,
        inertia: [0.02; 3],
        static_force: [0.0, 0.0, 12.0 * 9.81],
        ..Params::ZERO
    };
    Fixed::new(payload, Vector3::zeros(), &Bounds::DEFAULT).unwrap()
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

/// GMM_A (EX → 7 GMR) and GMM_B (the EX marginal) of one task.
pub type TaskModels = (Box<Gmr<EX, DA, K>>, Box<Gmm<EX, K>>);

fn task_models(spec: &MixtureSpec) -> TaskModels {
    let inputs: Vec<usize> = (0..EX).collect();
    let outputs: Vec<usize> = (EX..EX + DA).collect();
    let r = spec.regression(&inputs, &outputs).unwrap();
    let inverse = InverseForm::new(&r).unwrap();
    let gmr = Box::new(Gmr::from_regression_ref(&regression_ref(&r, &inverse).unwrap()).unwrap());
    let marginal = spec.marginal(&inputs).unwrap();
    let gmm = Box::new(Gmm::from_mixture_ref(&mixture_ref(&marginal).unwrap()).unwrap());
    (gmr, gmm)
}

/// The mixtures of the three hand-made tasks (a 12, 5 and 8 kg payload).
pub fn gml_models() -> Vec<TaskModels> {
    [(0, 12.0), (1, 5.0), (2, 8.0)]
        .iter()
        .map(|&(j, m)| task_models(&mixture(j, m)))
        .collect()
}

/// The three tasks of `models` (the third with the door's damping and stiffness).
pub fn gml_tasks(models: &[TaskModels]) -> Vec<Task<'_, EX, DA>> {
    let known = [(0.0, 0.0), (0.0, 0.0), (2.5, 12.0)];
    models
        .iter()
        .zip(known)
        .zip(["carry", "push", "door"])
        .map(|(((a, b), (damping, stiffness)), task)| Task {
            gmm_a: &**a,
            gmm_b: &**b,
            known: KnownEnvironment { damping, stiffness },
            task,
        })
        .collect()
}

/// gmL-MPC over `tasks` with a 50-sample window.
pub fn gml_mpc<'a>(tasks: &'a [Task<'a, EX, DA>]) -> GmlMpc<'a, Task<'a, EX, DA>, EX, DA, 50> {
    GmlMpc::new(
        tasks,
        GmlMpcConfig {
            map: ParamMap::A,
            bounds: Bounds::DEFAULT,
            update: Update::Filter { tau: 0.1 },
            selection: Selection {
                consecutive: 5,
                margin: 0.0,
                by_task: false,
                switch: Switch {
                    margin: 0.0,
                    consecutive: 5,
                    restart: false,
                    held_below: f64::INFINITY,
                },
            },
            prediction: Prediction::MostLikelyModel,
            static_offset: Vector3::zeros(),
        },
    )
    .unwrap()
}

/// `inner` under the do-no-harm monitor with every check on (evidence, trained range,
/// tracking) and the rate limits of the iiwa14's bank, so that the bench pays for all of it;
/// its thresholds are loose enough that none trips on the bench's loop (a tripped monitor
/// hands on standard MPC's estimate and skips its checks, which would measure less).
pub fn monitored<E>(inner: E) -> Monitored<E> {
    let config = MonitorConfig {
        min_evidence: -500.0,
        persist: 30,
        trained: Some(Bounds::DEFAULT),
        ratio: 1.0e3,
        floor: 1.0,
        rate: RateLimits {
            mass: 50.0,
            inertia: 5.0,
            static_force: 200.0,
        },
        static_offset: Vector3::zeros(),
        hold_last_safe: true,
        settled: 0.1,
    };
    Monitored::new(inner, config).unwrap()
}

/// A boxed controller with `estimator` compensating `latency` (s), at the home configuration
/// at rest, after `SETTLE` ticks on `reference`; with the closed-loop state `(x, t)`.
pub fn settled<E: Estimator<EX>, R: Reference<NV>, C: Clock>(
    estimator: E,
    reference: &R,
    latency: f64,
    clock: &C,
) -> (Box<Ctrl<E>>, (SVector<f64, NX>, f64)) {
    let ee = MOBILE_IIWA14.frame_index("ee").unwrap();
    let config = config(latency);
    let mut ctrl = Box::new(Controller::new(&MOBILE_IIWA14, ee, config, estimator).unwrap());
    let x0 = SVector::<f64, NX>::from_fn(|i, _| if i < NV { q_home()[i] } else { 0.0 });
    let mut state = (x0, 0.0);
    run(&mut ctrl, reference, &mut state, SETTLE, clock);
    (ctrl, state)
}

/// Runs `n` closed-loop ticks from where the controller is; the tick reports.
pub fn run<E: Estimator<EX>, R: Reference<NV>, C: Clock>(
    c: &mut Ctrl<E>,
    reference: &R,
    state: &mut (SVector<f64, NX>, f64),
    n: usize,
    clock: &C,
) -> Vec<Status> {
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
            *state = (c.solver().trajectory().xs()[1], t + DT);
            out.status
        })
        .collect()
}
