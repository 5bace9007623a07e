//! Solving a [`ProblemFile`] for a robot: a cold solve from the problem's initial guess
//! (`xs = x0`, `us = u_ref`) and, optionally, the warm-started receding-horizon procedure of
//! the file over its moving target (as `shared/reference/bench/bench_crocoddyl.py` runs it
//! for Crocoddyl: apply `u_0` through the running model, move every node's target, shift,
//! re-solve with 1 or 3 iterations, time the solve only).
//!
//! The core's problem and solver hold a capacity of nodes in their type and take the horizon at
//! run time: [`run`] solves any horizon from 1 to [`HORIZON_CAPACITY`] ([`run_in`] at another
//! capacity), and a solve at `T` nodes does the same arithmetic whatever the capacity.

use std::str::FromStr;
use std::time::Instant;

use gmlmpc_core::multibody::Model;
use gmlmpc_core::ocp::{ActionModel, ControlBounds, ProblemError, TerminalModel};
use gmlmpc_core::solver::{
    BoxFddpVariant, FddpVariant, Solver, SolverError, Stats, Termination, Trajectory, Variant,
};
use nalgebra::{SVector, Vector3};
use serde::Serialize;

use super::problem_file::{
    InstantClock, NU, NV, NX, ProblemFile, ReachingProblem, ReachingTerminal as Terminal,
};

/// The longest horizon this build solves (running nodes): the capacity of [`run`]'s problem
/// and solver; a longer `--horizon` is refused.
pub const HORIZON_CAPACITY: usize = 200;

/// Iterations per warm-started solve of the MPC procedure (the reference's).
pub const MPC_ITERATIONS: [usize; 2] = [1, 3];

/// Iteration bound of a cold solve (the reference's `maxiter`).
pub const COLD_MAX_ITER: usize = 200;

/// Which solver.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SolverKind {
    /// FDDP (control bounds ignored).
    Fddp,
    /// BoxFDDP (control bounds enforced).
    BoxFddp,
}

impl SolverKind {
    /// The command-line name.
    pub fn name(self) -> &'static str {
        match self {
            SolverKind::Fddp => "fddp",
            SolverKind::BoxFddp => "box-fddp",
        }
    }
}

impl FromStr for SolverKind {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "fddp" => Ok(SolverKind::Fddp),
            "box-fddp" => Ok(SolverKind::BoxFddp),
            _ => Err(format!(
                "--solver: unknown solver {s:?} (known: fddp, box-fddp)"
            )),
        }
    }
}

/// What to solve and how.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Options {
    /// The solver.
    pub solver: SolverKind,
    /// Running nodes, `1 ..= HORIZON_CAPACITY`.
    pub horizon: usize,
    /// Control bounds (the default ones or a variant's).
    pub bounds: ControlBounds<NU>,
    /// Stop threshold (`None`: the solver's default, 1e-9 FDDP, 5e-5 BoxFDDP).
    pub th_stop: Option<f64>,
    /// Iteration bound of the cold solve.
    pub max_iter: usize,
    /// Receding-horizon steps for each entry of [`MPC_ITERATIONS`] (`None`: no MPC run).
    pub mpc_steps: Option<usize>,
}

/// Why a run failed.
#[derive(Debug, PartialEq)]
pub enum RunError {
    /// The options are unusable (the message names the option).
    Option(String),
    /// The solver returned an error.
    Solver(SolverError),
}

impl std::fmt::Display for RunError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            RunError::Option(m) => f.write_str(m),
            RunError::Solver(e) => write!(f, "solver failed: {e}"),
        }
    }
}

impl std::error::Error for RunError {}

impl From<SolverError> for RunError {
    fn from(e: SolverError) -> Self {
        RunError::Solver(e)
    }
}

/// Wall time of the phases of one solve.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct PhaseMs {
    /// Derivatives and gaps.
    pub derivatives: f64,
    /// Backward passes.
    pub backward: f64,
    /// Forward passes.
    pub forward: f64,
}

/// One MPC run: `steps` warm-started solves of at most `max_iter` iterations.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct MpcRun {
    /// Iteration bound per solve.
    pub max_iter: usize,
    /// Median wall time of a solve (ms).
    pub solve_ms_median: f64,
    /// 90th percentile (linear interpolation, as numpy's) of the solve time (ms).
    pub solve_ms_p90: f64,
    /// Mean iterations performed per solve.
    pub iterations_mean: f64,
    /// Median over the steps of `‖p_ee(x_k) − p(k·dt)‖` (m).
    pub ee_tracking_error_m_median: f64,
    /// The same at the last step (m).
    pub ee_tracking_error_m_final: f64,
}

/// The MPC part of a report.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct MpcReport {
    /// Receding-horizon steps of each run.
    pub steps: usize,
    /// One run per entry of [`MPC_ITERATIONS`].
    pub runs: Vec<MpcRun>,
}

/// What a run found.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Report {
    /// `fddp` or `box-fddp`.
    pub solver: &'static str,
    /// Running nodes.
    pub horizon: usize,
    /// Stop threshold used.
    pub th_stop: f64,
    /// Whether the cold solve met the stopping rule.
    pub converged: bool,
    /// `converged`, `iteration-limit` or `regularisation-limit`.
    pub termination: &'static str,
    /// Iterations performed.
    pub iterations: usize,
    /// Cost of the initial guess.
    pub initial_cost: f64,
    /// Final cost.
    pub cost: f64,
    /// Final `|d₁ + ½d₂|`.
    pub stop: f64,
    /// `‖p_ee(x_H) − p*‖` (m).
    pub ee_error_m: f64,
    /// Whether every control lies within the bounds.
    pub limits_hold: bool,
    /// `max |u_j| / bound_j` over the trajectory (the bound on the side of the sign of `u_j`).
    pub max_abs_u_over_limit: f64,
    /// Wall time per iteration (ms).
    pub ms_per_iteration: f64,
    /// Wall time of the solve (ms).
    pub ms_total: f64,
    /// Wall time per phase, summed over the solve (ms).
    pub phases_ms: PhaseMs,
    /// The MPC runs, if asked for.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub mpc: Option<MpcReport>,
}

/// Builds and solves the problem for `model` (with end-effector frame `frame_id`), at any
/// horizon up to [`HORIZON_CAPACITY`].
///
/// The problem and the solver workspace are boxed, but they are built on the stack first:
/// call this on a thread with a stack of a few hundred MiB.
pub fn run(
    model: &Model<NV>,
    frame_id: usize,
    file: &ProblemFile,
    options: &Options,
) -> Result<Report, RunError> {
    run_in::<HORIZON_CAPACITY>(model, frame_id, file, options)
}

/// [`run`] with a problem and a solver of capacity `H`: any horizon from 1 to `H`.
pub fn run_in<const H: usize>(
    model: &Model<NV>,
    frame_id: usize,
    file: &ProblemFile,
    options: &Options,
) -> Result<Report, RunError> {
    if let Some(t) = options.th_stop
        && !(t.is_finite() && t >= 0.0)
    {
        return Err(RunError::Option(format!(
            "--th-stop: is {t}, expected a finite number ≥ 0"
        )));
    }
    if options.horizon == 0 {
        return Err(RunError::Option("--horizon: is 0, expected ≥ 1".into()));
    }
    if options.horizon > H {
        return Err(RunError::Option(format!(
            "--horizon: is {}, this build solves at most {H} nodes",
            options.horizon
        )));
    }
    if options.max_iter == 0 {
        return Err(RunError::Option("--max-iter: is 0, expected ≥ 1".into()));
    }
    if options.mpc_steps == Some(0) {
        return Err(RunError::Option("--mpc: is 0, expected ≥ 1".into()));
    }
    match options.solver {
        SolverKind::Fddp => solve::<FddpVariant, H>(model, frame_id, file, options),
        SolverKind::BoxFddp => solve::<BoxFddpVariant, H>(model, frame_id, file, options),
    }
}

/// Not inlined: the problem and the solver of `H` nodes pass through its frame before they are
/// boxed, and [`run_in`]'s checks must not need that stack.
#[inline(never)]
fn solve<V: Variant, const H: usize>(
    model: &Model<NV>,
    frame_id: usize,
    file: &ProblemFile,
    options: &Options,
) -> Result<Report, RunError> {
    let problem_error = |e| RunError::Solver(SolverError::Problem(e));
    let mut problem = file
        .problem::<H>(model, frame_id, options.bounds)
        .map_err(problem_error)?;
    problem
        .set_horizon(options.horizon)
        .map_err(problem_error)?;
    let mut solver: Box<Solver<V, NX, NU, H>> = Box::default();
    if let Some(t) = options.th_stop {
        solver.settings.th_stop = t;
    }
    let guess = Trajectory::constant_over(options.horizon, file.x0, file.task.u_ref)
        .map_err(|e| problem_error(ProblemError::Horizon(e)))?;
    let clock = InstantClock(Instant::now());
    solver.settings.max_iter = options.max_iter;
    solver.set_trajectory(&guess);
    let stats = solver.solve_with(&mut problem, false, &clock, &mut |_| {})?;
    let traj = solver.trajectory();
    let ee_error_m = (ee_position(problem.terminal(), &traj.x_terminal)? - file.task.target).norm();
    let limits_hold = traj.us().iter().all(|u| options.bounds.contains(u));
    let max_abs_u_over_limit = max_abs_u_over_limit(traj.us(), &options.bounds);
    let ms = |ns: u64| ns as f64 * 1e-6;
    let t = stats.time;
    let mpc = match options.mpc_steps {
        Some(steps) => Some(MpcReport {
            steps,
            runs: MPC_ITERATIONS
                .iter()
                .map(|&max_iter| {
                    mpc_run(
                        &mut problem,
                        &mut solver,
                        file,
                        &guess,
                        &clock,
                        steps,
                        max_iter,
                    )
                })
                .collect::<Result<_, _>>()?,
        }),
        None => None,
    };
    Ok(Report {
        solver: options.solver.name(),
        horizon: problem.horizon(),
        th_stop: solver.settings.th_stop,
        converged: stats.converged(),
        termination: match stats.termination {
            Termination::Converged => "converged",
            Termination::IterationLimit => "iteration-limit",
            Termination::RegularisationLimit => "regularisation-limit",
        },
        iterations: stats.iterations,
        initial_cost: stats.initial_cost,
        cost: stats.cost,
        stop: stats.stop,
        ee_error_m,
        limits_hold,
        max_abs_u_over_limit,
        ms_per_iteration: ms(t.total_ns) / stats.iterations.max(1) as f64,
        ms_total: ms(t.total_ns),
        phases_ms: PhaseMs {
            derivatives: ms(t.derivatives_ns),
            backward: ms(t.backward_ns),
            forward: ms(t.forward_ns),
        },
        mpc,
    })
}

/// The receding-horizon procedure of the problem file: targets `p(t + i·dt)` at node `i`,
/// a converged cold solve (not timed), then `steps` times: apply `u_0` through the running
/// model (plant = model), move the targets, warm start by shifting, solve with `max_iter`
/// iterations.
fn mpc_run<V: Variant, const H: usize>(
    problem: &mut ReachingProblem<'_, H>,
    solver: &mut Solver<V, NX, NU, H>,
    file: &ProblemFile,
    guess: &Trajectory<NX, NU, H>,
    clock: &InstantClock,
    steps: usize,
    max_iter: usize,
) -> Result<MpcRun, RunError> {
    let dt = file.task.dt;
    let set_targets = |problem: &mut ReachingProblem<'_, H>, t: f64| {
        for (i, node) in problem.running_mut().iter_mut().enumerate() {
            node.costs.2.target = file.mpc.at(t + i as f64 * dt);
        }
        let horizon = problem.horizon();
        problem.terminal_mut().costs.1.target = file.mpc.at(t + horizon as f64 * dt);
    };
    set_targets(problem, 0.0);
    problem
        .set_x0(file.x0)
        .map_err(|e| RunError::Solver(SolverError::Problem(e)))?;
    solver.settings.max_iter = COLD_MAX_ITER;
    solver.set_trajectory(guess);
    solver.solve(problem, false)?;
    let plant = problem.running()[0];
    let mut plant_data = Box::new(plant.create_data());
    let mut x = file.x0;
    let (mut times, mut errors) = (Vec::with_capacity(steps), Vec::with_capacity(steps));
    let mut iterations = 0;
    solver.settings.max_iter = max_iter;
    for k in 0..steps {
        (x, _) = plant
            .calc(&mut plant_data, &x, &solver.trajectory().us()[0])
            .map_err(|e| RunError::Solver(SolverError::Model(e)))?;
        let t = (k + 1) as f64 * dt;
        set_targets(problem, t);
        problem
            .set_x0(x)
            .map_err(|e| RunError::Solver(SolverError::Problem(e)))?;
        solver.shift();
        let mut warm = *solver.trajectory();
        warm.xs_mut()[0] = x;
        solver.set_trajectory(&warm);
        let stats: Stats = solver.solve_with(problem, false, clock, &mut |_| {})?;
        times.push(stats.time.total_ns as f64 * 1e-6);
        iterations += stats.iterations;
        errors.push((ee_position(problem.terminal(), &x)? - file.mpc.at(t)).norm());
    }
    let final_error = errors.last().copied().unwrap_or(f64::NAN);
    Ok(MpcRun {
        max_iter,
        solve_ms_median: percentile(&mut times, 50.0),
        solve_ms_p90: percentile(&mut times, 90.0),
        iterations_mean: iterations as f64 / steps as f64,
        ee_tracking_error_m_median: percentile(&mut errors, 50.0),
        ee_tracking_error_m_final: final_error,
    })
}

/// End-effector position at state `x`, through the terminal node's kinematics.
fn ee_position(terminal: &Terminal<'_>, x: &SVector<f64, NX>) -> Result<Vector3<f64>, RunError> {
    let mut data = Box::new(terminal.create_data());
    terminal
        .calc(&mut data, x)
        .map_err(|e| RunError::Solver(SolverError::Model(e)))?;
    Ok(data.frame.translation)
}

/// `max_{t,j} |u_j| / b_j` with `b_j` the upper bound for `u_j ≥ 0`, `−lower` otherwise
/// (Crocoddyl's `|u| / u_ub` for symmetric bounds); a zero bound counts as 0 for `u_j = 0`
/// and as infinite otherwise.
fn max_abs_u_over_limit(us: &[SVector<f64, NU>], bounds: &ControlBounds<NU>) -> f64 {
    let mut worst: f64 = 0.0;
    for u in us {
        for j in 0..NU {
            let b = if u[j] >= 0.0 {
                bounds.upper[j]
            } else {
                -bounds.lower[j]
            };
            let r = if u[j] == 0.0 {
                0.0
            } else if b > 0.0 {
                u[j].abs() / b
            } else {
                f64::INFINITY
            };
            worst = worst.max(r);
        }
    }
    worst
}

/// The `q`-th percentile with linear interpolation between order statistics (numpy's
/// default); sorts `v`; NaN for an empty slice.
fn percentile(v: &mut [f64], q: f64) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(f64::total_cmp);
    let pos = q / 100.0 * (v.len() - 1) as f64;
    let (lo, frac) = (pos.floor() as usize, pos.fract());
    match v.get(lo + 1) {
        Some(hi) => v[lo] + frac * (hi - v[lo]),
        None => v[lo],
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn percentile_interpolates_like_numpy() {
        let mut v = [4.0, 1.0, 3.0, 2.0];
        assert_eq!(percentile(&mut v, 50.0), 2.5);
        assert!((percentile(&mut v, 90.0) - 3.7).abs() < 1e-12);
        assert_eq!(percentile(&mut [5.0], 90.0), 5.0);
        assert!(percentile(&mut [], 50.0).is_nan());
    }

    #[test]
    fn limit_ratio_uses_the_bound_on_the_side_of_the_sign() {
        let mut b = ControlBounds {
            lower: SVector::from_element(-2.0),
            upper: SVector::from_element(4.0),
        };
        let mut u = [SVector::zeros(); 2];
        u[0][3] = -1.0;
        u[1][5] = 3.0;
        assert_eq!(max_abs_u_over_limit(&u, &b), 0.75);
        b.upper[5] = 0.0;
        assert_eq!(max_abs_u_over_limit(&u, &b), f64::INFINITY);
    }

    #[test]
    fn unknown_solver_and_horizon_are_named() {
        assert_eq!(
            "ddp".parse::<SolverKind>().unwrap_err(),
            "--solver: unknown solver \"ddp\" (known: fddp, box-fddp)"
        );
        assert_eq!("box-fddp".parse(), Ok(SolverKind::BoxFddp));
        let file = super::super::ProblemFile::parse(
            include_str!(concat!(
                env!("CARGO_MANIFEST_DIR"),
                "/../tests/fixtures/ocp/mobile_iiwa14_ocp.json"
            )),
            "p.json",
        )
        .unwrap();
        let model = &gmlmpc_core::robots::MOBILE_IIWA14;
        let options = Options {
            solver: SolverKind::Fddp,
            horizon: 201,
            bounds: file.task.bounds,
            th_stop: None,
            max_iter: 200,
            mpc_steps: None,
        };
        assert_eq!(
            run(model, 0, &file, &options).unwrap_err().to_string(),
            "--horizon: is 201, this build solves at most 200 nodes"
        );
        assert_eq!(
            run_in::<30>(
                model,
                0,
                &file,
                &Options {
                    horizon: 31,
                    ..options
                }
            )
            .unwrap_err()
            .to_string(),
            "--horizon: is 31, this build solves at most 30 nodes"
        );
        let options = Options {
            th_stop: Some(f64::NAN),
            ..options
        };
        assert!(
            run(model, 0, &file, &options)
                .unwrap_err()
                .to_string()
                .starts_with("--th-stop: is NaN")
        );
    }
}
