//! The FDDP iteration (Mastalli et al., ICRA 2020, arXiv:1909.04947, Algorithm 1, as
//! Crocoddyl's `SolverFDDP` does it): gaps, backward pass with gaps, expected improvement,
//! a forward pass that keeps a fraction `1 − α` of each gap open while infeasible, the
//! acceptance rules and the regularisation schedule.

use core::marker::PhantomData;

use nalgebra::{SMatrix, SVector};

use super::{
    Clock, IterationInfo, NoClock, PhaseTimes, Settings, SolverError, Stats, Termination,
    Trajectory,
};
use crate::ocp::{ActionDerivatives, ActionModel, Problem, TerminalDerivatives, TerminalModel};
use crate::zero::{matrix, vector};

/// What distinguishes FDDP from BoxFDDP.
pub trait Variant {
    /// Whether control bounds are enforced (box-QP gains once feasible, clamped rollouts).
    const BOXED: bool;

    /// The default settings of the variant.
    fn default_settings() -> Settings;
}

/// Plain FDDP: control bounds are ignored.
#[derive(Clone, Copy, Debug)]
pub struct FddpVariant;

impl Variant for FddpVariant {
    const BOXED: bool = false;

    fn default_settings() -> Settings {
        Settings::fddp()
    }
}

/// The FDDP solver.
pub type Fddp<const NX: usize, const NU: usize, const H: usize> = Solver<FddpVariant, NX, NU, H>;

/// A feasibility-driven DDP solver with its whole workspace, sized for up to `H` nodes; it
/// solves a problem of any horizon `T ≤ H` over those `T` nodes.
///
/// Conventions (Crocoddyl's): gains `k = Quu⁻¹ Qu`, `K = Quu⁻¹ Qux`, control update
/// `u = ū − α k − K (x ⊖ x̄)`, gaps `f₀ = x0 ⊖ x₀`, `f_{t+1} = f(x_t, u_t) ⊖ x_{t+1}`.
pub struct Solver<V, const NX: usize, const NU: usize, const H: usize> {
    /// Settings used by every solve.
    pub settings: Settings,
    pub(super) traj: Trajectory<NX, NU, H>,
    pub(super) trial: Trajectory<NX, NU, H>,
    /// `f(x_t, u_t)` of the current and of the trial trajectory.
    pub(super) xnext: [SVector<f64, NX>; H],
    pub(super) xnext_try: [SVector<f64, NX>; H],
    pub(super) deriv: [ActionDerivatives<NX, NU>; H],
    pub(super) deriv_terminal: TerminalDerivatives<NX>,
    /// Gaps of the current trajectory at nodes `0 … T−1` and at the terminal node.
    pub(super) fs: [SVector<f64, NX>; H],
    pub(super) f_terminal: SVector<f64, NX>,
    pub(super) vx: [SVector<f64, NX>; H],
    pub(super) vxx: [SMatrix<f64, NX, NX>; H],
    pub(super) vx_terminal: SVector<f64, NX>,
    pub(super) vxx_terminal: SMatrix<f64, NX, NX>,
    pub(super) qu: [SVector<f64, NU>; H],
    pub(super) quuk: [SVector<f64, NU>; H],
    pub(super) k: [SVector<f64, NU>; H],
    pub(super) gain: [SMatrix<f64, NU, NX>; H],
    pub(super) cost: f64,
    pub(super) preg: f64,
    pub(super) is_feasible: bool,
    /// `Σ Qu·k − Σ Vx·f` and `−Σ k·Quu k + Σ f·Vxx f` of the current direction.
    pub(super) dg: f64,
    pub(super) dq: f64,
    _variant: PhantomData<V>,
}

impl<V: Variant, const NX: usize, const NU: usize, const H: usize> Default
    for Solver<V, NX, NU, H>
{
    fn default() -> Self {
        Self::new()
    }
}

/// Result of one forward pass: the trial cost, or the reason to skip this step length.
type Rollout = Result<f64, ()>;

impl<V: Variant, const NX: usize, const NU: usize, const H: usize> Solver<V, NX, NU, H> {
    /// A solver with the variant's default settings and a zero trajectory.
    pub fn new() -> Self {
        Self::with_settings(V::default_settings())
    }

    /// A solver with the given settings and a zero trajectory; `const`, so the solver (and a
    /// controller holding it) can be a `static`.
    pub const fn with_settings(settings: Settings) -> Self {
        let zero = Trajectory::constant(vector(), vector());
        Solver {
            settings,
            traj: zero,
            trial: zero,
            xnext: [vector(); H],
            xnext_try: [vector(); H],
            deriv: [ActionDerivatives::zeros(); H],
            deriv_terminal: TerminalDerivatives::zeros(),
            fs: [vector(); H],
            f_terminal: vector(),
            vx: [vector(); H],
            vxx: [matrix(); H],
            vx_terminal: vector(),
            vxx_terminal: matrix(),
            qu: [vector(); H],
            quuk: [vector(); H],
            k: [vector(); H],
            gain: [matrix(); H],
            cost: 0.0,
            preg: settings.reg_min,
            is_feasible: false,
            dg: 0.0,
            dq: 0.0,
            _variant: PhantomData,
        }
    }

    /// The current trajectory: the solution after a solve, the initial guess before.
    pub fn trajectory(&self) -> &Trajectory<NX, NU, H> {
        &self.traj
    }

    /// Sets the initial guess of the next solve; its horizon must be the problem's.
    pub fn set_trajectory(&mut self, guess: &Trajectory<NX, NU, H>) {
        self.traj.copy_from(guess);
    }

    /// Warm start for the next control tick: shifts the trajectory by one node (repeating
    /// the last control and the terminal state) and the gains with it.
    pub fn shift(&mut self) {
        self.traj.shift();
        self.shift_gains();
    }

    /// Warm start for the next control tick with a new last node: shifts the trajectory by
    /// one node ([`Trajectory::shift_with`]: the old terminal state becomes the last running
    /// state, with control `u_last`, and `x_terminal` the new terminal state) and the gains
    /// with it.
    ///
    /// Repeating the last control ([`shift`](Self::shift)) leaves a gap at the end when the
    /// last node's dynamics move the old terminal state away from itself under that control;
    /// with a `u_last` and `x_terminal` consistent with the last node's dynamics (e.g.
    /// [`FreeFwdEuler::zero_acceleration_step`](crate::ocp::FreeFwdEuler::zero_acceleration_step))
    /// the shifted trajectory has no gap there.
    pub fn shift_with(&mut self, u_last: SVector<f64, NU>, x_terminal: SVector<f64, NX>) {
        self.traj.shift_with(u_last, x_terminal);
        self.shift_gains();
    }

    fn shift_gains(&mut self) {
        let t = self.traj.horizon;
        self.k.copy_within(1..t, 0);
        self.gain.copy_within(1..t, 0);
    }

    /// Feed-forward terms `k_t` of the last backward pass (`u = ū − k − K δx` at α = 1), one
    /// per node of the trajectory's horizon.
    pub fn feedforward(&self) -> &[SVector<f64, NU>] {
        &self.k[..self.traj.horizon]
    }

    /// Feedback gains `K_t` of the last backward pass, one per node of the trajectory's
    /// horizon.
    pub fn feedback_gains(&self) -> &[SMatrix<f64, NU, NX>] {
        &self.gain[..self.traj.horizon]
    }

    /// Solves from the current trajectory; `is_feasible` marks it as a rollout from `x0`
    /// (Crocoddyl's flag: gaps are then ignored until a step is accepted). The trajectory's
    /// horizon must be the problem's ([`SolverError::Horizon`] otherwise); every loop runs
    /// over that horizon, not over the capacity `H`.
    pub fn solve<M, T>(
        &mut self,
        problem: &mut Problem<M, T, NX, NU, H>,
        is_feasible: bool,
    ) -> Result<Stats, SolverError>
    where
        M: ActionModel<NX, NU>,
        T: TerminalModel<NX>,
    {
        self.solve_with(problem, is_feasible, &NoClock, &mut |_: &IterationInfo| {})
    }

    /// [`Solver::solve`] with a clock timing the phases and an observer called after every
    /// iteration.
    pub fn solve_with<M, T, C, O>(
        &mut self,
        problem: &mut Problem<M, T, NX, NU, H>,
        is_feasible: bool,
        clock: &C,
        observer: &mut O,
    ) -> Result<Stats, SolverError>
    where
        M: ActionModel<NX, NU>,
        T: TerminalModel<NX>,
        C: Clock,
        O: FnMut(&IterationInfo),
    {
        let s = self.settings;
        if !s.is_valid() {
            return Err(SolverError::InvalidSettings);
        }
        problem.validate()?;
        if self.traj.horizon != problem.horizon() {
            return Err(SolverError::Horizon {
                problem: problem.horizon(),
                guess: self.traj.horizon,
            });
        }
        if !self.traj.is_finite() {
            return Err(SolverError::NonFiniteGuess);
        }
        self.trial.horizon = self.traj.horizon;
        let start = clock.now_ns();
        let mut time = PhaseTimes::default();
        if V::BOXED {
            for (u, m) in self.traj.us_mut().iter_mut().zip(problem.running()) {
                if let Some(b) = m.control_bounds() {
                    *u = b.clamp(u);
                }
            }
        }
        self.is_feasible = is_feasible;
        self.preg = s.init_reg.unwrap_or(s.reg_min);
        self.cost = self.calc(problem)?;
        let initial_cost = self.cost;
        let mut was_feasible = false;
        let mut recalc = true;
        let mut gap_norm = self.gap_norm(problem);
        let (mut stop, mut step) = (f64::INFINITY, 0.0);
        let mut termination = Termination::IterationLimit;
        let mut iterations = 0;
        let mut accepted_steps = 0;
        let alphas = (0..s.line_search_steps).map(|i| libm::ldexp(1.0, -(i as i32)));
        while iterations < s.max_iter {
            // Direction: derivatives once, then backward passes with growing regularisation.
            loop {
                if recalc {
                    let t0 = clock.now_ns();
                    self.calc_diff(problem)?;
                    gap_norm = self.compute_gaps(problem);
                    time.derivatives_ns += clock.now_ns().saturating_sub(t0);
                    recalc = false;
                }
                let t0 = clock.now_ns();
                let ok = self.backward_pass(problem);
                time.backward_ns += clock.now_ns().saturating_sub(t0);
                if ok.is_ok() {
                    break;
                }
                self.increase_regularisation();
                if self.preg >= s.reg_max {
                    return Err(SolverError::NotPositiveDefinite);
                }
            }
            iterations += 1;
            self.update_expected_improvement();
            let direction_feasible = self.is_feasible;
            let t0 = clock.now_ns();
            let mut accepted = false;
            let mut d = [self.dg, self.dq];
            let mut expected_decrease = 0.0;
            for alpha in alphas.clone() {
                step = alpha;
                let Ok(cost_try) = self.forward_pass(problem, alpha) else {
                    continue;
                };
                let dv = self.cost - cost_try;
                d = self.expected_improvement(problem);
                let dv_exp = alpha * (d[0] + 0.5 * alpha * d[1]);
                expected_decrease = dv_exp;
                let accept = if dv_exp >= 0.0 {
                    d[0].abs() < s.th_grad || dv > s.th_acceptstep * dv_exp
                } else {
                    !self.is_feasible && dv > s.th_acceptnegstep * dv_exp
                };
                if accept {
                    was_feasible = self.is_feasible;
                    self.accept(cost_try, was_feasible || alpha == 1.0);
                    recalc = true;
                    accepted = true;
                    accepted_steps += 1;
                    break;
                }
            }
            time.forward_ns += clock.now_ns().saturating_sub(t0);
            stop = (d[0] + 0.5 * d[1]).abs();
            // A search that accepted nothing counts as a zero step: with Crocoddyl's ten steps
            // its last, 2⁻⁹, is below both thresholds anyway; a shorter search must not lower
            // the regularisation after a failure or leave it as it was.
            let taken = if accepted { step } else { 0.0 };
            if taken > s.th_stepdec {
                self.decrease_regularisation();
            }
            let at_reg_max = if taken <= s.th_stepinc {
                self.increase_regularisation();
                self.preg >= s.reg_max
            } else {
                false
            };
            observer(&IterationInfo {
                iteration: iterations - 1,
                cost: self.cost,
                stop,
                step,
                expected_decrease,
                accepted,
                reg: self.preg,
                gap_norm,
                was_feasible: direction_feasible,
            });
            if at_reg_max {
                termination = Termination::RegularisationLimit;
                break;
            }
            if was_feasible && stop < s.th_stop {
                termination = Termination::Converged;
                break;
            }
        }
        time.total_ns = clock.now_ns().saturating_sub(start);
        Ok(Stats {
            termination,
            iterations,
            accepted: accepted_steps,
            initial_cost,
            cost: self.cost,
            stop,
            gap_norm: self.gap_norm(problem),
            feasible: self.is_feasible,
            reg: self.preg,
            step,
            time,
        })
    }

    fn increase_regularisation(&mut self) {
        self.preg = (self.preg * self.settings.reg_factor).min(self.settings.reg_max);
    }

    fn decrease_regularisation(&mut self) {
        self.preg = (self.preg / self.settings.reg_factor).max(self.settings.reg_min);
    }

    /// Evaluates every node at the current trajectory: `f(x_t, u_t)` and the total cost.
    fn calc<M, T>(&mut self, problem: &mut Problem<M, T, NX, NU, H>) -> Result<f64, SolverError>
    where
        M: ActionModel<NX, NU>,
        T: TerminalModel<NX>,
    {
        let h = problem.horizon();
        let mut cost = 0.0;
        for t in 0..h {
            let (x_next, c) = problem.running[t].calc(
                &mut problem.running_data[t],
                &self.traj.xs[t],
                &self.traj.us[t],
            )?;
            self.xnext[t] = x_next;
            cost += c;
        }
        cost += problem
            .terminal
            .calc(&mut problem.terminal_data, &self.traj.x_terminal)?;
        if !cost.is_finite()
            || !self.xnext[..h]
                .iter()
                .all(|x| x.as_slice().iter().all(|v| v.is_finite()))
        {
            return Err(SolverError::Model(crate::ocp::ModelError::NonFinite));
        }
        Ok(cost)
    }

    /// Derivatives of every node at the current trajectory (after its `calc`).
    fn calc_diff<M, T>(&mut self, problem: &mut Problem<M, T, NX, NU, H>) -> Result<(), SolverError>
    where
        M: ActionModel<NX, NU>,
        T: TerminalModel<NX>,
    {
        for t in 0..problem.horizon() {
            problem.running[t].calc_diff(
                &mut problem.running_data[t],
                &self.traj.xs[t],
                &self.traj.us[t],
                &mut self.deriv[t],
            )?;
        }
        problem.terminal.calc_diff(
            &mut problem.terminal_data,
            &self.traj.x_terminal,
            &mut self.deriv_terminal,
        )?;
        Ok(())
    }

    /// Stores the gaps of the current trajectory and returns their ∞-norm.
    fn compute_gaps<M, T>(&mut self, problem: &Problem<M, T, NX, NU, H>) -> f64
    where
        M: ActionModel<NX, NU>,
        T: TerminalModel<NX>,
    {
        let (m, h) = (&problem.running, problem.horizon());
        self.fs[0] = m[0].diff(&self.traj.xs[0], problem.x0());
        for t in 1..h {
            self.fs[t] = m[t].diff(&self.traj.xs[t], &self.xnext[t - 1]);
        }
        self.f_terminal = m[h - 1].diff(&self.traj.x_terminal, &self.xnext[h - 1]);
        self.fs[..h]
            .iter()
            .chain(core::iter::once(&self.f_terminal))
            .fold(0.0, |acc, f| acc.max(f.amax()))
    }

    /// ∞-norm of the gaps of the current trajectory, without storing them.
    fn gap_norm<M, T>(&self, problem: &Problem<M, T, NX, NU, H>) -> f64
    where
        M: ActionModel<NX, NU>,
        T: TerminalModel<NX>,
    {
        let (m, h) = (&problem.running, problem.horizon());
        let mut norm = m[0].diff(&self.traj.xs[0], problem.x0()).amax();
        for t in 1..h {
            norm = norm.max(m[t].diff(&self.traj.xs[t], &self.xnext[t - 1]).amax());
        }
        norm.max(
            m[h - 1]
                .diff(&self.traj.x_terminal, &self.xnext[h - 1])
                .amax(),
        )
    }

    /// Rolls out the step of length `alpha` into the trial trajectory; returns its cost.
    ///
    /// Full rollout from `x0` when the iterate is feasible or `alpha = 1`; otherwise each
    /// state keeps a fraction `1 − α` of its gap: `x̂_t = f(x̂_{t−1}, û_{t−1}) ⊕ (α − 1) f_t`.
    /// BoxFDDP clamps every control into its box.
    fn forward_pass<M, T>(&mut self, problem: &mut Problem<M, T, NX, NU, H>, alpha: f64) -> Rollout
    where
        M: ActionModel<NX, NU>,
        T: TerminalModel<NX>,
    {
        let full = self.is_feasible || alpha == 1.0;
        let h = problem.horizon();
        let mut x_next = *problem.x0();
        let mut cost = 0.0;
        for t in 0..h {
            let m = &problem.running[t];
            let x = if full {
                x_next
            } else {
                m.integrate(&x_next, &(self.fs[t] * (alpha - 1.0)))
            };
            let dx = m.diff(&self.traj.xs[t], &x);
            let mut u = self.traj.us[t] - self.k[t] * alpha - self.gain[t] * dx;
            if V::BOXED
                && let Some(b) = m.control_bounds()
            {
                u = b.clamp(&u);
            }
            let (xn, c) = m
                .calc(&mut problem.running_data[t], &x, &u)
                .map_err(|_| ())?;
            cost += c;
            if !cost.is_finite() || !xn.as_slice().iter().all(|v| v.is_finite()) {
                return Err(());
            }
            self.trial.xs[t] = x;
            self.trial.us[t] = u;
            self.xnext_try[t] = xn;
            x_next = xn;
        }
        let x = if full {
            x_next
        } else {
            problem.running[h - 1].integrate(&x_next, &(self.f_terminal * (alpha - 1.0)))
        };
        cost += problem
            .terminal
            .calc(&mut problem.terminal_data, &x)
            .map_err(|_| ())?;
        if !cost.is_finite() {
            return Err(());
        }
        self.trial.x_terminal = x;
        Ok(cost)
    }

    /// The trial trajectory becomes the current one (the horizon's entries are copied).
    fn accept(&mut self, cost: f64, feasible: bool) {
        let h = self.traj.horizon;
        self.traj.copy_from(&self.trial);
        self.xnext[..h].copy_from_slice(&self.xnext_try[..h]);
        self.cost = cost;
        self.is_feasible = feasible;
    }

    /// `dg` and `dq` of the current direction (gap terms only while infeasible).
    fn update_expected_improvement(&mut self) {
        let (mut dg, mut dq) = (0.0, 0.0);
        if !self.is_feasible {
            dg -= self.vx_terminal.dot(&self.f_terminal);
            dq += self.f_terminal.dot(&(self.vxx_terminal * self.f_terminal));
        }
        for t in 0..self.traj.horizon {
            dg += self.qu[t].dot(&self.k[t]);
            dq -= self.k[t].dot(&self.quuk[t]);
            if !self.is_feasible {
                dg -= self.vx[t].dot(&self.fs[t]);
                dq += self.fs[t].dot(&(self.vxx[t] * self.fs[t]));
            }
        }
        self.dg = dg;
        self.dq = dq;
    }

    /// `[d₁, d₂]` of the trial step: `dv = −Σ f_t·Vxx_t (x̄_t ⊖ x̂_t)`, `d₁ = dg + dv`,
    /// `d₂ = dq − 2dv` (Crocoddyl takes the difference from the trial to the current state).
    fn expected_improvement<M, T>(&self, problem: &Problem<M, T, NX, NU, H>) -> [f64; 2]
    where
        M: ActionModel<NX, NU>,
        T: TerminalModel<NX>,
    {
        let mut dv = 0.0;
        if !self.is_feasible {
            let (m, h) = (&problem.running, problem.horizon());
            let dx = m[h - 1].diff(&self.trial.x_terminal, &self.traj.x_terminal);
            dv -= self.f_terminal.dot(&(self.vxx_terminal * dx));
            for t in 0..h {
                let dx = m[t].diff(&self.trial.xs[t], &self.traj.xs[t]);
                dv -= self.fs[t].dot(&(self.vxx[t] * dx));
            }
        }
        [self.dg + dv, self.dq - 2.0 * dv]
    }
}
