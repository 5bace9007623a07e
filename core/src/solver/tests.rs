//! Solver tests in Crocoddyl's style (`unittest/test_solvers.cpp`): on random LQ problems FDDP
//! and BoxFDDP match a dense KKT solve, with active bounds BoxFDDP matches a dense box QP of
//! the condensed problem; plus properties on a nonlinear (pendulum) problem.

use std::boxed::Box;
use std::vec::Vec;

use nalgebra::{DMatrix, DVector, SMatrix, SVector};
use proptest::prelude::*;

use super::*;
use crate::ocp::{
    ActionDerivatives, ActionModel, ActionModelLq, ControlBounds, InvalidHorizon, ModelError,
    Problem, ProblemError, TerminalCostLq, TerminalDerivatives, TerminalModel,
};

/// SplitMix64: a small deterministic generator for the random problems.
struct Rng(u64);

impl Rng {
    fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }
    /// Uniform in [−1, 1).
    fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 52) as f64 - 1.0
    }
    fn matrix<const R: usize, const C: usize>(&mut self) -> SMatrix<f64, R, C> {
        SMatrix::from_fn(|_, _| self.uniform())
    }
}

type Lq<const NX: usize, const NU: usize> = ActionModelLq<NX, NU>;

/// A random LQ problem with a jointly positive-definite stage Hessian.
fn random_lq<const NX: usize, const NU: usize, const NXU: usize>(
    rng: &mut Rng,
) -> (Lq<NX, NU>, TerminalCostLq<NX>) {
    const { assert!(NXU == NX + NU) };
    let l: SMatrix<f64, NXU, NXU> = rng.matrix();
    let w = l.transpose() * l + SMatrix::<f64, NXU, NXU>::identity() * 0.1;
    let lt: SMatrix<f64, NX, NX> = rng.matrix();
    let node = ActionModelLq {
        a: SMatrix::identity() + rng.matrix::<NX, NX>() * 0.2,
        b: rng.matrix(),
        c: rng.matrix(),
        q: w.fixed_view::<NX, NX>(0, 0).into_owned(),
        r: w.fixed_view::<NU, NU>(NX, NX).into_owned(),
        n: w.fixed_view::<NX, NU>(0, NX).into_owned(),
        q_lin: rng.matrix(),
        r_lin: rng.matrix(),
        bounds: None,
    };
    let terminal = TerminalCostLq {
        q: lt.transpose() * lt + SMatrix::identity(),
        q_lin: rng.matrix(),
    };
    (node, terminal)
}

fn random_trajectory<const NX: usize, const NU: usize, const H: usize>(
    rng: &mut Rng,
) -> Trajectory<NX, NU, H> {
    Trajectory {
        xs: core::array::from_fn(|_| rng.matrix()),
        x_terminal: rng.matrix(),
        us: core::array::from_fn(|_| rng.matrix()),
        horizon: H,
    }
}

/// Dense stacked variables `z = (x_0 … x_H, u_0 … u_{H−1})`: Hessian and gradient of the
/// cost, and the affine dynamics constraints `J z = e`.
struct Dense {
    hess: DMatrix<f64>,
    grad: DVector<f64>,
    jac: DMatrix<f64>,
    rhs: DVector<f64>,
}

fn dense<const NX: usize, const NU: usize>(
    node: &Lq<NX, NU>,
    term: &TerminalCostLq<NX>,
    x0: &SVector<f64, NX>,
    h: usize,
) -> Dense {
    let n = (h + 1) * NX + h * NU;
    let ux = |t: usize| (h + 1) * NX + t * NU;
    let mut hess = DMatrix::zeros(n, n);
    let mut grad = DVector::zeros(n);
    let mut jac = DMatrix::zeros((h + 1) * NX, n);
    let mut rhs = DVector::zeros((h + 1) * NX);
    for t in 0..h {
        hess.view_mut((t * NX, t * NX), (NX, NX)).copy_from(&node.q);
        hess.view_mut((ux(t), ux(t)), (NU, NU)).copy_from(&node.r);
        hess.view_mut((t * NX, ux(t)), (NX, NU)).copy_from(&node.n);
        hess.view_mut((ux(t), t * NX), (NU, NX))
            .copy_from(&node.n.transpose());
        grad.rows_mut(t * NX, NX).copy_from(&node.q_lin);
        grad.rows_mut(ux(t), NU).copy_from(&node.r_lin);
        // x_{t+1} − A x_t − B u_t = c
        let row = (t + 1) * NX;
        jac.view_mut((row, (t + 1) * NX), (NX, NX))
            .copy_from(&SMatrix::<f64, NX, NX>::identity());
        jac.view_mut((row, t * NX), (NX, NX)).copy_from(&(-node.a));
        jac.view_mut((row, ux(t)), (NX, NU)).copy_from(&(-node.b));
        rhs.rows_mut(row, NX).copy_from(&node.c);
    }
    hess.view_mut((h * NX, h * NX), (NX, NX)).copy_from(&term.q);
    grad.rows_mut(h * NX, NX).copy_from(&term.q_lin);
    jac.view_mut((0, 0), (NX, NX))
        .copy_from(&SMatrix::<f64, NX, NX>::identity());
    rhs.rows_mut(0, NX).copy_from(x0);
    Dense {
        hess,
        grad,
        jac,
        rhs,
    }
}

/// The solution of the equality-constrained QP by its KKT system.
fn kkt_solve(d: &Dense) -> DVector<f64> {
    let (n, m) = (d.hess.nrows(), d.jac.nrows());
    let mut kkt = DMatrix::zeros(n + m, n + m);
    kkt.view_mut((0, 0), (n, n)).copy_from(&d.hess);
    kkt.view_mut((n, 0), (m, n)).copy_from(&d.jac);
    kkt.view_mut((0, n), (n, m)).copy_from(&d.jac.transpose());
    let mut b = DVector::zeros(n + m);
    b.rows_mut(0, n).copy_from(&(-&d.grad));
    b.rows_mut(n, m).copy_from(&d.rhs);
    let sol = kkt.lu().solve(&b).expect("KKT matrix is regular");
    sol.rows(0, n).into_owned()
}

/// The box-constrained QP in the controls after eliminating the states
/// (`x = x̄ + P u`), solved by projected gradient and then polished on its active set.
fn condensed_box_solve<const NX: usize, const NU: usize>(
    d: &Dense,
    h: usize,
    lb: &SVector<f64, NU>,
    ub: &SVector<f64, NU>,
) -> DVector<f64> {
    let (n, nu_all) = (d.hess.nrows(), h * NU);
    let nx_all = (h + 1) * NX;
    // States as affine functions of the controls: J_x x + J_u u = e.
    let jx = d.jac.columns(0, nx_all).into_owned();
    let ju = d.jac.columns(nx_all, nu_all).into_owned();
    let lu = jx.lu();
    let x_bar = lu.solve(&d.rhs).unwrap();
    let p = -lu.solve(&ju).unwrap();
    let mut z_of_u = DMatrix::zeros(n, nu_all);
    z_of_u.view_mut((0, 0), (nx_all, nu_all)).copy_from(&p);
    z_of_u
        .view_mut((nx_all, 0), (nu_all, nu_all))
        .fill_with_identity();
    let mut z0 = DVector::zeros(n);
    z0.rows_mut(0, nx_all).copy_from(&x_bar);
    let g_mat = z_of_u.transpose() * &d.hess * &z_of_u;
    let g_vec = z_of_u.transpose() * (&d.hess * &z0 + &d.grad);
    let lo = DVector::from_fn(nu_all, |i, _| lb[i % NU]);
    let hi = DVector::from_fn(nu_all, |i, _| ub[i % NU]);
    let project = |u: &DVector<f64>| u.zip_zip_map(&lo, &hi, |v, l, h| v.max(l).min(h));
    let step = 1.0 / g_mat.clone().symmetric_eigenvalues().max();
    let mut u = project(&DVector::zeros(nu_all));
    for _ in 0..200_000 {
        u = project(&(&u - (&g_mat * &u + &g_vec) * step));
    }
    // Active set: on a bound with the gradient pointing out; solve the free block exactly.
    for _ in 0..5 {
        let g = &g_mat * &u + &g_vec;
        let free: Vec<usize> = (0..nu_all)
            .filter(|&i| !((u[i] <= lo[i] && g[i] > 0.0) || (u[i] >= hi[i] && g[i] < 0.0)))
            .collect();
        let gff = DMatrix::from_fn(free.len(), free.len(), |i, j| g_mat[(free[i], free[j])]);
        let rhs = DVector::from_fn(free.len(), |i, _| g[free[i]]);
        let du = gff.cholesky().unwrap().solve(&rhs);
        for (i, &fi) in free.iter().enumerate() {
            u[fi] -= du[i];
        }
    }
    u
}

fn assert_matches<const NX: usize, const NU: usize, const H: usize>(
    traj: &Trajectory<NX, NU, H>,
    z: &DVector<f64>,
    tol: f64,
) {
    let h = traj.horizon();
    let nx_all = (h + 1) * NX;
    for t in 0..=h {
        let x = traj.state(t).unwrap();
        for i in 0..NX {
            let e = (x[i] - z[t * NX + i]).abs();
            assert!(e < tol, "x[{t}][{i}] off by {e:e}");
        }
    }
    for t in 0..h {
        for i in 0..NU {
            let e = (traj.us()[t][i] - z[nx_all + t * NU + i]).abs();
            assert!(e < tol, "u[{t}][{i}] off by {e:e}");
        }
    }
}

const NX: usize = 4;
const NU: usize = 2;
const H: usize = 8;

fn lq_problem(
    seed: u64,
) -> (
    Problem<Lq<NX, NU>, TerminalCostLq<NX>, NX, NU, H>,
    Dense,
    Trajectory<NX, NU, H>,
) {
    let mut rng = Rng(seed);
    let (node, term) = random_lq::<NX, NU, { NX + NU }>(&mut rng);
    let x0: SVector<f64, NX> = rng.matrix();
    let d = dense(&node, &term, &x0, H);
    let guess = random_trajectory(&mut rng);
    (Problem::new(x0, [node; H], term).unwrap(), d, guess)
}

#[test]
fn fddp_matches_kkt_from_random_starts() {
    for seed in 0..20 {
        let (mut problem, d, guess) = lq_problem(seed);
        let z = kkt_solve(&d);
        let mut solver = Box::new(Fddp::<NX, NU, H>::new());
        solver.set_trajectory(&guess);
        let stats = solver.solve(&mut problem, false).unwrap();
        assert!(stats.converged(), "seed {seed}: {stats:?}");
        assert_matches(solver.trajectory(), &z, 1e-9);
        assert!(stats.gap_norm < 1e-12);
    }
}

#[test]
fn box_fddp_with_inactive_bounds_matches_kkt() {
    for seed in 100..120 {
        let (mut problem, d, guess) = lq_problem(seed);
        let z = kkt_solve(&d);
        let wide = ControlBounds {
            lower: SVector::repeat(-1e3),
            upper: SVector::repeat(1e3),
        };
        for m in problem.running_mut() {
            m.bounds = Some(wide);
        }
        let mut solver = Box::new(BoxFddp::<NX, NU, H>::new());
        solver.settings.th_stop = 1e-12;
        solver.set_trajectory(&guess);
        let stats = solver.solve(&mut problem, false).unwrap();
        assert!(stats.converged(), "seed {seed}: {stats:?}");
        assert_matches(solver.trajectory(), &z, 1e-9);
    }
}

/// BoxFDDP against the dense box QP of the condensed problem, with bounds at half the
/// largest unconstrained control (so some of them are active).
fn check_active_bounds(qp_th_grad: f64, tol: f64) {
    for seed in 200..210 {
        let (mut problem, d, guess) = lq_problem(seed);
        let z = kkt_solve(&d);
        let nx_all = (H + 1) * NX;
        let umax = z.rows(nx_all, H * NU).amax();
        let bounds = ControlBounds {
            lower: SVector::repeat(-0.5 * umax),
            upper: SVector::repeat(0.5 * umax),
        };
        for m in problem.running_mut() {
            m.bounds = Some(bounds);
        }
        let u = condensed_box_solve::<NX, NU>(&d, H, &bounds.lower, &bounds.upper);
        let active = u.iter().filter(|v| v.abs() >= 0.5 * umax).count();
        assert!(active > 0, "seed {seed}: no active bound");
        let mut solver = Box::new(BoxFddp::<NX, NU, H>::new());
        solver.settings.th_stop = 1e-12;
        solver.settings.max_iter = 200;
        solver.settings.qp.th_grad = qp_th_grad;
        solver.set_trajectory(&guess);
        let stats = solver.solve(&mut problem, false).unwrap();
        assert!(stats.converged(), "seed {seed}: {stats:?}");
        let traj = solver.trajectory();
        let mut worst: f64 = 0.0;
        for t in 0..H {
            for i in 0..NU {
                worst = worst.max((traj.us()[t][i] - u[t * NU + i]).abs());
            }
        }
        assert!(
            worst < tol,
            "seed {seed}: controls off by {worst:e} ({stats:?})"
        );
    }
}

#[test]
fn box_fddp_with_active_bounds_matches_dense_box_qp() {
    // Crocoddyl's box-QP tolerance (1e-5 on the free gradient) leaves ~1e-9 in the controls.
    check_active_bounds(BoxQpSettings::default().th_grad, 5e-9);
}

#[test]
fn box_fddp_with_a_tight_box_qp_matches_dense_box_qp_to_roundoff() {
    check_active_bounds(1e-12, 1e-11);
}

#[test]
fn first_step_decrease_equals_expected_improvement_on_lq() {
    // On an LQ problem the quadratic model is exact: a full step from an infeasible start
    // decreases the cost by d₁ + ½d₂ (up to the 1e-9 regularisation).
    for seed in 300..310 {
        let (mut problem, _, guess) = lq_problem(seed);
        let mut solver = Box::new(Fddp::<NX, NU, H>::new());
        solver.set_trajectory(&guess);
        let mut first = None;
        let stats = solver
            .solve_with(&mut problem, false, &NoClock, &mut |i: &IterationInfo| {
                if i.iteration == 0 {
                    first = Some(*i);
                }
            })
            .unwrap();
        let first = first.unwrap();
        assert_eq!(first.step, 1.0);
        let decrease = stats.initial_cost - first.cost;
        let expected = first.expected_decrease;
        assert_eq!(expected.abs(), first.stop);
        let rel = (decrease - expected).abs() / expected.abs().max(1.0);
        assert!(
            rel < 1e-7,
            "seed {seed}: decrease {decrease} vs expected {expected}"
        );
    }
}

#[test]
fn non_finite_or_ill_posed_input_is_an_error() {
    let (mut problem, _, guess) = lq_problem(7);
    let mut x0 = *problem.x0();
    x0[1] = f64::NAN;
    assert_eq!(problem.set_x0(x0), Err(ProblemError::NonFiniteInitialState));
    let node = problem.running()[0];
    let term = *problem.terminal();
    assert_eq!(
        Problem::<_, _, NX, NU, H>::new(x0, [node; H], term).err(),
        Some(ProblemError::NonFiniteInitialState)
    );
    let mut solver = Box::new(BoxFddp::<NX, NU, H>::new());
    let mut bad = guess;
    bad.us_mut()[3][0] = f64::INFINITY;
    solver.set_trajectory(&bad);
    assert_eq!(
        solver.solve(&mut problem, false),
        Err(SolverError::NonFiniteGuess)
    );
    solver.set_trajectory(&guess);
    problem.running_mut()[5].bounds = Some(ControlBounds {
        lower: SVector::repeat(1.0),
        upper: SVector::repeat(-1.0),
    });
    assert_eq!(
        solver.solve(&mut problem, false),
        Err(SolverError::Problem(ProblemError::InvalidControlBounds {
            node: 5
        }))
    );
    problem.running_mut()[5].bounds = None;
    solver.settings.reg_min = 0.0;
    assert_eq!(
        solver.solve(&mut problem, false),
        Err(SolverError::InvalidSettings)
    );
}

#[test]
fn indefinite_problem_fails_at_maximum_regularisation() {
    let (mut problem, _, guess) = lq_problem(8);
    for m in problem.running_mut() {
        m.r = -SMatrix::identity() * 1e12;
        m.n = SMatrix::zeros();
    }
    let mut solver = Box::new(Fddp::<NX, NU, H>::new());
    solver.set_trajectory(&guess);
    assert_eq!(
        solver.solve(&mut problem, false),
        Err(SolverError::NotPositiveDefinite)
    );
}

#[test]
fn a_failed_line_search_raises_the_regularisation_however_short_it_is() {
    let (mut problem, _, guess) = lq_problem(5);
    let mut solver = Box::new(Fddp::<NX, NU, H>::new());
    let s = &mut solver.settings;
    (s.max_iter, s.line_search_steps) = (3, 1);
    // No step can meet these.
    (s.th_acceptstep, s.th_acceptnegstep) = (1e6, -1e6);
    let reg_min = s.reg_min;
    solver.set_trajectory(&guess);
    let stats = solver.solve(&mut problem, false).unwrap();
    assert_eq!((stats.iterations, stats.step), (3, 1.0));
    assert_eq!(stats.cost, stats.initial_cost);
    assert!(
        (stats.reg / (reg_min * 1e3) - 1.0).abs() < 1e-12,
        "{stats:?}"
    );
}

#[test]
fn iteration_bound_is_respected_and_timed_with_a_clock() {
    struct Counter(core::cell::Cell<u64>);
    impl Clock for Counter {
        fn now_ns(&self) -> u64 {
            self.0.set(self.0.get() + 1);
            self.0.get()
        }
    }
    let (mut problem, _, guess) = lq_problem(9);
    let mut solver = Box::new(Fddp::<NX, NU, H>::new());
    solver.settings.max_iter = 1;
    solver.set_trajectory(&guess);
    let clock = Counter(core::cell::Cell::new(0));
    let stats = solver
        .solve_with(&mut problem, false, &clock, &mut |_: &IterationInfo| {})
        .unwrap();
    assert_eq!(stats.iterations, 1);
    assert_eq!(stats.termination, Termination::IterationLimit);
    let t = stats.time;
    assert!(t.derivatives_ns > 0 && t.backward_ns > 0 && t.forward_ns > 0);
    assert!(t.derivatives_ns + t.backward_ns + t.forward_ns < t.total_ns);
}

#[test]
fn shifted_warm_start_repeats_the_last_node() {
    let (mut problem, _, guess) = lq_problem(10);
    let mut solver = Box::new(Fddp::<NX, NU, H>::new());
    solver.set_trajectory(&guess);
    solver.solve(&mut problem, false).unwrap();
    let before = *solver.trajectory();
    solver.shift();
    let after = solver.trajectory();
    for t in 0..H - 1 {
        assert_eq!(after.xs()[t], before.xs()[t + 1]);
        assert_eq!(after.us()[t], before.us()[t + 1]);
    }
    assert_eq!(after.xs()[H - 1], before.x_terminal);
    assert_eq!(after.x_terminal, before.x_terminal);
    assert_eq!(after.us()[H - 1], before.us()[H - 1]);
}

#[test]
fn a_warm_start_shifted_with_a_new_last_node_takes_it() {
    let (mut problem, _, guess) = lq_problem(10);
    let mut solver = Box::new(Fddp::<NX, NU, H>::new());
    solver.set_trajectory(&guess);
    solver.solve(&mut problem, false).unwrap();
    let before = *solver.trajectory();
    let gains: [_; H] = solver.feedback_gains().try_into().unwrap();
    let (u_last, x_terminal) = (SVector::repeat(0.25), SVector::repeat(-0.5));
    solver.shift_with(u_last, x_terminal);
    let after = solver.trajectory();
    for t in 0..H - 1 {
        assert_eq!(after.xs()[t], before.xs()[t + 1]);
        assert_eq!(after.us()[t], before.us()[t + 1]);
        assert_eq!(solver.feedback_gains()[t], gains[t + 1]);
    }
    assert_eq!(after.xs()[H - 1], before.x_terminal);
    assert_eq!((after.us()[H - 1], after.x_terminal), (u_last, x_terminal));
}

// ---------------------------------------------------------------------------------------
// A nonlinear problem: a damped pendulum swung up, semi-implicit Euler.

const DT: f64 = 0.05;
const GRAVITY: f64 = 9.81;
const DAMPING: f64 = 0.1;

#[derive(Clone, Copy)]
struct Pendulum {
    bounds: Option<ControlBounds<1>>,
}

impl ActionModel<2, 1> for Pendulum {
    type Data = ();
    fn create_data(&self) {}
    fn calc(
        &self,
        _: &mut (),
        x: &SVector<f64, 2>,
        u: &SVector<f64, 1>,
    ) -> Result<(SVector<f64, 2>, f64), ModelError> {
        let a = u[0] - GRAVITY * libm::sin(x[0]) - DAMPING * x[1];
        let v = x[1] + DT * a;
        let e = x[0] - core::f64::consts::PI;
        let cost = DT * 0.5 * (e * e + 0.1 * x[1] * x[1] + 0.01 * u[0] * u[0]);
        Ok((SVector::<f64, 2>::new(x[0] + DT * v, v), cost))
    }
    fn calc_diff(
        &self,
        _: &mut (),
        x: &SVector<f64, 2>,
        u: &SVector<f64, 1>,
        out: &mut ActionDerivatives<2, 1>,
    ) -> Result<(), ModelError> {
        let dadq = -GRAVITY * libm::cos(x[0]);
        let dvdq = DT * dadq;
        let dvdv = 1.0 - DT * DAMPING;
        out.fx = SMatrix::<f64, 2, 2>::new(1.0 + DT * dvdq, DT * dvdv, dvdq, dvdv);
        out.fu = SMatrix::<f64, 2, 1>::new(DT * DT, DT);
        let e = x[0] - core::f64::consts::PI;
        out.lx = SVector::<f64, 2>::new(DT * e, DT * 0.1 * x[1]);
        out.lu = SVector::<f64, 1>::new(DT * 0.01 * u[0]);
        out.lxx = SMatrix::<f64, 2, 2>::new(DT, 0.0, 0.0, DT * 0.1);
        out.lxu = SMatrix::zeros();
        out.luu = SMatrix::<f64, 1, 1>::new(DT * 0.01);
        Ok(())
    }
    fn control_bounds(&self) -> Option<ControlBounds<1>> {
        self.bounds
    }
}

#[derive(Clone, Copy)]
struct PendulumTerminal;

impl TerminalModel<2> for PendulumTerminal {
    type Data = ();
    fn create_data(&self) {}
    fn calc(&self, _: &mut (), x: &SVector<f64, 2>) -> Result<f64, ModelError> {
        let e = x[0] - core::f64::consts::PI;
        Ok(50.0 * (e * e + x[1] * x[1]))
    }
    fn calc_diff(
        &self,
        _: &mut (),
        x: &SVector<f64, 2>,
        out: &mut TerminalDerivatives<2>,
    ) -> Result<(), ModelError> {
        out.lx = SVector::<f64, 2>::new(100.0 * (x[0] - core::f64::consts::PI), 100.0 * x[1]);
        out.lxx = SMatrix::<f64, 2, 2>::identity() * 100.0;
        Ok(())
    }
}

const HP: usize = 40;

fn pendulum_problem(
    x0: SVector<f64, 2>,
    limit: f64,
) -> Problem<Pendulum, PendulumTerminal, 2, 1, HP> {
    let bounds = ControlBounds {
        lower: SVector::repeat(-limit),
        upper: SVector::repeat(limit),
    };
    Problem::new(
        x0,
        [Pendulum {
            bounds: Some(bounds),
        }; HP],
        PendulumTerminal,
    )
    .unwrap()
}

#[test]
fn box_fddp_swings_the_pendulum_up_within_its_torque_limit() {
    let x0 = SVector::<f64, 2>::new(0.0, 0.0);
    let mut problem = pendulum_problem(x0, 4.0);
    let mut solver = Box::new(BoxFddp::<2, 1, HP>::new());
    solver.settings.max_iter = 200;
    solver.set_trajectory(&Trajectory::constant(x0, SVector::zeros()));
    let stats = solver.solve(&mut problem, false).unwrap();
    assert!(stats.converged(), "{stats:?}");
    assert!(stats.cost < stats.initial_cost);
    let traj = solver.trajectory();
    let saturated = traj.us().iter().filter(|u| u[0].abs() == 4.0).count();
    assert!(saturated > 0, "the limit should be active");
    assert!(traj.us().iter().all(|u| u[0].abs() <= 4.0));
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    #[test]
    fn box_fddp_controls_stay_in_the_box_and_cost_never_rises_once_feasible(
        q0 in -3.0f64..3.0,
        v0 in -3.0f64..3.0,
        limit in 0.5f64..8.0,
        u_guess in -10.0f64..10.0,
        x_noise in -1.0f64..1.0,
        feasible in proptest::bool::ANY,
    ) {
        let x0 = SVector::<f64, 2>::new(q0, v0);
        let mut problem = pendulum_problem(x0, limit);
        let mut solver = Box::new(BoxFddp::<2, 1, HP>::new());
        solver.settings.max_iter = 60;
        let mut guess = Trajectory::constant(x0, SVector::repeat(u_guess));
        for (t, x) in guess.xs_mut().iter_mut().enumerate() {
            x[0] += x_noise * t as f64 / HP as f64;
        }
        solver.set_trajectory(&guess);
        let mut history = Vec::new();
        let stats = solver
            .solve_with(&mut problem, feasible && x_noise == 0.0, &NoClock, &mut |i: &IterationInfo| {
                history.push(*i)
            })
            .unwrap();
        let traj = solver.trajectory();
        for u in traj.us() {
            prop_assert!(u[0] >= -limit && u[0] <= limit, "u = {} outside ±{limit}", u[0]);
        }
        // Once an accepted step started from a feasible iterate, the cost is monotone.
        let mut previous: Option<f64> = None;
        for i in &history {
            if i.was_feasible
                && let Some(p) = previous
            {
                prop_assert!(i.cost <= p + 1e-12 * p.abs().max(1.0), "cost rose {p} → {}", i.cost);
            }
            previous = Some(i.cost);
        }
        prop_assert!(stats.cost.is_finite());
    }

    #[test]
    fn nan_initial_state_is_an_error(which in 0usize..2) {
        let mut problem = pendulum_problem(SVector::zeros(), 1.0);
        let mut x0 = SVector::<f64, 2>::zeros();
        x0[which] = f64::NAN;
        prop_assert_eq!(problem.set_x0(x0), Err(ProblemError::NonFiniteInitialState));
        prop_assert!(pendulum_problem_new(x0).is_err());
    }
}

fn pendulum_problem_new(
    x0: SVector<f64, 2>,
) -> Result<Problem<Pendulum, PendulumTerminal, 2, 1, HP>, ProblemError> {
    Problem::new(x0, [Pendulum { bounds: None }; HP], PendulumTerminal)
}

/// The horizon `T = 5` of an LQ problem of capacity `H = 8`: the solve matches the dense KKT
/// solve of 5 nodes, and it is the solve of the same problem built with capacity 5, bit for
/// bit (every loop runs over `T`, none over the capacity).
#[test]
fn a_horizon_shorter_than_the_capacity_solves_its_own_nodes() {
    const T: usize = 5;
    for seed in 0..5 {
        let mut rng = Rng(seed);
        let (node, term) = random_lq::<NX, NU, { NX + NU }>(&mut rng);
        let x0: SVector<f64, NX> = rng.matrix();
        let u0: SVector<f64, NU> = rng.matrix();
        let z = kkt_solve(&dense(&node, &term, &x0, T));
        let mut long = Problem::<_, _, NX, NU, H>::new(x0, [node; H], term).unwrap();
        long.set_horizon(T).unwrap();
        assert_eq!(long.running().len(), T);
        let mut short = Problem::<_, _, NX, NU, T>::new(x0, [node; T], term).unwrap();
        let mut in_long = Box::new(Fddp::<NX, NU, H>::new());
        in_long.set_trajectory(&Trajectory::constant_over(T, x0, u0).unwrap());
        let stats = in_long.solve(&mut long, false).unwrap();
        assert!(stats.converged(), "seed {seed}: {stats:?}");
        assert_matches(in_long.trajectory(), &z, 1e-9);
        let mut in_short = Box::new(Fddp::<NX, NU, T>::new());
        in_short.set_trajectory(&Trajectory::constant(x0, u0));
        assert_eq!(in_short.solve(&mut short, false).unwrap(), stats);
        assert_eq!(in_long.trajectory().xs(), in_short.trajectory().xs());
        assert_eq!(in_long.trajectory().us(), in_short.trajectory().us());
        assert_eq!(in_long.feedback_gains(), in_short.feedback_gains());
        // The warm start shifts within the horizon.
        in_long.shift();
        in_short.shift();
        assert_eq!(in_long.trajectory().us(), in_short.trajectory().us());
        assert_eq!(
            in_long.trajectory().state(T),
            in_short.trajectory().state(T)
        );
    }
}

/// A horizon of 0 or beyond the capacity is an `Err`, never a panic, and a guess of another
/// horizon than the problem's is refused.
#[test]
fn horizons_outside_the_capacity_and_mismatched_guesses_are_errors() {
    let (mut problem, _, guess) = lq_problem(3);
    for horizon in [0, H + 1, usize::MAX] {
        let e = InvalidHorizon {
            horizon,
            capacity: H,
        };
        assert_eq!(problem.set_horizon(horizon), Err(ProblemError::Horizon(e)));
        assert_eq!(
            Trajectory::<NX, NU, H>::constant_over(horizon, SVector::zeros(), SVector::zeros()),
            Err(e)
        );
    }
    assert_eq!(problem.horizon(), H);
    problem.set_horizon(3).unwrap();
    let mut solver = Box::new(BoxFddp::<NX, NU, H>::new());
    solver.set_trajectory(&guess);
    assert_eq!(
        solver.solve(&mut problem, false),
        Err(SolverError::Horizon {
            problem: 3,
            guess: H
        })
    );
}
