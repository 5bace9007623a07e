//! [`Controller`]: one control tick, measurement and reference in, torque out.

use nalgebra::{ArrayStorage, SVector};

use super::config::{Config, ConfigError};
use super::latency::{self, CommandHistory};
use super::measurement::Measurement;
use super::reference::{NodeReference, Reference};
use super::safe::safe_command;
use super::status::{Counters, Fault, Status, TickTimes};
use super::task_errors::TaskErrors;
use crate::adapt::{EeMotion, Estimator, Observation, Standard};
use crate::algorithms::{forward_kinematics_acc, generalized_gravity, rnea_fext};
use crate::contact::{
    EeContact, Error as ContactError, FrameMotion, FrameReference, SmdEnvironment, TrackingErrors,
};
use crate::multibody::{Data, Model};
use crate::ocp::{
    ControlRegularisation, FramePlacement, FreeFwdData, FreeFwdEuler, Integrator, InvalidHorizon,
    NodeContact, Problem, ProblemError, StateRegularisation, TerminalCosts,
};
use crate::solver::{BoxFddp, Clock, NoClock, Settings, SolverError, Trajectory};
use crate::spatial::Se3;
use crate::zero::vector;

/// Running costs of the tracking problem: state regularisation toward `x_d`, control
/// regularisation toward the holding torque, end-effector placement toward its reference.
pub type TrackingCosts<const NX: usize, const NU: usize> = (
    StateRegularisation<NX>,
    ControlRegularisation<NU>,
    FramePlacement,
);

/// Terminal costs of the tracking problem: state regularisation and end-effector placement.
pub type TerminalTrackingCosts<const NX: usize> = (StateRegularisation<NX>, FramePlacement);

/// A running node of the controller's problem: forward dynamics with the contact wrench,
/// semi-implicit Euler, [`TrackingCosts`], torque limits.
pub type RunningNode<'m, const NV: usize, const NX: usize> =
    FreeFwdEuler<'m, TrackingCosts<NX, NV>, NV, NX, NV>;

/// The terminal node of the controller's problem.
pub type TerminalNode<'m, const NV: usize, const NX: usize> =
    TerminalCosts<'m, TerminalTrackingCosts<NX>, NV, NX>;

/// The controller's optimal-control problem over up to `H` nodes.
pub type TrackingProblem<'m, const NV: usize, const NX: usize, const H: usize> =
    Problem<RunningNode<'m, NV, NX>, TerminalNode<'m, NV, NX>, NX, NV, H>;

/// What a tick outputs: the torque to command and the report.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Command<const NV: usize> {
    /// Joint torques (N·m, N for prismatic joints), within the torque limits.
    pub tau: SVector<f64, NV>,
    /// Fault, estimate, solver statistics, counters, timings.
    pub status: Status,
}

/// The gmL-MPC controller (or any of its baselines, by the estimator `E`) on robot `model`
/// with `NV` joints, `NX = 2·NV` states, `EX` observed task errors and a horizon of
/// [`Config::horizon`] nodes up to the capacity `H` (the workspaces are sized for `H`, the
/// problem and every loop of a tick run over the configured horizon).
///
/// One [`step`](Self::step) per control period: checks the measurement, forms the task errors
/// `e_x` and the end-effector motion, updates the estimator, puts the estimated environment's
/// contact wrench (eq. 3, with the PD surrogate of eq. 4) and the sampled references into every
/// node, warm-starts BoxFDDP from the previous solution shifted by one node (the old terminal
/// state becomes the last running state, under the torque that holds its velocity there, see
/// [`FreeFwdEuler::zero_acceleration_step`](crate::ocp::FreeFwdEuler::zero_acceleration_step)),
/// solves with a bounded number of iterations, and outputs `τ = u₀` (the measured state is `x₀`, so the
/// feedback term `K₀ (x − x₀)` vanishes) clamped to the torque limits. Any failure gives the
/// safe command (gravity compensation, see [`safe_command`](super::safe_command)) with a
/// [`Fault`], and the next tick starts cold.
///
/// Every array is inside (about 1.9 MB at `NV = 10`, `H = 50`; 19 kB of multibody data and
/// 17 kB of solver workspace per node of capacity), so keep it in a `Box` on a host ([`new`](Self::new))
/// and in a `static` on a microcontroller: [`blank`](Self::blank) is `const`, and
/// [`configure`](Self::configure) fills it in place (`new` is the two together).
pub struct Controller<'m, E, const NV: usize, const NX: usize, const EX: usize, const H: usize> {
    model: &'m Model<NV>,
    frame_id: usize,
    config: Config<NV, EX>,
    estimator: Option<E>,
    problem: TrackingProblem<'m, NV, NX, H>,
    solver: BoxFddp<NX, NV, H>,
    data: Data<NV>,
    previous: Option<Measurement<NV>>,
    history: CommandHistory<NV>,
    warm: bool,
    counters: Counters,
}

impl<'m, E, const NV: usize, const NX: usize, const EX: usize, const H: usize>
    Controller<'m, E, NV, NX, EX, H>
where
    E: Estimator<EX>,
{
    /// A blank controller on `model`: every workspace zeroed, no configuration and no
    /// estimator, so every [`step`](Self::step) gives zero torque and [`Fault::Unconfigured`]
    /// until [`configure`](Self::configure) succeeds. `const`, so a microcontroller can hold
    /// the controller in a `static` (initialised at compile time, configured in place):
    ///
    /// ```
    /// use gmlmpc_core::adapt::Standard;
    /// use gmlmpc_core::controller::Controller;
    /// use gmlmpc_core::robots::MOBILE_PANDA;
    ///
    /// static BLANK: Controller<'static, Standard, 10, 20, 6, 2> = Controller::blank(&MOBILE_PANDA);
    /// assert!(BLANK.estimator().is_none());
    /// ```
    pub const fn blank(model: &'m Model<NV>) -> Self {
        const { assert!(NX == 2 * NV, "x = (q, v)") };
        let config = Config::BLANK;
        let (running, terminal) = Self::nodes(model, 0, &config);
        Controller {
            model,
            frame_id: 0,
            config,
            estimator: None,
            problem: Problem::from_parts(
                vector(),
                [running; H],
                terminal,
                [const { FreeFwdData::new() }; H],
                FreeFwdData::new(),
            ),
            solver: BoxFddp::with_settings(Settings::box_fddp()),
            data: Data::new(),
            previous: None,
            history: CommandHistory::EMPTY,
            warm: false,
            counters: Counters::ZERO,
        }
    }

    /// Configures the controller in place for the end-effector frame `frame_id` of its model,
    /// with `config` and `estimator`: checks them (the horizon against the capacity `H`:
    /// [`ConfigError::Horizon`]), writes the nodes of the problem and starts
    /// over as [`reset`](Self::reset) does (the next tick starts cold; the counters keep
    /// counting). On an error the controller is left unconfigured.
    pub fn configure(
        &mut self,
        frame_id: usize,
        config: Config<NV, EX>,
        estimator: E,
    ) -> Result<(), ConfigError> {
        self.estimator = None;
        config.validate()?;
        self.model
            .frames
            .get(frame_id)
            .ok_or(ConfigError::UnknownFrame)?;
        if !self.solver.settings.is_valid() {
            return Err(ConfigError::SolverSettings);
        }
        let horizon = InvalidHorizon::check(config.horizon, H).map_err(ConfigError::Horizon)?;
        self.problem
            .set_horizon(horizon)
            .map_err(ConfigError::Problem)?;
        let (running, terminal) = Self::nodes(self.model, frame_id, &config);
        for node in self.problem.running_mut() {
            *node = running;
        }
        *self.problem.terminal_mut() = terminal;
        self.problem
            .set_x0(vector())
            .map_err(ConfigError::Problem)?;
        self.problem.validate().map_err(ConfigError::Problem)?;
        self.frame_id = frame_id;
        self.config = config;
        self.estimator = Some(estimator);
        self.previous = None;
        self.history.clear();
        self.warm = false;
        Ok(())
    }

    /// A controller for the end-effector frame `frame_id` of `model`: a
    /// [`blank`](Self::blank) one, [`configure`](Self::configure)d.
    pub fn new(
        model: &'m Model<NV>,
        frame_id: usize,
        config: Config<NV, EX>,
        estimator: E,
    ) -> Result<Self, ConfigError> {
        let mut controller = Self::blank(model);
        controller.configure(frame_id, config, estimator)?;
        Ok(controller)
    }

    /// The running and terminal nodes of the problem for `config` on frame `frame_id`; every
    /// reference zero (each tick sets them).
    const fn nodes(
        model: &'m Model<NV>,
        frame_id: usize,
        config: &Config<NV, EX>,
    ) -> (RunningNode<'m, NV, NX>, TerminalNode<'m, NV, NX>) {
        let w = &config.weights;
        // The activation on x = (q, v).
        let mut activation = [0.0; NX];
        let mut i = 0;
        while i < NV {
            activation[i] = w.state_q.data.0[0][i];
            activation[NV + i] = w.state_v.data.0[0][i];
            i += 1;
        }
        let activation = SVector::from_array_storage(ArrayStorage([activation]));
        let running = FreeFwdEuler {
            model,
            frame_id,
            dt: config.node_dt,
            integrator: Integrator::SemiImplicitEuler,
            costs: (
                StateRegularisation {
                    weight: w.state,
                    reference: vector(),
                    activation,
                },
                ControlRegularisation {
                    weight: w.control,
                    reference: vector(),
                },
                FramePlacement {
                    weight: w.ee_placement,
                    reference: Se3::IDENTITY,
                    activation: w.ee_activation,
                },
            ),
            bounds: Some(config.torque_limits),
            contact: None,
        };
        let terminal = TerminalCosts {
            model,
            frame_id,
            costs: (
                StateRegularisation {
                    weight: w.terminal_state,
                    reference: vector(),
                    activation,
                },
                FramePlacement {
                    weight: w.terminal_ee_placement,
                    reference: Se3::IDENTITY,
                    activation: w.ee_activation,
                },
            ),
        };
        (running, terminal)
    }

    /// One tick (no timings); see [`step_with_clock`](Self::step_with_clock).
    pub fn step<R: Reference<NV>>(
        &mut self,
        measurement: &Measurement<NV>,
        reference: &R,
    ) -> Command<NV> {
        self.step_with_clock(measurement, reference, &NoClock)
    }

    /// One tick, its parts timed by `clock`: the torque to command now and the report. Never
    /// panics; every failure gives the safe command and a [`Fault`].
    pub fn step_with_clock<R: Reference<NV>, C: Clock>(
        &mut self,
        measurement: &Measurement<NV>,
        reference: &R,
        clock: &C,
    ) -> Command<NV> {
        let start = clock.now_ns();
        let mut time = TickTimes::default();
        let mut task_errors = TaskErrors::ZERO;
        let mut stats = None;
        let result = self.tick(
            measurement,
            reference,
            clock,
            &mut time,
            &mut task_errors,
            &mut stats,
        );
        self.counters.ticks += 1;
        let (tau, fault, estimate) = match result {
            Ok((tau, estimate)) => (tau, None, estimate),
            Err(fault) => {
                self.warm = false;
                self.counters.faults += 1;
                match fault {
                    Fault::NonFiniteMeasurement | Fault::MeasurementJump => {
                        self.counters.rejected_measurements += 1
                    }
                    Fault::Estimator(_) => self.counters.estimator_failures += 1,
                    Fault::Solver(_) | Fault::NonFiniteCommand => {
                        self.counters.solver_failures += 1
                    }
                    Fault::NonFiniteReference | Fault::TaskErrors(_) | Fault::Unconfigured => {}
                }
                // After a jump the new reading is suspect: hold the last believed one.
                let q = match fault {
                    Fault::MeasurementJump => self.previous.as_ref().map(|m| &m.q),
                    _ => Some(&measurement.q),
                };
                let tau = safe_command(self.model, &mut self.data, q, &self.config.torque_limits);
                let estimate = self
                    .estimator
                    .as_ref()
                    .map_or(Standard::ESTIMATE, |e| e.estimate());
                (tau, Some(fault), estimate)
            }
        };
        if measurement.is_finite() {
            self.previous = Some(*measurement);
        }
        self.history.push(&tau);
        self.counters.rejected_estimates = estimate.status.rejected;
        time.total_ns = clock.now_ns().saturating_sub(start);
        Command {
            tau,
            status: Status {
                fault,
                estimate,
                solver: stats,
                task_errors,
                counters: self.counters,
                time,
            },
        }
    }

    /// The tick proper; `Err` is the fault that makes it give the safe command.
    fn tick<R: Reference<NV>, C: Clock>(
        &mut self,
        m: &Measurement<NV>,
        reference: &R,
        clock: &C,
        time: &mut TickTimes,
        task_errors: &mut TaskErrors,
        stats: &mut Option<crate::solver::Stats>,
    ) -> Result<(SVector<f64, NV>, crate::adapt::Estimate), Fault> {
        let t0 = clock.now_ns();
        if self.estimator.is_none() {
            return Err(Fault::Unconfigured);
        }
        if !m.is_finite() {
            return Err(Fault::NonFiniteMeasurement);
        }
        if let Some(previous) = &self.previous
            && !self.config.jump.accepts(previous, m)
        {
            return Err(Fault::MeasurementJump);
        }
        let m = &self.compensate_latency(m, reference)?;
        let now = reference.at(m.t);
        if !now.is_finite() {
            return Err(Fault::NonFiniteReference);
        }
        // Task errors and end-effector motion at the measured state.
        forward_kinematics_acc(self.model, &mut self.data, &m.q, &m.v, &SVector::zeros());
        let ee = FrameMotion::from_data(self.model, &self.data, self.frame_id)
            .map_err(Fault::TaskErrors)?;
        let errors = TrackingErrors::new(&ee, &now.ee).map_err(Fault::TaskErrors)?;
        *task_errors = TaskErrors::new(&errors, &now.q, &now.v, &m.q, &m.v);
        let observation = Observation {
            e_x: self.config.columns.select(task_errors),
            ee: EeMotion {
                pose_error: errors.pose,
                twist_error: errors.twist,
                twist: ee.twist.to_vector(),
                acceleration: self.config.gains.acceleration(&now.ee, &errors),
            },
        };
        let t1 = clock.now_ns();
        time.errors_ns = t1.saturating_sub(t0);
        let Some(estimator) = self.estimator.as_mut() else {
            return Err(Fault::Unconfigured);
        };
        let estimate = estimator
            .update(&observation, self.config.period)
            .map_err(Fault::Estimator)?;
        let t2 = clock.now_ns();
        time.estimator_ns = t2.saturating_sub(t1);
        // References and contact into the nodes.
        let environment = estimate.environment;
        let u_ref = self
            .holding_torque(&environment, &now)
            .map_err(Fault::TaskErrors)?;
        let (model, frame_id, gains) = (self.model, self.frame_id, self.config.gains);
        let contact =
            |r: &NodeReference<NV>| node_contact(model, frame_id, gains, environment, r.ee);
        let dt = self.config.node_dt;
        for (k, node) in self.problem.running_mut().iter_mut().enumerate() {
            let r = if k == 0 {
                now
            } else {
                reference.at(m.t + k as f64 * dt)
            };
            if !r.is_finite() {
                return Err(Fault::NonFiniteReference);
            }
            node.costs.0.reference = r.state();
            node.costs.1.reference = u_ref;
            node.costs.2.reference = r.ee.placement;
            node.contact = contact(&r);
        }
        let h = self.problem.horizon();
        let r = reference.at(m.t + h as f64 * dt);
        if !r.is_finite() {
            return Err(Fault::NonFiniteReference);
        }
        let terminal = self.problem.terminal_mut();
        terminal.costs.0.reference = r.state();
        terminal.costs.1.reference = r.ee.placement;
        // Warm start (or cold after a fault), bounded solve.
        let x = m.state::<NX>();
        self.problem
            .set_x0(x)
            .map_err(|_| Fault::NonFiniteMeasurement)?;
        let (max_iter, line_search_steps) = if self.warm {
            // The old terminal state becomes the last running state, under the torque that
            // holds its velocity on that node (not the repeated last control, which leaves a
            // gap there: `H_env K_P e` of eq. 4 pushes hard where the plan's end is far from
            // a reference that has just moved).
            let x_last = self.solver.trajectory().x_terminal;
            let (u_last, x_terminal) = self.problem.running()[h - 1]
                .zero_acceleration_step(&mut self.data, &x_last)
                .map_err(|e| Fault::Solver(SolverError::Model(e)))?;
            self.solver.shift_with(u_last, x_terminal);
            (self.config.max_iterations, self.config.line_search_steps)
        } else {
            let guess = Trajectory::constant_over(h, x, u_ref)
                .map_err(|e| Fault::Solver(SolverError::Problem(ProblemError::Horizon(e))))?;
            self.solver.set_trajectory(&guess);
            let cold = Settings::box_fddp().line_search_steps;
            (self.config.cold_iterations, cold)
        };
        self.solver.settings.max_iter = max_iter;
        self.solver.settings.line_search_steps = line_search_steps;
        let solved = self
            .solver
            .solve_with(&mut self.problem, false, clock, &mut |_| {})
            .map_err(Fault::Solver)?;
        *stats = Some(solved);
        time.solver_ns = clock.now_ns().saturating_sub(t2);
        let u0 = self.share_contact(self.solver.trajectory().us()[0], &x)?;
        if !u0.iter().all(|u| u.is_finite()) {
            return Err(Fault::NonFiniteCommand);
        }
        let tau = self.config.torque_limits.clamp(&u0);
        if tau != u0 {
            self.counters.torque_clamps += 1;
        }
        self.warm = true;
        Ok((tau, estimate))
    }

    /// `u₀ − (1 − s) ∘ J_eeᵀ λ_c(x₀)`, the contact's load left out of the joints whose drives
    /// reject it ([`Config::contact_share`] `s`); `u₀` itself when every share is 1.
    fn share_contact(
        &mut self,
        u0: SVector<f64, NV>,
        x: &SVector<f64, NX>,
    ) -> Result<SVector<f64, NV>, Fault> {
        let share = &self.config.contact_share;
        if share.iter().all(|&s| s == 1.0) {
            return Ok(u0);
        }
        let first = self.problem.running().first().ok_or(Fault::Unconfigured)?;
        let contact = first
            .contact_torque(&mut self.data, x)
            .map_err(|e| Fault::Solver(SolverError::Model(e)))?;
        Ok(u0 - (SVector::repeat(1.0) - share).component_mul(&contact))
    }

    /// The measurement predicted over [`Config::latency`] to when this tick's torque acts (see
    /// [`latency`]), stamped with that time; `m` itself with no latency configured.
    fn compensate_latency<R: Reference<NV>>(
        &mut self,
        m: &Measurement<NV>,
        reference: &R,
    ) -> Result<Measurement<NV>, Fault> {
        let delay = self.config.latency;
        if delay == 0.0 {
            return Ok(*m);
        }
        let t = m.t + delay;
        let r = reference.at(t);
        if !r.is_finite() {
            return Err(Fault::NonFiniteReference);
        }
        let environment = self
            .estimator
            .as_ref()
            .map_or(SmdEnvironment::NONE, |e| e.estimate().environment);
        let contact = node_contact(
            self.model,
            self.frame_id,
            self.config.gains,
            environment,
            r.ee,
        );
        let predicted = latency::predict(
            self.model,
            &mut self.data,
            contact.as_ref(),
            &self.history,
            (m.q, m.v),
            delay,
            self.config.period,
        );
        let (q, v) = match predicted {
            Some(state) => state.map_err(Fault::TaskErrors)?,
            None => (m.q, m.v),
        };
        Ok(Measurement { q, v, t })
    }

    /// The torque that holds `r.q` at rest against gravity and the wrench of `environment`
    /// there (the control regularisation's reference): `rnea(q_d, 0, 0, fext(λ_s))`, which is
    /// `g(q_d) + Jᵀ λ_s`.
    ///
    /// At rest on the reference placement every other term of eq. (3) vanishes (no twist, no
    /// error, and eq. (4)'s acceleration at rest is zero), so `λ_c = λ_s`. Evaluating eq. (3)
    /// at `v = 0` against the *moving* reference instead would put `H_env K_D ν_d + H_env ẍ_d`
    /// into it, a pull toward a force the held robot does not need, growing with the
    /// reference's speed.
    fn holding_torque(
        &mut self,
        environment: &SmdEnvironment,
        r: &NodeReference<NV>,
    ) -> Result<SVector<f64, NV>, ContactError> {
        let zero = SVector::zeros();
        let tau = if *environment == SmdEnvironment::NONE {
            *generalized_gravity(self.model, &mut self.data, &r.q)
        } else {
            let contact = EeContact {
                model: self.model,
                frame_id: self.frame_id,
                environment: *environment,
                gains: self.config.gains,
            };
            let at_rest = FrameReference::at_rest(r.ee.placement);
            let (_, fext) = contact.calc(&mut self.data, &r.q, &zero, &at_rest)?;
            *rnea_fext(self.model, &mut self.data, &r.q, &zero, &zero, &fext)
        };
        if tau.iter().all(|x| x.is_finite()) {
            Ok(tau)
        } else {
            Err(ContactError::NonFinite)
        }
    }

    /// Forgets the previous measurement and solution (the next tick starts cold) and resets
    /// the estimator; the counters keep counting.
    pub fn reset(&mut self) {
        self.previous = None;
        self.history.clear();
        self.warm = false;
        if let Some(estimator) = self.estimator.as_mut() {
            estimator.reset();
        }
    }

    /// The configuration (all zeros while the controller is blank).
    pub fn config(&self) -> &Config<NV, EX> {
        &self.config
    }

    /// The estimator; `None` while the controller is blank.
    pub fn estimator(&self) -> Option<&E> {
        self.estimator.as_ref()
    }

    /// The solver: the planned trajectory and the feedback gains of the last solve.
    pub fn solver(&self) -> &BoxFddp<NX, NV, H> {
        &self.solver
    }

    /// The optimal-control problem as the last tick set it up.
    pub fn problem(&self) -> &TrackingProblem<'m, NV, NX, H> {
        &self.problem
    }

    /// The counters.
    pub fn counters(&self) -> &Counters {
        &self.counters
    }
}

/// The contact of a node whose end effector tracks `reference` in `environment` (eq. 3 with
/// the PD surrogate of eq. 4), `None` for no environment.
fn node_contact<const NV: usize>(
    model: &Model<NV>,
    frame_id: usize,
    gains: crate::contact::PdGains,
    environment: SmdEnvironment,
    reference: FrameReference,
) -> Option<NodeContact<'_, NV>> {
    (environment != SmdEnvironment::NONE).then_some(NodeContact {
        model: EeContact {
            model,
            frame_id,
            environment,
            gains,
        },
        reference,
    })
}
