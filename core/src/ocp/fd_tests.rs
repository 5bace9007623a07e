//! Central finite differences of every cost term and of the action models (Crocoddyl's
//! `ActionModelNumDiff` check): first derivatives exactly, Hessians as Gauss–Newton.

use std::boxed::Box;

use nalgebra::{SMatrix, SVector, Vector3};

use super::*;
use crate::contact::{EeContact, FrameReference, PdGains, SmdEnvironment};
use crate::multibody::Model;
use crate::robots::MOBILE_IIWA14;
use crate::spatial::{Motion, Se3, exp3};

const NV: usize = 10;
const NX: usize = 20;
const NU: usize = 10;
/// Central-difference step: large accelerations at these states make round-off dominate below it.
const STEP: f64 = 1e-5;

fn model() -> (&'static Model<NV>, usize) {
    let m: &'static Model<NV> = &MOBILE_IIWA14;
    (m, m.frame_index("ee").unwrap())
}

/// A deterministic, moderately generic state and control.
fn point(seed: f64) -> (SVector<f64, NX>, SVector<f64, NU>) {
    let x = SVector::from_fn(|i, _| 0.7 * libm::sin(1.3 * i as f64 + seed));
    let u = SVector::from_fn(|i, _| 20.0 * libm::cos(0.9 * i as f64 + seed));
    (x, u)
}

fn close<const R: usize, const C: usize>(
    a: &SMatrix<f64, R, C>,
    b: &SMatrix<f64, R, C>,
    tol: f64,
    what: &str,
) {
    let scale = b.amax().max(1.0);
    let err = (a - b).amax();
    assert!(
        err <= tol * scale,
        "{what}: error {err:e} (scale {scale:e})\n{a}\n{b}"
    );
}

/// Running costs with every term; the targets and bounds put all of them in play.
type AllCosts = (
    StateRegularisation<NX>,
    ControlRegularisation<NU>,
    FrameTranslation,
    StateBounds<NX>,
);

fn all_costs() -> AllCosts {
    (
        StateRegularisation {
            weight: 0.1,
            reference: SVector::from_fn(|i, _| 0.1 * i as f64),
            activation: SVector::from_fn(|i, _| 1.0 + (i % 3) as f64),
        },
        ControlRegularisation {
            weight: 1e-3,
            reference: SVector::from_fn(|i, _| i as f64),
        },
        FrameTranslation {
            weight: 100.0,
            target: Vector3::new(0.9, 0.25, 0.6),
        },
        StateBounds {
            weight: 10.0,
            lower: SVector::repeat(-0.3),
            upper: SVector::repeat(0.3),
            activation: SVector::repeat(1.0),
            beta: 0.9,
        },
    )
}

fn running(integrator: Integrator) -> FreeFwdEuler<'static, AllCosts, NV, NX, NU> {
    let (model, frame_id) = model();
    FreeFwdEuler {
        model,
        frame_id,
        dt: 0.01,
        integrator,
        costs: all_costs(),
        bounds: None,
        contact: None,
    }
}

/// `Fx`, `Fu`, `Lx`, `Lu` of `m` at `(x, u)` against central differences of `calc`.
fn check_action_model(
    m: &FreeFwdEuler<'static, AllCosts, NV, NX, NU>,
    x: SVector<f64, NX>,
    u: SVector<f64, NU>,
) {
    let mut data = m.create_data();
    let mut d = ActionDerivatives::zeros();
    m.calc(&mut data, &x, &u).unwrap();
    m.calc_diff(&mut data, &x, &u, &mut d).unwrap();
    let mut eval = |x: &SVector<f64, NX>, u: &SVector<f64, NU>| m.calc(&mut data, x, u).unwrap();
    let mut fx = SMatrix::<f64, NX, NX>::zeros();
    let mut lx = SVector::<f64, NX>::zeros();
    for j in 0..NX {
        let mut e = SVector::<f64, NX>::zeros();
        e[j] = STEP;
        let (xp, cp) = eval(&(x + e), &u);
        let (xm, cm) = eval(&(x - e), &u);
        fx.set_column(j, &((xp - xm) / (2.0 * STEP)));
        lx[j] = (cp - cm) / (2.0 * STEP);
    }
    let mut fu = SMatrix::<f64, NX, NU>::zeros();
    let mut lu = SVector::<f64, NU>::zeros();
    for j in 0..NU {
        let mut e = SVector::<f64, NU>::zeros();
        e[j] = STEP;
        let (xp, cp) = eval(&x, &(u + e));
        let (xm, cm) = eval(&x, &(u - e));
        fu.set_column(j, &((xp - xm) / (2.0 * STEP)));
        lu[j] = (cp - cm) / (2.0 * STEP);
    }
    close(&d.fx, &fx, 1e-6, "Fx");
    close(&d.fu, &fu, 1e-6, "Fu");
    close(&d.lx, &lx, 1e-6, "Lx");
    close(&d.lu, &lu, 1e-6, "Lu");
}

#[test]
fn action_model_derivatives_match_central_differences() {
    for integrator in [Integrator::SemiImplicitEuler, Integrator::ExplicitEuler] {
        for seed in [0.0, 1.0, 2.5] {
            let (x, u) = point(seed);
            check_action_model(&running(integrator), x, u);
        }
    }
}

/// A node in contact with a spring–mass–damper environment whose every term is active (mass,
/// inertia, damping, stiffness, an offset static force), tracking a moving reference.
fn running_in_contact(integrator: Integrator) -> FreeFwdEuler<'static, AllCosts, NV, NX, NU> {
    let (model, frame_id) = model();
    let environment = SmdEnvironment::new(
        7.0,
        Vector3::new(0.05, 0.08, 0.03),
        3.0,
        40.0,
        Vector3::new(1.0, -2.0, 60.0),
        Vector3::new(0.02, 0.0, 0.05),
    )
    .unwrap();
    let gains = PdGains::new(SVector::repeat(80.0), SVector::repeat(15.0)).unwrap();
    let reference = FrameReference {
        placement: Se3::new(
            exp3(&Vector3::new(0.3, -0.2, 0.1)),
            Vector3::new(0.8, 0.2, 0.7),
        ),
        twist: Motion::from_vector(&SVector::from_fn(|i, _| 0.1 * i as f64 - 0.2)),
        acceleration: Motion::from_vector(&SVector::from_fn(|i, _| 0.3 - 0.1 * i as f64)),
    };
    FreeFwdEuler {
        contact: Some(NodeContact {
            model: EeContact {
                model,
                frame_id,
                environment,
                gains,
            },
            reference,
        }),
        ..running(integrator)
    }
}

#[test]
fn action_model_in_contact_derivatives_match_central_differences() {
    for integrator in [Integrator::SemiImplicitEuler, Integrator::ExplicitEuler] {
        for seed in [0.0, 1.0] {
            let (x, u) = point(seed);
            check_action_model(&running_in_contact(integrator), x, u);
        }
    }
}

/// The contact changes the dynamics: the same node without it steps elsewhere.
#[test]
fn contact_enters_the_dynamics() {
    let (x, u) = point(0.5);
    let free = running(Integrator::SemiImplicitEuler);
    let touching = running_in_contact(Integrator::SemiImplicitEuler);
    let (next_free, _) = free.calc(&mut free.create_data(), &x, &u).unwrap();
    let (next_touching, _) = touching.calc(&mut touching.create_data(), &x, &u).unwrap();
    assert!((next_free - next_touching).amax() > 1e-4);
}

/// The zero-acceleration step is the node's own step under its torque, with and without the
/// contact, for both integrators; the contact changes the torque.
#[test]
fn zero_acceleration_step_is_a_step_of_the_node() {
    let (x, _) = point(0.3);
    let mut scratch = Box::new(crate::multibody::Data::new());
    let mut torques = [SVector::<f64, NU>::zeros(); 2];
    for integrator in [Integrator::SemiImplicitEuler, Integrator::ExplicitEuler] {
        for (node, torque) in [running(integrator), running_in_contact(integrator)]
            .iter()
            .zip(torques.iter_mut())
        {
            let (u, x_next) = node.zero_acceleration_step(&mut scratch, &x).unwrap();
            let (stepped, _) = node.calc(&mut node.create_data(), &x, &u).unwrap();
            close(&stepped, &x_next, 1e-9, "x_next");
            assert_eq!(x_next.fixed_rows::<NV>(NV), x.fixed_rows::<NV>(NV));
            *torque = u;
        }
    }
    assert!((torques[0] - torques[1]).amax() > 1.0);
    assert!(
        running(Integrator::SemiImplicitEuler)
            .zero_acceleration_step(&mut scratch, &SVector::repeat(f64::NAN))
            .is_err()
    );
}

/// End-effector kinematics (placement and Jacobian) at `x`.
fn frame_at(x: &SVector<f64, NX>) -> FrameKinematics<NV> {
    let m = running(Integrator::SemiImplicitEuler);
    let mut data = m.create_data();
    let u = SVector::<f64, NU>::zeros();
    m.calc(&mut data, x, &u).unwrap();
    m.calc_diff(&mut data, x, &u, &mut ActionDerivatives::zeros())
        .unwrap();
    data.frame
}

/// Value and derivatives of one term.
fn term<C: Cost<NV, NX, NU>>(
    c: &C,
    x: &SVector<f64, NX>,
    u: &SVector<f64, NU>,
) -> (f64, ActionDerivatives<NX, NU>) {
    let frame = frame_at(x);
    let input = CostInput {
        x,
        u,
        frame: &frame,
    };
    let mut d = ActionDerivatives::zeros();
    c.add_derivatives(&input, &mut d);
    (c.value(&input), d)
}

/// Gradient by central differences of the value, for one term.
fn check_gradient<C: Cost<NV, NX, NU>>(
    c: &C,
    x: &SVector<f64, NX>,
    u: &SVector<f64, NU>,
    what: &str,
) {
    let (v, d) = term(c, x, u);
    assert!(v > 0.0, "{what} should be active");
    let mut lx = SVector::<f64, NX>::zeros();
    for j in 0..NX {
        let mut e = SVector::<f64, NX>::zeros();
        e[j] = STEP;
        lx[j] = (term(c, &(x + e), u).0 - term(c, &(x - e), u).0) / (2.0 * STEP);
    }
    let mut lu = SVector::<f64, NU>::zeros();
    for j in 0..NU {
        let mut e = SVector::<f64, NU>::zeros();
        e[j] = STEP;
        lu[j] = (term(c, x, &(u + e)).0 - term(c, x, &(u - e)).0) / (2.0 * STEP);
    }
    close(&d.lx, &lx, 1e-6, what);
    close(&d.lu, &lu, 1e-6, what);
}

/// Hessian by central differences of the gradient (exact for linear residuals).
fn check_hessian<C: Cost<NV, NX, NU>>(
    c: &C,
    x: &SVector<f64, NX>,
    u: &SVector<f64, NU>,
    what: &str,
) {
    let (_, d) = term(c, x, u);
    let mut lxx = SMatrix::<f64, NX, NX>::zeros();
    let mut lxu = SMatrix::<f64, NX, NU>::zeros();
    let mut luu = SMatrix::<f64, NU, NU>::zeros();
    for j in 0..NX {
        let mut e = SVector::<f64, NX>::zeros();
        e[j] = STEP;
        let (p, m) = (term(c, &(x + e), u).1, term(c, &(x - e), u).1);
        lxx.set_column(j, &((p.lx - m.lx) / (2.0 * STEP)));
    }
    for j in 0..NU {
        let mut e = SVector::<f64, NU>::zeros();
        e[j] = STEP;
        let (p, m) = (term(c, x, &(u + e)).1, term(c, x, &(u - e)).1);
        luu.set_column(j, &((p.lu - m.lu) / (2.0 * STEP)));
        lxu.set_column(j, &((p.lx - m.lx) / (2.0 * STEP)));
    }
    close(&d.lxx, &lxx, 1e-6, what);
    close(&d.lxu, &lxu, 1e-6, what);
    close(&d.luu, &luu, 1e-6, what);
}

#[test]
fn cost_terms_match_central_differences() {
    let (state, control, translation, bounds) = all_costs();
    let (x, u) = point(0.4);
    check_gradient(&state, &x, &u, "state regularisation");
    check_hessian(&state, &x, &u, "state regularisation");
    check_gradient(&control, &x, &u, "control regularisation");
    check_hessian(&control, &x, &u, "control regularisation");
    check_gradient(&bounds, &x, &u, "state bounds");
    check_hessian(&bounds, &x, &u, "state bounds");
    check_gradient(&translation, &x, &u, "frame translation");
    // Gauss–Newton Hessian: weight · J_rᵀ J_r with J_r = ∂p/∂q by central differences.
    let mut jr = SMatrix::<f64, 3, NV>::zeros();
    for j in 0..NV {
        let mut e = SVector::<f64, NX>::zeros();
        e[j] = STEP;
        jr.set_column(
            j,
            &((frame_at(&(x + e)).translation - frame_at(&(x - e)).translation) / (2.0 * STEP)),
        );
    }
    let mut gn = SMatrix::<f64, NX, NX>::zeros();
    gn.fixed_view_mut::<NV, NV>(0, 0)
        .copy_from(&(jr.transpose() * jr * translation.weight));
    close(
        &term(&translation, &x, &u).1.lxx,
        &gn,
        1e-6,
        "frame translation Gauss–Newton",
    );
    // The sum of terms is the sum of their derivatives.
    let all = all_costs();
    let (v, d) = term(&all, &x, &u);
    let parts = [
        term(&state, &x, &u),
        term(&control, &x, &u),
        term(&translation, &x, &u),
        term(&bounds, &x, &u),
    ];
    assert!((v - parts.iter().map(|p| p.0).sum::<f64>()).abs() < 1e-12);
    let lx: SVector<f64, NX> = parts.iter().map(|p| p.1.lx).sum();
    close(&d.lx, &lx, 1e-14, "sum of terms");
}

#[test]
fn terminal_costs_match_central_differences() {
    let (model, frame_id) = model();
    let t = TerminalCosts {
        model,
        frame_id,
        costs: (
            StateRegularisation {
                weight: 0.1,
                reference: SVector::<f64, NX>::zeros(),
                activation: SVector::repeat(1.0),
            },
            FrameTranslation {
                weight: 1e3,
                target: Vector3::new(0.9, 0.25, 0.6),
            },
        ),
    };
    let mut data = t.create_data();
    let (x, _) = point(1.7);
    t.calc(&mut data, &x).unwrap();
    let mut d = TerminalDerivatives::zeros();
    t.calc_diff(&mut data, &x, &mut d).unwrap();
    let mut lx = SVector::<f64, NX>::zeros();
    for j in 0..NX {
        let mut e = SVector::<f64, NX>::zeros();
        e[j] = STEP;
        lx[j] = (t.calc(&mut data, &(x + e)).unwrap() - t.calc(&mut data, &(x - e)).unwrap())
            / (2.0 * STEP);
    }
    close(&d.lx, &lx, 1e-6, "terminal Lx");
    // Gauss–Newton: symmetric positive semi-definite with the state block exact.
    close(&d.lxx, &d.lxx.transpose(), 0.0, "terminal Lxx symmetric");
    for j in NV..NX {
        assert_eq!(d.lxx[(j, j)], 0.1);
    }
}

#[test]
fn non_finite_state_is_a_model_error() {
    let m = running(Integrator::SemiImplicitEuler);
    let mut data = m.create_data();
    let (mut x, u) = point(0.0);
    x[3] = f64::NAN;
    assert_eq!(m.calc(&mut data, &x, &u).err(), Some(ModelError::NonFinite));
}
