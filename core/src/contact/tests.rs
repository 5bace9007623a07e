//! Central finite-difference checks of every derivative of the contact model on the test tree
//! and both mobile manipulators, and the physical checks of the wrench's entry into the
//! dynamics (static force, payload at rest).

use nalgebra::{SMatrix, SVector, Vector3, Vector6};
use std::boxed::Box;

use super::task_error::{jlog3, pose_error};
use super::*;
use crate::algorithms::test_model::{TIP, TREE, rel_err};
use crate::algorithms::{
    ReferenceFrame, aba_derivatives_fext, aba_derivatives_state_fext, aba_fext, aba_state_fext,
    forward_kinematics_acc, frame_jacobian, generalized_gravity, rnea_fext,
};
use crate::multibody::{Data, Model};
use crate::robots::{MOBILE_IIWA14, MOBILE_PANDA};
use crate::spatial::{Motion, Se3, exp3, log3};

const H: f64 = 1e-6;
const TOL: f64 = 1e-6;

/// Deterministic uniform numbers in `[-bound, bound]` (xorshift64).
struct Rng(u64);

impl Rng {
    fn next(&mut self, bound: f64) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        ((self.0 >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0) * bound
    }
    fn vector<const R: usize>(&mut self, bound: f64) -> SVector<f64, R> {
        SVector::from_fn(|_, _| self.next(bound))
    }
}

/// Central differences of `f` at `x`.
fn fd<const NV: usize, const R: usize>(
    x: &SVector<f64, NV>,
    mut f: impl FnMut(&SVector<f64, NV>) -> SVector<f64, R>,
) -> SMatrix<f64, R, NV> {
    let mut d = SMatrix::<f64, R, NV>::zeros();
    for k in 0..NV {
        let mut e = SVector::<f64, NV>::zeros();
        e[k] = H;
        d.set_column(k, &((f(&(x + e)) - f(&(x - e))) / (2.0 * H)));
    }
    d
}

fn state_at<const NV: usize>(
    model: &Model<NV>,
    data: &mut Data<NV>,
    frame: usize,
    q: &SVector<f64, NV>,
    v: &SVector<f64, NV>,
) -> FrameState<NV> {
    forward_kinematics_acc(model, data, q, v, &SVector::zeros());
    FrameState::from_data(model, data, frame).unwrap()
}

fn environment() -> SmdEnvironment {
    SmdEnvironment {
        inertia: Vector6::new(3.0, 3.0, 3.0, 0.2, 0.3, 0.4),
        damping: Vector6::new(20.0, 25.0, 30.0, 2.0, 3.0, 4.0),
        stiffness: Vector6::new(300.0, 200.0, 100.0, 10.0, 20.0, 30.0),
        static_force: Vector3::new(5.0, -8.0, 60.0),
        static_offset: Vector3::new(0.03, -0.05, 0.12),
    }
}

fn gains() -> PdGains {
    PdGains::new(
        Vector6::new(100.0, 90.0, 80.0, 50.0, 40.0, 30.0),
        Vector6::new(20.0, 19.0, 18.0, 14.0, 13.0, 12.0),
    )
    .unwrap()
}

/// A random state, and a reference within half a radian and 0.3 m of the frame there.
fn sample<const NV: usize>(
    model: &Model<NV>,
    frame: usize,
    rng: &mut Rng,
) -> (SVector<f64, NV>, SVector<f64, NV>, FrameReference) {
    let q = rng.vector::<NV>(1.5);
    let v = rng.vector::<NV>(1.0);
    let mut data = Box::new(Data::<NV>::new());
    let s = state_at(model, &mut data, frame, &q, &v);
    let placement = Se3::new(
        exp3(&rng.vector::<3>(0.3)) * s.motion.placement.rotation,
        s.motion.placement.translation + rng.vector::<3>(0.3),
    );
    let reference = FrameReference {
        placement,
        twist: Motion::from_vector(&rng.vector::<6>(0.5)),
        acceleration: Motion::from_vector(&rng.vector::<6>(1.0)),
    };
    (q, v, reference)
}

fn contact<const NV: usize>(model: &Model<NV>, frame: usize) -> EeContact<'_, NV> {
    EeContact {
        model,
        frame_id: frame,
        environment: environment(),
        gains: gains(),
    }
}

/// Every derivative of the module on one model and frame, at a few random states.
fn check_derivatives<const NV: usize>(model: &Model<NV>, frame: usize, seed: u64) {
    let mut rng = Rng(seed);
    let mut data = Box::new(Data::<NV>::new());
    let mut scratch = Box::new(Data::<NV>::new());
    let env = environment();
    let pd = gains();
    for _ in 0..3 {
        let (q, v, reference) = sample(model, frame, &mut rng);
        let s = state_at(model, &mut data, frame, &q, &v);
        let err = FrameErrors::new(&s, &reference).unwrap();
        // Frame state: J against `frame_jacobian`, ∂ν/∂q and ∂e/∂q, ∂ė/∂(q, v) by differences.
        let j = *frame_jacobian(
            model,
            &mut scratch,
            &q,
            frame,
            ReferenceFrame::LocalWorldAligned,
        )
        .unwrap();
        assert!(rel_err(&s.jacobian, &j) < 1e-12);
        let twist = |q: &SVector<f64, NV>, v: &SVector<f64, NV>, d: &mut Data<NV>| {
            state_at(model, d, frame, q, v).motion.twist.to_vector()
        };
        let fd_twist = fd(&q, |x| twist(x, &v, &mut scratch));
        assert!(rel_err(&s.twist_dq, &fd_twist) < TOL, "∂ν/∂q");
        let errors = |q: &SVector<f64, NV>, v: &SVector<f64, NV>, d: &mut Data<NV>| {
            FrameErrors::new(&state_at(model, d, frame, q, v), &reference).unwrap()
        };
        let fd_pose = fd(&q, |x| errors(x, &v, &mut scratch).value.pose);
        assert!(rel_err(&err.pose_dq, &fd_pose) < TOL, "∂e/∂q");
        let fd_de_q = fd(&q, |x| errors(x, &v, &mut scratch).value.twist);
        let fd_de_v = fd(&v, |x| errors(&q, x, &mut scratch).value.twist);
        assert!(rel_err(&-s.twist_dq, &fd_de_q) < TOL, "∂ė/∂q");
        assert!(rel_err(&-s.jacobian, &fd_de_v) < TOL, "∂ė/∂v");
        // The wrench.
        let (dl_dq, dl_dv) = env.wrench_derivatives(&pd, &s, &err).unwrap();
        let wrench = |q: &SVector<f64, NV>, v: &SVector<f64, NV>, d: &mut Data<NV>| {
            let s = state_at(model, d, frame, q, v);
            let e = TrackingErrors::new(&s.motion, &reference).unwrap();
            env.wrench(&pd, &s.motion, &e, &reference).unwrap()
        };
        let fd_l_q = fd(&q, |x| wrench(x, &v, &mut scratch));
        let fd_l_v = fd(&v, |x| wrench(&q, x, &mut scratch));
        assert!(rel_err(&dl_dq, &fd_l_q) < TOL, "∂λ/∂q");
        assert!(rel_err(&dl_dv, &fd_l_v) < TOL, "∂λ/∂v");
        // Forward dynamics with the contact force.
        let c = contact(model, frame);
        let tau = rng.vector::<NV>(20.0);
        let qdd = |q: &SVector<f64, NV>, v: &SVector<f64, NV>, d: &mut Data<NV>| {
            let (_, fext) = c.calc(d, q, v, &reference).unwrap();
            *aba_fext(model, d, q, v, &tau, &fext)
        };
        let (lambda, fext) = c.calc(&mut data, &q, &v, &reference).unwrap();
        aba_derivatives_fext(model, &mut data, &q, &v, &tau, &fext).unwrap();
        let (at, fext_there) = c.linearise_from_data(&data, &reference).unwrap();
        assert!(at.lambda == lambda && fext_there == fext);
        c.add_inverse_dynamics_derivatives(&mut data, &at).unwrap();
        let (dq, dv) = (-(data.minv * data.dtau_dq), -(data.minv * data.dtau_dv));
        let fd_a_q = fd(&q, |x| qdd(x, &v, &mut scratch));
        let fd_a_v = fd(&v, |x| qdd(&q, x, &mut scratch));
        assert!(rel_err(&dq, &fd_a_q) < TOL, "∂q̈/∂q");
        assert!(rel_err(&dv, &fd_a_v) < TOL, "∂q̈/∂v");
        // The same on the algorithms' own kinematic pass, with the contact terms folded into
        // the one M⁻¹ product.
        let mut fresh = Box::new(Data::<NV>::new());
        let at = aba_derivatives_state_fext(
            model,
            &mut fresh,
            &q,
            &v,
            &tau,
            |d| c.linearise_from_data(d, &reference),
            |d, at| c.add_inverse_dynamics_derivatives(d, at),
        )
        .unwrap();
        assert!(at.lambda == lambda);
        assert!(fresh.dtau_dq == data.dtau_dq && fresh.dtau_dv == data.dtau_dv);
        assert!(rel_err(&fresh.ddq_dq, &dq) < 1e-12 && rel_err(&fresh.ddq_dv, &dv) < 1e-12);
        let by = aba_state_fext(model, &mut fresh, &q, &v, &tau, |d| {
            c.calc_from_data(d, &reference)
        });
        assert!(by == Ok(lambda) && fresh.ddq == qdd(&q, &v, &mut scratch));
    }
}

#[test]
fn derivatives_match_finite_differences_on_the_test_tree() {
    check_derivatives(&TREE, TIP, 0x9e37_79b9_7f4a_7c15);
}

#[test]
fn derivatives_match_finite_differences_on_mobile_iiwa14() {
    check_derivatives(&MOBILE_IIWA14, MOBILE_IIWA14.frame_index("ee").unwrap(), 7);
}

#[test]
fn derivatives_match_finite_differences_on_mobile_panda() {
    check_derivatives(&MOBILE_PANDA, MOBILE_PANDA.frame_index("ee").unwrap(), 11);
}

#[test]
fn jlog3_is_the_derivative_of_log3_under_right_perturbation() {
    let mut rng = Rng(3);
    for scale in [1e-6, 0.5, 2.5] {
        let w = rng.vector::<3>(1.0).normalize() * scale;
        let r = exp3(&w);
        let numeric = fd(&nalgebra::Vector3::zeros(), |d| log3(&(r * exp3(d))));
        assert!(rel_err(&jlog3(&w), &numeric) < TOL);
    }
}

#[test]
fn pose_error_is_zero_at_the_reference_and_desired_minus_actual() {
    let a = Se3::new(
        exp3(&Vector3::new(0.1, -0.2, 0.3)),
        Vector3::new(1.0, 2.0, 3.0),
    );
    assert_eq!(pose_error(&a, &a), Vector6::zeros());
    let d = Se3::new(
        exp3(&Vector3::new(0.0, 0.0, 0.2)) * a.rotation,
        a.translation + Vector3::x(),
    );
    let e = pose_error(&a, &d);
    assert!((e - Vector6::new(1.0, 0.0, 0.0, 0.0, 0.0, 0.2)).amax() < 1e-12);
}

#[test]
fn no_environment_gives_no_wrench() {
    let frame = MOBILE_IIWA14.frame_index("ee").unwrap();
    let mut c = contact(&MOBILE_IIWA14, frame);
    c.environment = SmdEnvironment::NONE;
    let (q, v, reference) = sample(&MOBILE_IIWA14, frame, &mut Rng(5));
    let mut data = Box::new(Data::new());
    let (lambda, fext) = c.calc(&mut data, &q, &v, &reference).unwrap();
    assert_eq!(lambda, Vector6::zeros());
    assert!(fext.iter().all(|f| f.to_vector() == Vector6::zeros()));
}

/// With `H = B = K = 0` only `λ_s` acts and the motors must supply `+J_eeᵀ λ_s`.
#[test]
fn static_force_maps_to_jacobian_transpose_torques() {
    for (model, seed) in [(&MOBILE_IIWA14, 1), (&MOBILE_PANDA, 2)] {
        let frame = model.frame_index("ee").unwrap();
        let mut c = contact(model, frame);
        c.environment.inertia = Vector6::zeros();
        c.environment.damping = Vector6::zeros();
        c.environment.stiffness = Vector6::zeros();
        let (q, v, reference) = sample(model, frame, &mut Rng(seed));
        let mut data = Box::new(Data::new());
        let (lambda, fext) = c.calc(&mut data, &q, &v, &reference).unwrap();
        let rotation = FrameMotion::from_data(model, &data, frame)
            .unwrap()
            .placement
            .rotation;
        assert_eq!(lambda, c.environment.static_wrench(&rotation));
        let z = SVector::zeros();
        let tau = *rnea_fext(model, &mut data, &q, &z, &z, &fext);
        let g = *generalized_gravity(model, &mut data, &q);
        let j = *frame_jacobian(
            model,
            &mut data,
            &q,
            frame,
            ReferenceFrame::LocalWorldAligned,
        )
        .unwrap();
        assert!(rel_err(&(tau - g), &(j.transpose() * lambda)) < 1e-12);
    }
}

/// `model` whose body carrying frame `frame` also carries a point mass `mass` at `com_in_ee`
/// (frame axes), written out by hand: mass and centre of mass only, all that gravity sees.
fn with_point_mass(
    model: &Model<10>,
    frame: usize,
    mass: f64,
    com_in_ee: &Vector3<f64>,
) -> Model<10> {
    let ee = model.frames[frame];
    let mut loaded = *model;
    let body = &mut loaded.joints[ee.joint].inertia;
    let com = Se3::from_placement(&ee.placement).act_point(com_in_ee);
    let total = body.mass + mass;
    for k in 0..3 {
        body.com[k] = (body.com[k] * body.mass + com[k] * mass) / total;
    }
    body.mass = total;
    loaded
}

/// A 12 kg payload held at rest, modelled as `H` with its mass and `f_s = −m g` at its centre
/// of mass, needs the torques of the robot whose last body carries the payload.
#[test]
fn payload_at_rest_equals_payload_on_the_last_body() {
    let mass = 12.0;
    let com_in_ee = Vector3::new(0.02, -0.03, 0.1);
    for (model, seed) in [(&MOBILE_IIWA14, 3), (&MOBILE_PANDA, 4)] {
        let frame = model.frame_index("ee").unwrap();
        let g = Vector3::from(model.gravity);
        let environment = SmdEnvironment::new(
            mass,
            Vector3::new(0.02, 0.02, 0.02),
            40.0,
            500.0,
            -g * mass,
            com_in_ee,
        )
        .unwrap();
        let c = EeContact {
            model,
            frame_id: frame,
            environment,
            gains: gains(),
        };
        let loaded = with_point_mass(model, frame, mass, &com_in_ee);
        let q = Rng(seed).vector::<10>(1.5);
        let z = SVector::zeros();
        let mut data = Box::new(Data::new());
        forward_kinematics_acc(model, &mut data, &q, &z, &z);
        let here = FrameMotion::from_data(model, &data, frame)
            .unwrap()
            .placement;
        let (_, fext) = c
            .calc(&mut data, &q, &z, &FrameReference::at_rest(here))
            .unwrap();
        let tau = *rnea_fext(model, &mut data, &q, &z, &z, &fext);
        let expected = *generalized_gravity(&loaded, &mut data, &q);
        assert!(rel_err(&tau, &expected) < 1e-12, "{tau} vs {expected}");
    }
}

/// A payload's `H_env` split off as a rigid body: nothing is left of it as a wrench (no
/// inertia, `f_s + m g = 0`), and the robot carrying the body needs the torques at rest of
/// the robot whose last body carries the payload, at any end-effector rotation.
#[test]
fn a_payload_split_off_as_a_rigid_body_is_the_payload() {
    let mass = 7.0;
    let com_in_ee = Vector3::new(0.02, -0.03, 0.1);
    for (model, seed) in [(&MOBILE_IIWA14, 5), (&MOBILE_PANDA, 6)] {
        let frame = model.frame_index("ee").unwrap();
        let g = Vector3::from(model.gravity);
        let environment =
            SmdEnvironment::new(mass, Vector3::zeros(), 0.0, 0.0, -g * mass, com_in_ee).unwrap();
        let q = Rng(seed).vector::<10>(1.5);
        let mut data = Box::new(Data::new());
        let z = SVector::zeros();
        forward_kinematics_acc(model, &mut data, &q, &z, &z);
        let rotation = FrameMotion::from_data(model, &data, frame)
            .unwrap()
            .placement
            .rotation;
        let (body, rest) = environment.split_rigid_body(&rotation, &g);
        assert_eq!(rest.inertia, Vector6::zeros());
        assert!(rest.static_force.norm() < 1e-12, "{}", rest.static_force);
        let carrying = model.with_rigid_body(frame, &body).unwrap();
        let loaded = with_point_mass(model, frame, mass, &com_in_ee);
        let tau = *generalized_gravity(&carrying, &mut data, &q);
        let expected = *generalized_gravity(&loaded, &mut data, &q);
        assert!(rel_err(&tau, &expected) < 1e-12, "{tau} vs {expected}");
    }
}

#[test]
fn invalid_parameters_and_non_finite_input_are_errors() {
    let bad = Vector6::new(1.0, 1.0, 0.0, 1.0, 1.0, 1.0);
    assert_eq!(PdGains::new(bad, bad).err(), Some(Error::InvalidParameter));
    let z = Vector3::zeros();
    assert_eq!(
        SmdEnvironment::new(-1.0, z, 0.0, 0.0, z, z).err(),
        Some(Error::InvalidParameter)
    );
    assert_eq!(
        SmdEnvironment::new(1.0, z, f64::NAN, 0.0, z, z).err(),
        Some(Error::InvalidParameter)
    );
    let frame = MOBILE_IIWA14.frame_index("ee").unwrap();
    let c = contact(&MOBILE_IIWA14, frame);
    let (mut q, v, mut reference) = sample(&MOBILE_IIWA14, frame, &mut Rng(9));
    let mut data = Box::new(Data::new());
    q[4] = f64::NAN;
    assert_eq!(
        c.calc(&mut data, &q, &v, &reference).err(),
        Some(Error::NonFinite)
    );
    q[4] = 0.0;
    reference.twist.linear.x = f64::INFINITY;
    assert_eq!(
        c.calc(&mut data, &q, &v, &reference).err(),
        Some(Error::NonFinite)
    );
    let mut c = c;
    c.frame_id = 999;
    assert!(matches!(
        c.calc(&mut data, &q, &v, &FrameReference::at_rest(Se3::IDENTITY)),
        Err(Error::Algorithm(_))
    ));
}
