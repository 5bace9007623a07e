//! What a closed-loop run records: one [`Sample`] per controller tick and a [`Summary`], in a
//! [`RunRecord`] that serialises to JSON (serde) for the experiments' reports.

use gmlmpc_core::adapt::{MAX_TASKS, Params};
use gmlmpc_core::controller::{E_X_LEN, Status};
use gmlmpc_core::solver::{Stats, Termination};
use serde::Serialize;

use super::ControllerKind;
use crate::plant::Environment;
use crate::tasks::{NV, TaskKind};

/// The estimated SMD parameters of eq. (3) (the paper's `a = [m, I, f_s]`, `b`, `κ`).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Estimates {
    /// Mass m (kg).
    pub mass: f64,
    /// Inertia diagonal (kg·m²).
    pub inertia: [f64; 3],
    /// Damping b (kg/s).
    pub damping: f64,
    /// Stiffness κ (kg/s²).
    pub stiffness: f64,
    /// Static force f_s, world axes (N).
    pub static_force: [f64; 3],
}

impl From<&Params> for Estimates {
    fn from(p: &Params) -> Self {
        Estimates {
            mass: p.mass,
            inertia: p.inertia,
            damping: p.damping,
            stiffness: p.stiffness,
            static_force: p.static_force,
        }
    }
}

/// The solver's report of one tick.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct SolverSample {
    /// Iterations performed.
    pub iterations: usize,
    /// Whether the stopping rule was met.
    pub converged: bool,
    /// Whether the iteration bound ended the solve (the usual case of a real-time MPC).
    pub iteration_limit: bool,
    /// Cost of the returned trajectory.
    pub cost: f64,
    /// ∞-norm of the gaps of the returned trajectory.
    pub gap_norm: f64,
}

impl From<&Stats> for SolverSample {
    fn from(s: &Stats) -> Self {
        SolverSample {
            iterations: s.iterations,
            converged: s.converged(),
            iteration_limit: s.termination == Termination::IterationLimit,
            cost: s.cost,
            gap_norm: s.gap_norm,
        }
    }
}

/// One controller tick.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Sample {
    /// Time of the measurement (s).
    pub t: f64,
    /// The task's error metric at `t` ([`Task::error`](crate::tasks::Task::error)).
    pub error: f64,
    /// The full task errors e_x (layout of `gmlmpc_core::controller::E_X_NAMES`).
    pub e_x: [f64; E_X_LEN],
    /// The estimator's selected task (the bank index of its first model), if any.
    pub selected_task: Option<usize>,
    /// The model of the selected task whose GMM_A drove eq. (8) (bank index), if any.
    pub selected_model: Option<usize>,
    /// The eq. (7) weight of each task of the bank (empty without a bank).
    pub weights: Vec<f64>,
    /// The estimate handed to the MPC.
    pub estimates: Estimates,
    /// The solver's report, `None` when the tick faulted before or in the solve.
    pub solver: Option<SolverSample>,
    /// Why the tick gave the safe command, if it did.
    pub fault: Option<String>,
    /// Whether any joint's command is at its torque limit.
    pub torque_limited: bool,
    /// The commanded torque (N·m, N).
    pub tau: [f64; NV],
    /// Why the estimator's monitor fell back this tick (`ood`, `range`, `tracking`), if it did.
    pub fallback: Option<&'static str>,
    /// The estimator's evidence (best eq. (6) score, nats), if it has a bank.
    pub evidence: Option<f64>,
}

impl Sample {
    /// The sample of a tick at `t` with task error `error`, `tau` commanded under `status`;
    /// `bank` tasks' weights are kept.
    pub(crate) fn new(
        t: f64,
        error: f64,
        tau: [f64; NV],
        torque_limited: bool,
        status: &Status,
        bank: usize,
    ) -> Sample {
        let e = &status.estimate;
        Sample {
            t,
            error,
            e_x: status.task_errors.0,
            selected_task: e.status.task,
            selected_model: e.status.model,
            weights: e.status.weights[..bank.min(MAX_TASKS)].to_vec(),
            estimates: Estimates::from(&e.params),
            solver: status.solver.as_ref().map(SolverSample::from),
            fault: status.fault.map(|f| f.to_string()),
            torque_limited,
            tau,
            fallback: e.status.fallback.map(|f| f.name()),
            evidence: e.status.evidence,
        }
    }
}

/// The environment's parameters as the reports name them (absent ones `None`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct EnvironmentParams {
    /// Payload, cube or door mass (kg).
    pub mass: Option<f64>,
    /// Floor friction coefficient.
    pub mu: Option<f64>,
    /// Door hinge damping b (N·m·s/rad).
    pub damping: Option<f64>,
    /// Door hinge spring κ (N·m/rad).
    pub stiffness: Option<f64>,
}

impl From<&Environment> for EnvironmentParams {
    fn from(e: &Environment) -> Self {
        match *e {
            Environment::None => EnvironmentParams::default(),
            Environment::Payload { mass } => EnvironmentParams {
                mass: Some(mass),
                ..Default::default()
            },
            Environment::Cube { mass, mu } => EnvironmentParams {
                mass: Some(mass),
                mu: Some(mu),
                ..Default::default()
            },
            Environment::Door {
                mass,
                damping,
                stiffness,
                mu,
            } => EnvironmentParams {
                mass: Some(mass),
                mu: Some(mu),
                damping: Some(damping),
                stiffness: Some(stiffness),
            },
        }
    }
}

/// The summary numbers of a run.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Summary {
    /// Root mean square of the error metric over every tick.
    pub rmse: f64,
    /// The same over the ticks of the last third of the run's duration.
    pub rmse_last_third: f64,
    /// The error metric at the last tick.
    pub final_error: f64,
    /// The task selected at the end of the run (estimators with a bank; the bank index of its
    /// first model), if any.
    pub selected_task: Option<usize>,
    /// The model of that task driving eq. (8) at the end of the run, if any.
    pub selected_model: Option<usize>,
    /// Time from the first contact (t = 0: every task starts in contact) to the first tick
    /// of the final selection's uninterrupted streak (s), if a task is selected at the end.
    pub selection_time_s: Option<f64>,
    /// Times the selection changed after the first task was selected (a flip, or a drop back
    /// to none).
    pub selection_changes: u32,
    /// Ticks whose solve failed (or gave a non-finite torque).
    pub solver_failures: u64,
    /// Ticks that gave the safe command, for any reason.
    pub faults: u64,
    /// Ticks whose command had a joint at its torque limit.
    pub torque_limit_hits: u64,
    /// Estimator predictions rejected as non-finite or beyond the bounds' magnitudes.
    pub rejected_estimates: u32,
    /// Whether the plant diverged and the run stopped early.
    pub diverged: bool,
    /// Ticks on which the estimator's monitor fell back.
    pub fallback_ticks: u64,
    /// The reason of the first fallback (`ood`, `range`, `tracking`), if any.
    pub fallback_reason: Option<&'static str>,
}

impl Summary {
    /// The summary of `samples` over a run meant to last `duration` seconds; the counters
    /// come from the controller and the plant.
    pub(crate) fn of(
        samples: &[Sample],
        duration: f64,
        solver_failures: u64,
        faults: u64,
        rejected_estimates: u32,
        diverged: bool,
    ) -> Summary {
        let rms = |s: &mut dyn Iterator<Item = f64>| {
            let (n, sum) = s.fold((0usize, 0.0), |(n, a), e| (n + 1, a + e * e));
            if n == 0 {
                f64::NAN
            } else {
                (sum / n as f64).sqrt()
            }
        };
        let rmse = rms(&mut samples.iter().map(|s| s.error));
        let cut = duration * 2.0 / 3.0;
        let rmse_last_third = rms(&mut samples.iter().filter(|s| s.t >= cut).map(|s| s.error));
        let selected_task = samples.last().and_then(|s| s.selected_task);
        let selected_model = samples.last().and_then(|s| s.selected_model);
        let mut changes = 0;
        let mut first_selected = false;
        let mut streak_start = None;
        for w in samples.windows(2) {
            if w[1].selected_task != w[0].selected_task {
                if first_selected {
                    changes += 1;
                }
                streak_start = Some(w[1].t);
            }
            first_selected |= w[1].selected_task.is_some();
        }
        let selection_time_s = selected_task
            .map(|_| streak_start.unwrap_or_else(|| samples.first().map_or(0.0, |s| s.t)));
        Summary {
            rmse,
            rmse_last_third,
            final_error: samples.last().map_or(f64::NAN, |s| s.error),
            selected_task,
            selected_model,
            selection_time_s,
            selection_changes: changes,
            solver_failures,
            faults,
            torque_limit_hits: samples.iter().filter(|s| s.torque_limited).count() as u64,
            rejected_estimates,
            diverged,
            fallback_ticks: samples.iter().filter(|s| s.fallback.is_some()).count() as u64,
            fallback_reason: samples.iter().find_map(|s| s.fallback),
        }
    }
}

/// Everything one closed-loop run produced.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RunRecord {
    /// The task.
    pub task: TaskKind,
    /// The controller.
    pub controller: ControllerKind,
    /// The true environment's parameters.
    pub env: EnvironmentParams,
    /// The duration asked for (s); shorter in the samples if the plant diverged.
    pub duration: f64,
    /// The per-tick samples.
    pub samples: Vec<Sample>,
    /// The summary numbers.
    pub summary: Summary,
}
