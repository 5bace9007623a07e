//! The tick on `MOBILE_IIWA14`: torques within the limits for any finite measurement, the safe
//! command and its fault for NaN, jumps and a failing estimator, and the oracle's first torque
//! equal to gravity compensation of robot plus payload (the wrench enters with the right sign).

use std::boxed::Box;

use nalgebra::{SVector, Vector3, Vector6};
use proptest::prelude::*;

use super::*;
use crate::adapt::{Bounds, Error as EstimatorError, Estimate, Estimator, Fixed, Observation};
use crate::adapt::{Params, Standard};
use crate::algorithms::{ReferenceFrame, frame_jacobian, generalized_gravity};
use crate::contact::PdGains;
use crate::multibody::Data;
use crate::ocp::InvalidHorizon;
use crate::robots::MOBILE_IIWA14;
use crate::solver::Settings;

const NV: usize = 10;
const NX: usize = 20;
const EX: usize = 6;
const H: usize = 5;

type Ctrl<E> = Controller<'static, E, NV, NX, EX, H>;

fn q_home() -> SVector<f64, NV> {
    SVector::from_column_slice(&[0.1, -0.2, 0.3, 0.0, 0.6, 0.0, -1.4, 0.0, 1.1, 0.0])
}

fn ee() -> usize {
    MOBILE_IIWA14.frame_index("ee").unwrap()
}

fn config() -> Config<NV, EX> {
    Config {
        weights: Weights::default(),
        gains: PdGains::new(Vector6::repeat(100.0), Vector6::repeat(20.0)).unwrap(),
        torque_limits: Config::<NV, EX>::effort_limits(&MOBILE_IIWA14),
        horizon: H,
        node_dt: 0.02,
        period: 1.0 / 150.0,
        max_iterations: 1,
        cold_iterations: 1,
        line_search_steps: Config::<NV, EX>::LINE_SEARCH_STEPS,
        jump: JumpLimits {
            position: 0.1,
            velocity: 2.0,
        },
        columns: ErrorColumns::new([0, 1, 2, 15, 16, 17]).unwrap(),
        latency: 0.0,
        contact_share: SVector::repeat(1.0),
    }
}

fn controller<E: Estimator<EX>>(config: Config<NV, EX>, estimator: E) -> Box<Ctrl<E>> {
    Box::new(Controller::new(&MOBILE_IIWA14, ee(), config, estimator).unwrap())
}

fn hold(q: &SVector<f64, NV>) -> NodeReference<NV> {
    NodeReference::hold(&MOBILE_IIWA14, &mut Box::new(Data::new()), ee(), q).unwrap()
}

fn at_rest(q: SVector<f64, NV>, t: f64) -> Measurement<NV> {
    Measurement {
        q,
        v: SVector::zeros(),
        t,
    }
}

fn gravity(q: &SVector<f64, NV>) -> SVector<f64, NV> {
    *generalized_gravity(&MOBILE_IIWA14, &mut Box::new(Data::new()), q)
}

#[test]
fn task_errors_have_the_documented_layout() {
    assert_eq!(E_X_NAMES.len(), E_X_LEN);
    assert_eq!(ErrorColumns::ALL.names(), E_X_NAMES);
    assert_eq!(E_X_NAMES[14], "base_yaw");
    assert!(ErrorColumns::new([18]).is_err());
    // The base 0.05 m behind in x, 0.1 rad behind in yaw, moving at 0.2 m/s too slowly in y.
    let q = q_home();
    let mut reference = hold(&q);
    reference.q[0] += 0.05;
    reference.q[2] += 0.1 - 2.0 * core::f64::consts::PI;
    reference.v[1] = 0.2;
    let mut c = controller(config(), Standard);
    let out = c.step(&at_rest(q, 0.0), &reference);
    let e = out.status.task_errors.0;
    assert!((e[12] - 0.05).abs() < 1e-12 && e[13] == 0.0, "{e:?}");
    assert!((e[14] - 0.1).abs() < 1e-12, "yaw wrapped: {}", e[14]);
    assert!((e[16] - 0.2).abs() < 1e-12 && e[15] == 0.0 && e[17] == 0.0);
    // The end effector is where the reference says: no pose or twist error.
    assert!(e[..12].iter().all(|x| x.abs() < 1e-12), "{e:?}");
}

#[test]
fn non_finite_measurements_give_the_safe_command() {
    let mut c = controller(config(), Standard);
    let reference = hold(&q_home());
    let limits = config().torque_limits;
    let mut m = at_rest(q_home(), 0.0);
    m.v[4] = f64::NAN;
    let out = c.step(&m, &reference);
    assert_eq!(out.status.fault, Some(Fault::NonFiniteMeasurement));
    assert_eq!(out.tau, limits.clamp(&gravity(&m.q)));
    m.v[4] = 0.0;
    m.q[6] = f64::INFINITY;
    let out = c.step(&m, &reference);
    assert_eq!(out.status.fault, Some(Fault::NonFiniteMeasurement));
    assert_eq!(
        out.tau,
        SVector::<f64, NV>::zeros(),
        "no gravity compensation without q"
    );
    m.q[6] = -1.4;
    m.t = f64::NAN;
    assert_eq!(
        c.step(&m, &reference).status.fault,
        Some(Fault::NonFiniteMeasurement)
    );
    let counters = c.step(&at_rest(q_home(), 0.0), &reference).status.counters;
    assert_eq!(counters.rejected_measurements, 3);
    assert_eq!((counters.faults, counters.ticks), (3, 4));
}

#[test]
fn an_absurd_jump_gives_the_safe_command_at_the_last_believed_state() {
    let mut c = controller(config(), Standard);
    let q = q_home();
    let reference = hold(&q);
    assert_eq!(c.step(&at_rest(q, 0.0), &reference).status.fault, None);
    let mut jumped = at_rest(q, 0.01);
    jumped.q[4] += 1.0;
    let out = c.step(&jumped, &reference);
    assert_eq!(out.status.fault, Some(Fault::MeasurementJump));
    assert_eq!(out.tau, config().torque_limits.clamp(&gravity(&q)));
    let mut fast = at_rest(jumped.q, 0.02);
    fast.v[0] = 3.0;
    assert_eq!(
        c.step(&fast, &reference).status.fault,
        Some(Fault::MeasurementJump)
    );
    // The jumped reading is believed from the next tick on (a persistent change, not a spike).
    let out = c.step(&Measurement { t: 0.03, ..fast }, &reference);
    assert_eq!(out.status.fault, None);
}

/// An estimator that refuses every update.
struct Failing;

impl Estimator<EX> for Failing {
    fn update(&mut self, _: &Observation<EX>, _: f64) -> Result<Estimate, EstimatorError> {
        Err(EstimatorError::InvalidTimeStep)
    }
    fn estimate(&self) -> Estimate {
        Standard::ESTIMATE
    }
    fn reset(&mut self) {}
}

#[test]
fn estimator_failure_gives_the_safe_command() {
    let mut c = controller(config(), Failing);
    let q = q_home();
    let out = c.step(&at_rest(q, 0.0), &hold(&q));
    assert_eq!(
        out.status.fault,
        Some(Fault::Estimator(EstimatorError::InvalidTimeStep))
    );
    assert_eq!(out.tau, config().torque_limits.clamp(&gravity(&q)));
    assert_eq!(out.status.counters.estimator_failures, 1);
    assert_eq!(out.status.solver, None);
}

#[test]
fn non_finite_reference_gives_the_safe_command() {
    let mut c = controller(config(), Standard);
    let mut reference = hold(&q_home());
    reference.ee.twist.linear.x = f64::NAN;
    let out = c.step(&at_rest(q_home(), 0.0), &reference);
    assert_eq!(out.status.fault, Some(Fault::NonFiniteReference));
}

#[test]
fn bad_configurations_are_refused() {
    let mut bad = config();
    bad.weights.control = 0.0;
    let build = |c: Config<NV, EX>| {
        Controller::<_, NV, NX, EX, H>::new(&MOBILE_IIWA14, ee(), c, Standard)
            .map(|_| ())
            .err()
    };
    assert_eq!(build(bad), Some(ConfigError::Weights));
    let mut bad = config();
    bad.torque_limits.lower[3] = 1.0;
    assert_eq!(build(bad), Some(ConfigError::TorqueLimits));
    let mut bad = config();
    bad.node_dt = f64::NAN;
    assert_eq!(build(bad), Some(ConfigError::TimeStep));
    let mut bad = config();
    bad.max_iterations = 0;
    assert_eq!(build(bad), Some(ConfigError::Iterations));
    for steps in [0, 11] {
        let mut bad = config();
        bad.line_search_steps = steps;
        assert_eq!(build(bad), Some(ConfigError::LineSearch));
    }
    let mut bad = config();
    bad.gains.kd[2] = -1.0;
    assert_eq!(build(bad), Some(ConfigError::Gains));
    for horizon in [0, H + 1] {
        let mut bad = config();
        bad.horizon = horizon;
        let capacity = H;
        assert_eq!(
            build(bad),
            Some(ConfigError::Horizon(InvalidHorizon { horizon, capacity }))
        );
    }
    for share in [-0.1, 1.5, f64::NAN] {
        let mut bad = config();
        bad.contact_share[1] = share;
        assert_eq!(build(bad), Some(ConfigError::ContactShare));
    }
    let c = Controller::<_, NV, NX, EX, H>::new(&MOBILE_IIWA14, 999, config(), Standard);
    assert_eq!(c.map(|_| ()).err(), Some(ConfigError::UnknownFrame));
}

/// A blank controller (`const`: a `static` on a microcontroller) gives zero torque and
/// [`Fault::Unconfigured`] until it is configured in place; configured, it ticks bit for bit as
/// one built by `new`; a refused configuration leaves it unconfigured.
#[test]
fn a_blank_controller_is_configured_in_place() {
    let payload = || {
        let p = Params {
            mass: 3.0,
            static_force: [0.0, 0.0, 30.0],
            ..Params::ZERO
        };
        Fixed::new(p, Vector3::zeros(), &Bounds::DEFAULT).unwrap()
    };
    let reference = hold(&q_home());
    let mut blank: Box<Ctrl<Fixed>> = Box::new(Controller::blank(&MOBILE_IIWA14));
    let out = blank.step(&at_rest(q_home(), 0.0), &reference);
    assert_eq!(out.status.fault, Some(Fault::Unconfigured));
    assert_eq!(out.tau, SVector::<f64, NV>::zeros());
    let mut bad = config();
    bad.period = 0.0;
    assert_eq!(
        blank.configure(ee(), bad, payload()),
        Err(ConfigError::TimeStep)
    );
    assert!(blank.estimator().is_none());
    blank.configure(ee(), config(), payload()).unwrap();
    let mut built = controller(config(), payload());
    let mut q = q_home();
    for k in 0..3 {
        let m = at_rest(q, k as f64 / 150.0);
        let (a, b) = (blank.step(&m, &reference), built.step(&m, &reference));
        assert_eq!(a.status.fault, None);
        assert_eq!(a.tau, b.tau);
        assert_eq!(blank.solver().trajectory(), built.solver().trajectory());
        q = blank.solver().trajectory().xs()[1]
            .fixed_rows::<NV>(0)
            .into_owned();
    }
    assert_eq!((blank.counters().ticks, blank.counters().faults), (4, 1));
    assert_eq!(
        blank.configure(999, config(), payload()),
        Err(ConfigError::UnknownFrame)
    );
    let out = blank.step(&at_rest(q, 0.1), &reference);
    assert_eq!(out.status.fault, Some(Fault::Unconfigured));
}

/// The horizon is the configuration's, up to the capacity: a controller of capacity 12 run at
/// `H` nodes ticks bit for bit as one of capacity `H`, and reconfigured to 12 nodes it plans
/// over 12.
#[test]
fn the_horizon_runs_up_to_the_capacity() {
    let reference = hold(&q_home());
    let mut roomy = Box::new(
        Controller::<_, NV, NX, EX, 12>::new(&MOBILE_IIWA14, ee(), config(), Standard).unwrap(),
    );
    let mut exact = controller(config(), Standard);
    let mut q = q_home();
    for k in 0..3 {
        let m = at_rest(q, k as f64 / 150.0);
        let (a, b) = (roomy.step(&m, &reference), exact.step(&m, &reference));
        assert_eq!(a.status.fault, None);
        assert_eq!((a.tau, a.status.solver), (b.tau, b.status.solver));
        let (a, b) = (roomy.solver().trajectory(), exact.solver().trajectory());
        assert_eq!(
            (a.xs(), a.us(), a.x_terminal),
            (b.xs(), b.us(), b.x_terminal)
        );
        q = a.xs()[1].fixed_rows::<NV>(0).into_owned();
    }
    let long = Config {
        horizon: 12,
        ..config()
    };
    roomy.configure(ee(), long, Standard).unwrap();
    let out = roomy.step(&at_rest(q_home(), 0.0), &reference);
    assert_eq!(out.status.fault, None);
    assert_eq!(roomy.problem().running().len(), 12);
    assert_eq!(roomy.solver().trajectory().horizon(), 12);
}

/// The end-effector Jacobian at `q` in the local world-aligned frame (the frame of λ).
fn ee_jacobian(q: &SVector<f64, NV>) -> nalgebra::SMatrix<f64, 6, NV> {
    let mut data = Box::new(Data::new());
    *frame_jacobian(
        &MOBILE_IIWA14,
        &mut data,
        q,
        ee(),
        ReferenceFrame::LocalWorldAligned,
    )
    .unwrap()
}

/// With the true payload handed to the controller, the plan at rest on the reference holds the
/// robot and the payload: `τ₀ = g(q) + J_linᵀ (0, 0, m g)`, computed here independently of the
/// contact model. A wrench of the wrong sign would need the opposite correction.
#[test]
fn oracle_torque_is_gravity_compensation_of_robot_and_payload() {
    let mass = 5.0;
    let payload = Params {
        mass,
        inertia: [0.01; 3],
        static_force: [0.0, 0.0, mass * 9.81],
        ..Params::ZERO
    };
    let oracle = Fixed::new(payload, Vector3::zeros(), &Bounds::DEFAULT).unwrap();
    let mut cfg = config();
    cfg.cold_iterations = 50;
    let mut c = controller(cfg, oracle);
    let q = q_home();
    let reference = hold(&q);
    let j = ee_jacobian(&q);
    let lift = Vector6::new(0.0, 0.0, mass * 9.81, 0.0, 0.0, 0.0);
    let expected = gravity(&q) + j.transpose() * lift;
    for tick in 0..3 {
        let out = c.step(&at_rest(q, tick as f64 / 150.0), &reference);
        assert_eq!(out.status.fault, None);
        let err = (out.tau - expected).amax();
        assert!(err < 1e-6, "tick {tick}: {} vs {}", out.tau, expected);
        assert_eq!(out.status.estimate.params, payload);
    }
    // The payload's share is large: robot-only gravity compensation is far from it.
    assert!((gravity(&q) - expected).amax() > 5.0);
    let mut standard = controller(cfg, Standard);
    let out = standard.step(&at_rest(q, 0.0), &reference);
    assert!((out.tau - gravity(&q)).amax() < 1e-6);
}

/// A share `s` of the contact's load on a joint scales what its torque carries of
/// `J_eeᵀ λ_c`: with a known payload pulled sideways at rest, the oracle's torque is
/// `g(q) + s ∘ J_linᵀ f_s`, so the base of an admittance (share 0) is left with the robot's own
/// gravity torque (zero on its planar joints) and a half share carries half the load.
#[test]
fn a_joints_contact_share_scales_the_contact_load_it_carries() {
    let mass = 5.0;
    let static_force = [-20.0, 5.0, mass * 9.81];
    let payload = Params {
        mass,
        static_force,
        ..Params::ZERO
    };
    let q = q_home();
    let [fx, fy, fz] = static_force;
    let load = ee_jacobian(&q).transpose() * Vector6::new(fx, fy, fz, 0.0, 0.0, 0.0);
    let mut share = SVector::<f64, NV>::repeat(1.0);
    share.fixed_rows_mut::<3>(0).fill(0.0);
    share[4] = 0.5;
    let mut cfg = config();
    cfg.cold_iterations = 50;
    cfg.contact_share = share;
    let oracle = Fixed::new(payload, Vector3::zeros(), &Bounds::DEFAULT).unwrap();
    let mut c = controller(cfg, oracle);
    let out = c.step(&at_rest(q, 0.0), &hold(&q));
    assert_eq!(out.status.fault, None);
    let expected = gravity(&q) + share.component_mul(&load);
    assert!(
        (out.tau - expected).amax() < 1e-6,
        "{} vs {expected}",
        out.tau
    );
    // The load is on the base and the shoulder: the shares change the command there.
    assert!(
        load[0].abs() > 10.0 && load[1].abs() > 1.0 && load[4].abs() > 1.0,
        "{load}"
    );
}

/// The control regularisation's reference is the torque that holds the reference's
/// configuration at rest, `g(q_d) + Jᵀ λ_s`, whatever the reference's speed: eq. (3)'s inertial
/// and PD terms, which vanish at rest, stay out of it (they once entered as
/// `H_env (ẍ_d + K_D ν_d)`, evaluated at `v = 0` against the moving reference).
#[test]
fn holding_torque_is_the_static_wrench_at_any_reference_speed() {
    let mass = 12.0;
    let payload = Params {
        mass,
        inertia: [0.02; 3],
        static_force: [0.0, 0.0, mass * 9.81],
        ..Params::ZERO
    };
    let offset = Vector3::new(0.0, 0.0, 0.05);
    let oracle = Fixed::new(payload, offset, &Bounds::DEFAULT).unwrap();
    let mut c = controller(config(), oracle);
    let q = q_home();
    let mut reference = hold(&q);
    reference.v = SVector::repeat(0.3);
    reference.ee.twist =
        crate::spatial::Motion::new(Vector3::new(0.3, -0.2, 0.1), Vector3::new(0.0, 0.2, -0.4));
    reference.ee.acceleration =
        crate::spatial::Motion::new(Vector3::new(-0.5, 0.4, 0.2), Vector3::new(0.6, 0.0, 0.3));
    let out = c.step(&at_rest(q, 0.0), &reference);
    assert_eq!(out.status.fault, None);
    let j = ee_jacobian(&q);
    let rotation = reference.ee.placement.rotation;
    let lambda_s = out.status.estimate.environment.static_wrench(&rotation);
    assert!(lambda_s.fixed_rows::<3>(3).amax() > 1e-3, "a moment too");
    let expected = gravity(&q) + j.transpose() * lambda_s;
    for node in c.problem().running() {
        let err = (node.costs.1.reference - expected).amax();
        assert!(err < 1e-9, "{} vs {}", node.costs.1.reference, expected);
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]

    /// Whatever finite state is measured, with tight limits, the torque is finite and within
    /// them, and the tick does not panic.
    #[test]
    fn torques_stay_within_the_limits(
        q in proptest::collection::vec(-3.0..3.0f64, NV),
        v in proptest::collection::vec(-4.0..4.0f64, NV),
        dq in proptest::collection::vec(-0.05..0.05f64, NV),
        t in 0.0..100.0f64,
        limit in 1.0..30.0f64,
    ) {
        let mut cfg = config();
        cfg.torque_limits.lower = SVector::repeat(-limit);
        cfg.torque_limits.upper = SVector::repeat(limit);
        cfg.jump = JumpLimits::NONE;
        let payload = Params { mass: 3.0, static_force: [0.0, 0.0, 30.0], ..Params::ZERO };
        let oracle = Fixed::new(payload, Vector3::zeros(), &Bounds::DEFAULT).unwrap();
        let mut c = controller(cfg, oracle);
        let reference = hold(&q_home());
        let q = SVector::from_column_slice(&q);
        let v = SVector::from_column_slice(&v);
        for k in 0..2 {
            let m = Measurement { q: q + SVector::from_column_slice(&dq) * k as f64, v, t };
            let out = c.step(&m, &reference);
            prop_assert!(out.tau.iter().all(|x| x.is_finite()));
            prop_assert!(cfg.torque_limits.contains(&out.tau), "{}", out.tau);
        }
    }
}

#[test]
fn a_warm_tick_bounds_its_line_search_and_a_cold_one_does_not() {
    let mut short = config();
    short.line_search_steps = 2;
    let mut c = controller(short, Standard);
    let reference = hold(&q_home());
    let steps = |c: &Ctrl<Standard>| c.solver().settings.line_search_steps;
    c.step(&at_rest(q_home(), 0.0), &reference);
    assert_eq!(steps(&c), Settings::box_fddp().line_search_steps);
    c.step(&at_rest(q_home(), 1.0 / 150.0), &reference);
    assert_eq!(steps(&c), 2);
}

/// Two held configurations, the second from time `at` (s) on.
struct Step {
    before: NodeReference<NV>,
    after: NodeReference<NV>,
    at: f64,
}

impl Reference<NV> for Step {
    fn at(&self, t: f64) -> NodeReference<NV> {
        if t < self.at { self.before } else { self.after }
    }
}

/// Ticks whose line search accepted no step among `ticks` ticks of a controller with `LONG`
/// nodes of 10 ms and an inertial environment (13 kg, 1 kg·m², the controller bench's gmL-MPC
/// estimate), closed on its own prediction, while the reference steps at `at` (s).
fn stalled_ticks_after_a_reference_step<const LONG: usize>(ticks: usize, at: f64) -> usize {
    // The controller (about 1.9 MB at 50 nodes) is built on the stack before it is boxed.
    let run = move || {
        let payload = Params {
            mass: 13.0,
            inertia: [1.0; 3],
            static_force: [0.0, 0.0, 13.0 * 9.81],
            ..Params::ZERO
        };
        let estimate = Fixed::new(payload, Vector3::zeros(), &Bounds::DEFAULT).unwrap();
        let mut cfg = config();
        (cfg.node_dt, cfg.period, cfg.cold_iterations) = (0.01, 0.01, 20);
        cfg.horizon = LONG;
        cfg.jump = JumpLimits::NONE;
        let mut c = Box::new(
            Controller::<_, NV, NX, EX, LONG>::new(&MOBILE_IIWA14, ee(), cfg, estimate).unwrap(),
        );
        let mut q = q_home();
        q[3] += 0.4;
        q[5] -= 0.3;
        let reference = Step {
            before: hold(&q_home()),
            after: hold(&q),
            at,
        };
        let mut x = SVector::<f64, NX>::zeros();
        x.fixed_rows_mut::<NV>(0).copy_from(&q_home());
        let mut stalled = 0;
        for tick in 0..ticks {
            let m = Measurement {
                q: x.fixed_rows::<NV>(0).into_owned(),
                v: x.fixed_rows::<NV>(NV).into_owned(),
                t: tick as f64 * 0.01,
            };
            let out = c.step(&m, &reference);
            assert_eq!(out.status.fault, None, "tick {tick}");
            stalled += usize::from(out.status.solver.is_some_and(|s| s.accepted == 0));
            x = c.solver().trajectory().xs()[1];
        }
        stalled
    };
    std::thread::Builder::new()
        .stack_size(32 << 20)
        .spawn(run)
        .unwrap()
        .join()
        .unwrap()
}

/// A reference step entering a 0.5 s horizon (50 nodes): eq. (4)'s `H_env K_P e` pushes hard
/// on the plan's end, far from the stepped reference. The warm start's new last node holds its
/// velocity under that node's dynamics, so every tick accepts a step; repeating the last
/// control opened a gap at the end of the warm start (110–213, ∞-norm), after which 28 of
/// these 40 ticks accepted no step, with a line search of 4 steps or of 10.
#[test]
fn a_reference_step_entering_the_horizon_does_not_stall_the_line_search() {
    assert_eq!(stalled_ticks_after_a_reference_step::<50>(40, 0.6), 0);
}

/// The same step on a 5-node horizon: from a feasible warm start the plan needs steps of
/// 1/16, which Crocoddyl's ten-step line search finds on every tick; stopped at ⅛ (4 steps)
/// it rejected 47 of these 60 ticks and the plan drifted away from the reference (53 with ten
/// steps and the repeated last control).
#[test]
fn a_short_horizon_after_a_reference_step_finds_its_short_steps() {
    assert_eq!(stalled_ticks_after_a_reference_step::<5>(60, 0.1), 0);
}
