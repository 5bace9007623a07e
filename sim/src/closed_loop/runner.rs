//! The closed loop: the plant at its step under zero-order hold of each command, the
//! controller once per period, one [`Sample`] per tick.

use gmlmpc_core::adapt::{
    AdaptiveControl, Bounds, Estimator, GmlMpc, Monitored, SingleGmm, Standard, TaskModel,
};
use gmlmpc_core::controller::{
    Config, Controller, E_X_LEN, ErrorColumns, Measurement, NodeReference, Reference,
};
use gmlmpc_core::gmm::baked::A_DIM;
use nalgebra::SVector;

use super::link::Link;
use super::mixtures::{GML_WINDOW, STATIC_OFFSET};
use super::{
    ACMPC_GAINS, ControllerKind, EnvironmentParams, HORIZON_CAPACITY, MixtureBank, RunConfig,
    RunError, RunRecord, Sample, Summary,
};
use crate::plant::{PlantConfig, PlantEngine, PlantError};
use crate::tasks::{NV, Task, TaskReference, TrueEnvironment};

/// States of the robot.
const NX: usize = 2 * NV;
/// Stack of the run's thread: the controller (about 36 kB a node of its capacity,
/// [`HORIZON_CAPACITY`]) is built on it before it is boxed.
const STACK_BYTES: usize = 256 << 20;

/// The task's reference as the controller samples it; a reference that cannot be formed is
/// NaN, which the tick turns into the safe command.
impl Reference<NV> for TaskReference<NV> {
    fn at(&self, t: f64) -> NodeReference<NV> {
        match self.sample(t) {
            Ok(r) => NodeReference {
                q: r.joints.q,
                v: r.joints.v,
                ee: r.ee,
            },
            Err(_) => NodeReference {
                q: SVector::repeat(f64::NAN),
                v: SVector::repeat(f64::NAN),
                ee: gmlmpc_core::contact::FrameReference::at_rest(
                    gmlmpc_core::spatial::Se3::IDENTITY,
                ),
            },
        }
    }
}

/// Runs `task` in closed loop with the `kind` controller for the task's duration.
/// `mixtures` are needed by [`ControllerKind::Lgmm`] and [`ControllerKind::Gml`] (see
/// [`MixtureBank::baked`]). Deterministic: the same inputs (and noise seed) give the same
/// record.
///
/// The loop, once per controller period: measure (with the configured noise), score the
/// task's error on the true state, tick the controller, hold its torque for the period on the
/// plant (clamped to the effort limits there too). A plant that diverges ends the run early
/// with [`Summary::diverged`] set.
pub fn run(
    task: &Task,
    kind: ControllerKind,
    config: &RunConfig,
    mixtures: Option<&MixtureBank<'_>>,
) -> Result<RunRecord, RunError> {
    run_with_mixtures(task, kind, config, mixtures)
}

/// [`run`] with a bank of any task models over any `EX` columns (e.g. mixtures built at run
/// time).
pub fn run_with_mixtures<M: TaskModel<EX, A_DIM> + Sync, const EX: usize>(
    task: &Task,
    kind: ControllerKind,
    config: &RunConfig,
    mixtures: Option<&MixtureBank<'_, M, EX>>,
) -> Result<RunRecord, RunError> {
    run_inner(task, kind, config, mixtures, None)
}

/// [`run`] with the MPC given the fixed environment `known` instead of the truth, recorded as
/// [`ControllerKind::Oracle`]: the controller holding an estimate that is not the truth (the
/// residual training runs of [`collect`](crate::experiment::collect)).
pub fn run_known(
    task: &Task,
    known: &TrueEnvironment,
    config: &RunConfig,
) -> Result<RunRecord, RunError> {
    run_inner(
        task,
        ControllerKind::Oracle,
        config,
        None::<&MixtureBank<'_>>,
        Some(known),
    )
}

/// The run on a thread with a large stack (the controller of [`HORIZON_CAPACITY`] nodes is
/// built on it before it is boxed); `known` replaces the oracle's truth.
fn run_inner<M: TaskModel<EX, A_DIM> + Sync, const EX: usize>(
    task: &Task,
    kind: ControllerKind,
    config: &RunConfig,
    mixtures: Option<&MixtureBank<'_, M, EX>>,
    known: Option<&TrueEnvironment>,
) -> Result<RunRecord, RunError> {
    config.validate()?;
    std::thread::scope(|s| {
        std::thread::Builder::new()
            .stack_size(STACK_BYTES)
            .spawn_scoped(s, || with_estimator(task, kind, config, mixtures, known))
            .map_err(|e| RunError::Thread(e.to_string()))?
            .join()
            .map_err(|_| RunError::Thread("the run panicked".into()))?
    })
}

/// The estimator of `kind` (the oracle holding `known` when given, else the truth) and the
/// run with it.
fn with_estimator<M: TaskModel<EX, A_DIM>, const EX: usize>(
    task: &Task,
    kind: ControllerKind,
    config: &RunConfig,
    mixtures: Option<&MixtureBank<'_, M, EX>>,
    known: Option<&TrueEnvironment>,
) -> Result<RunRecord, RunError> {
    let all = ErrorColumns::<E_X_LEN>::ALL;
    let bounds = Bounds::DEFAULT;
    let bank = || mixtures.ok_or(RunError::NoMixtures(kind.name()));
    match kind {
        ControllerKind::Standard => simulate::<_, E_X_LEN>(task, kind, config, all, Standard, 0),
        ControllerKind::Acmpc => {
            let e = AdaptiveControl::new(ACMPC_GAINS, bounds, STATIC_OFFSET)
                .map_err(RunError::Estimator)?;
            simulate::<_, E_X_LEN>(task, kind, config, all, e, 0)
        }
        ControllerKind::Oracle => {
            let e = known
                .unwrap_or(task.truth())
                .estimator()
                .map_err(RunError::Estimator)?;
            simulate::<_, E_X_LEN>(task, kind, config, all, e, 0)
        }
        ControllerKind::Lgmm => {
            let b = bank()?;
            let single = b.single.ok_or(RunError::NoMixtures(kind.name()))?;
            let g = &b.gml;
            let e = SingleGmm::new(single, g.map, g.bounds, b.single_update, g.static_offset)
                .map_err(RunError::Estimator)?;
            simulate::<_, EX>(task, kind, config, b.columns, e, 0)
        }
        ControllerKind::Gml => {
            let b = bank()?;
            let e = GmlMpc::<_, EX, A_DIM, GML_WINDOW>::new(b.tasks, b.gml)
                .map_err(RunError::Estimator)?;
            let n = b.tasks.len();
            match b.monitor {
                Some(m) => {
                    let e = Monitored::new(e, m).map_err(RunError::Estimator)?;
                    simulate::<_, EX>(task, kind, config, b.columns, e, n)
                }
                None => simulate::<_, EX>(task, kind, config, b.columns, e, n),
            }
        }
    }
}

/// The closed loop with estimator `estimator` observing `columns`; `bank` is the number of
/// task weights to record.
fn simulate<E: Estimator<EX>, const EX: usize>(
    task: &Task,
    kind: ControllerKind,
    config: &RunConfig,
    columns: ErrorColumns<EX>,
    estimator: E,
    bank: usize,
) -> Result<RunRecord, RunError> {
    let model = task.robot().model();
    let ee = model
        .frame_index("ee")
        .ok_or(RunError::InvalidConfig("the robot has no `ee` frame"))?;
    let limits = Config::<NV, EX>::effort_limits(model);
    let controller_config = config.controller_config(model, columns);
    let mut controller = Box::new(
        Controller::<E, NV, NX, EX, HORIZON_CAPACITY>::new(model, ee, controller_config, estimator)
            .map_err(RunError::Controller)?,
    );
    let plant_config = PlantConfig {
        dt: config.plant_dt,
        control_period: config.period,
        noise: config.noise,
        friction: config.friction,
        mismatch: config.mismatch,
        ..*task.plant_config()
    };
    let mut plant = config.engine.plant(
        model,
        *task.environment(),
        task.initial_state(),
        plant_config,
    )?;
    let duration = task.duration();
    let ticks = (duration / config.period).round() as usize;
    if ticks < 3 {
        return Err(RunError::InvalidConfig(
            "the run must last at least three controller periods",
        ));
    }
    let at_limit = |tau: &SVector<f64, NV>| {
        tau.iter()
            .zip(limits.lower.iter().zip(limits.upper.iter()))
            .any(|(t, (lo, hi))| *t <= lo * (1.0 - 1e-9) || *t >= hi * (1.0 - 1e-9))
    };
    let mut samples = Vec::with_capacity(ticks);
    let mut diverged = false;
    let (n, h) = config.substeps();
    let mut link = (!config.link.is_transparent()).then(|| {
        let first = plant.measure();
        Link::new(config.link, model, h, n, &first, &SVector::zeros())
    });
    for _ in 0..ticks {
        let y = match &link {
            Some(link) => link.measurement(),
            None => plant.measure(),
        };
        let measurement = Measurement {
            q: y.q,
            v: y.v,
            t: y.time,
        };
        let error = task.error(&*plant)?;
        let command = controller.step(&measurement, task.reference());
        samples.push(Sample::new(
            plant.time(),
            error,
            command.tau.into(),
            at_limit(&command.tau),
            &command.status,
            bank,
        ));
        let held = match &mut link {
            Some(link) => hold_through(link, &mut *plant, &command.tau, n, h),
            None => plant.step(&command.tau, config.period),
        };
        match held {
            Ok(()) => {}
            Err(PlantError::Diverged { .. }) => {
                diverged = true;
                break;
            }
            Err(e) => return Err(e.into()),
        }
    }
    let counters = controller.counters();
    let summary = Summary::of(
        &samples,
        duration,
        counters.solver_failures,
        counters.faults,
        counters.rejected_estimates,
        diverged,
    );
    Ok(RunRecord {
        task: task.kind(),
        controller: kind,
        env: EnvironmentParams::from(task.environment()),
        duration,
        samples,
        summary,
    })
}

/// One controller period of `n` substeps of `h` through the link: the command enters it, the
/// drives apply their torque for each substep, the encoders sample after each.
fn hold_through<const NV_: usize>(
    link: &mut Link<NV_>,
    plant: &mut dyn PlantEngine<NV_>,
    tau: &SVector<f64, NV_>,
    n: usize,
    h: f64,
) -> Result<(), PlantError> {
    link.command(tau);
    for _ in 0..n {
        let torque = link.torque();
        plant.step(&torque, h)?;
        link.sample(&plant.measure());
    }
    Ok(())
}
