//! The runs of experiments 1 and 2: every environment with all four controllers, in parallel,
//! each controller given the trained models [`bank`] and [`single`] name for its experiment
//! and task: gmL-MPC the task models, lgmmMPC the all-task mixture in experiment 1 and the one
//! trained on the respective task only in experiment 2.

use gmlmpc_core::adapt::{Prediction, Switch, Update, task_of};
use gmlmpc_core::gmm::baked::{self, TaskModels};
use indicatif::ProgressBar;
use rayon::prelude::*;

use super::tables::{EXP1, TABLE_II_DOOR, TABLE_II_PUSH, TestEnvironment};
use super::training::{bank, models, single};
use super::{Experiment, ExperimentError};
use crate::closed_loop::{ControllerKind, MixtureBank, PlantProfile, RunConfig, RunRecord, run};
use crate::plant::Engine;
use crate::report::summary::RunSummary;
use crate::tasks::{Task, TaskKind, Timing};

/// The four controllers the paper compares, in its order.
pub const CONTROLLERS: [ControllerKind; 4] = [
    ControllerKind::Standard,
    ControllerKind::Acmpc,
    ControllerKind::Lgmm,
    ControllerKind::Gml,
];

/// One run of an experiment.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RunSpec {
    /// The experiment.
    pub experiment: Experiment,
    /// The environment (and task).
    pub env: TestEnvironment,
    /// The controller.
    pub controller: ControllerKind,
    /// The seed of the run's plant-profile draws (mismatch, noise).
    pub seed: u64,
}

impl RunSpec {
    /// The run's file stem, e.g. `exp2_door_E3_gml` (seed 0) or `exp2_door_E3_gml_s2`.
    pub fn stem(&self) -> String {
        let seed = if self.seed == 0 {
            String::new()
        } else {
            format!("_s{}", self.seed)
        };
        format!(
            "{}_{}_{}_{}{seed}",
            self.experiment.name(),
            self.env.task,
            self.env.name,
            self.controller
        )
    }
}

/// Every run of `experiment`: its environments (experiment 1's three, or Table II's push then
/// door rows), each with the four controllers, once per seed `0..seeds`.
pub fn runs(experiment: Experiment, seeds: u64) -> Vec<RunSpec> {
    let envs: Vec<TestEnvironment> = match experiment {
        Experiment::Exp1 => EXP1.to_vec(),
        Experiment::Exp2 => TABLE_II_PUSH
            .iter()
            .chain(&TABLE_II_DOOR)
            .copied()
            .collect(),
    };
    (0..seeds)
        .flat_map(|seed| {
            envs.iter().flat_map(move |&env| {
                CONTROLLERS.map(|controller| RunSpec {
                    experiment,
                    env,
                    controller,
                    seed,
                })
            })
        })
        .collect()
}

/// The settings every run of an experiment shares.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ExperimentSettings {
    /// The reference's timing; `None` (the default): each task's own ([`Timing::for_task`]).
    pub timing: Option<Timing>,
    /// The MPC's horizon; `None` (the default): [`RunConfig::for_task`]'s. Measurements are
    /// exact (the paper's simulation).
    pub horizon: Option<usize>,
    /// The eq. (8) law of gmL-MPC; `None` (the default): the baked bank's profile's
    /// (`profile.gml.update` of `models/gmm/mobile_iiwa14/bank.toml`: the integral, its GMM_A
    /// predict residuals).
    pub update: Option<Update>,
    /// The eq. (8) law of lgmmMPC; `None` (the default): the profile's `single_update`.
    pub single_update: Option<Update>,
    /// Whether gmL-MPC selects tasks or models ([`Selection::by_task`]); `None` (the
    /// default): the profile's (tasks on the mobile iiwa14).
    ///
    /// [`Selection::by_task`]: gmlmpc_core::adapt::Selection::by_task
    pub select_by_task: Option<bool>,
    /// Whether gmL-MPC holds a selected task ([`Switch::NEVER`]) or lets another task that
    /// passes the commit test take over ([`Selection::switch_as_commit`]); `None` (the
    /// default): the configured switch.
    ///
    /// [`Switch::NEVER`]: gmlmpc_core::adapt::Switch::NEVER
    /// [`Selection::switch_as_commit`]: gmlmpc_core::adapt::Selection::switch_as_commit
    pub hold_selection: Option<bool>,
    /// Where gmL-MPC's eq. (8) reads `E[a | e_x]` ([`Prediction`]); `None` (the default): the
    /// configured one.
    ///
    /// [`Prediction`]: gmlmpc_core::adapt::Prediction
    pub prediction: Option<Prediction>,
    /// The plant's imperfections ([`PlantProfile::Ideal`] by default).
    pub profile: PlantProfile,
    /// Whether gmL-MPC runs under its monitor; `None` (the default): the bank's setting.
    pub monitor: Option<bool>,
    /// The plant's physics engine (default: the built-in plant).
    pub engine: Engine,
    /// A task whose models gmL-MPC's banks leave out (`None`, the default: the banks of
    /// [`bank`]): its runs ask gmL-MPC for a task it has no model of (lgmmMPC's single
    /// mixture is kept).
    pub without: Option<TaskKind>,
}

impl Default for ExperimentSettings {
    fn default() -> Self {
        ExperimentSettings {
            timing: None,
            horizon: None,
            update: None,
            single_update: None,
            select_by_task: None,
            hold_selection: None,
            prediction: None,
            profile: PlantProfile::Ideal,
            monitor: None,
            engine: Engine::Builtin,
            without: None,
        }
    }
}

/// A finished run: what was asked, the names of the task models its controller had, and the
/// record.
#[derive(Clone, Debug)]
pub struct Outcome {
    /// The run.
    pub spec: RunSpec,
    /// The plant's physics engine.
    pub engine: Engine,
    /// The names of the bank's task models, in the order of the record's task weights.
    pub bank: Vec<String>,
    /// The closed-loop record.
    pub record: RunRecord,
    /// The plant profile it ran under.
    pub plant: PlantProfile,
}

impl Outcome {
    /// The run's line of `summary.json`.
    pub fn summary(&self) -> RunSummary {
        let s = &self.record.summary;
        RunSummary {
            experiment: self.spec.experiment,
            engine: self.engine,
            task: self.spec.env.task,
            env_name: self.spec.env.name.to_string(),
            env: self.spec.env.params,
            controller: self.spec.controller,
            plant: self.plant,
            seed: self.spec.seed,
            rmse: s.rmse,
            rmse_last_third: s.rmse_last_third,
            fallback_ticks: s.fallback_ticks,
            fallback_reason: s.fallback_reason.map(str::to_string),
            selected_task: s
                .selected_task
                .and_then(|i| self.bank.get(i))
                .map(|name| task_of(name).to_string()),
            selected_model: s.selected_model.and_then(|i| self.bank.get(i).cloned()),
            selection_time_s: s.selection_time_s,
            selection_changes: s.selection_changes,
            solver_failures: s.solver_failures,
            torque_limit_hits: s.torque_limit_hits,
            diverged: s.diverged,
        }
    }
}

/// The baked task models named `names`, in that order; an error names a missing one.
pub fn baked_models(names: &[String]) -> Result<Vec<TaskModels>, ExperimentError> {
    names
        .iter()
        .map(|name| {
            baked::mobile_iiwa14::TASKS
                .iter()
                .find(|m| m.task == name)
                .copied()
                .ok_or_else(|| {
                    ExperimentError::Models(format!(
                        "the task model `{name}` is not baked into this build \
                         (run scripts/train-models, then rebuild)"
                    ))
                })
        })
        .collect()
}

/// Makes the runs `specs` in parallel (one progress tick per run), in their order.
pub fn execute(
    specs: &[RunSpec],
    settings: &ExperimentSettings,
    progress: &ProgressBar,
) -> Result<Vec<Outcome>, ExperimentError> {
    progress.set_length(specs.len() as u64);
    specs
        .par_iter()
        .map(|spec| {
            let outcome = execute_one(spec, settings);
            progress.inc(1);
            outcome
        })
        .collect()
}

fn execute_one(spec: &RunSpec, settings: &ExperimentSettings) -> Result<Outcome, ExperimentError> {
    let kind = spec.env.task;
    let timing = settings.timing.unwrap_or(Timing::for_task(kind));
    let mut config = settings.profile.apply(RunConfig::for_task(kind), spec.seed);
    config.engine = settings.engine;
    if let Some(h) = settings.horizon {
        config.horizon = h;
    }
    let task = Task::new(kind, spec.env.params.environment(kind), timing)?;
    let mut names = bank(spec.experiment, spec.env.task);
    if let Some(without) = settings.without {
        let specs = models();
        names.retain(|n| specs.iter().any(|m| &m.name == n && m.task != without));
        if names.is_empty() {
            return Err(ExperimentError::InvalidSettings(
                "the bank without that task has no model left",
            ));
        }
    }
    let (record, names) = if spec.controller.needs_mixtures() {
        let base = MixtureBank::baked_full_layout().ok_or_else(|| {
            ExperimentError::Models(
                "no mixtures over the full e_x layout are baked into this build \
                 (run scripts/train-models, then rebuild)"
                    .into(),
            )
        })?;
        let models = baked_models(&names)?;
        let single_name = single(spec.experiment, spec.env.task);
        let single = baked::mobile_iiwa14::SINGLES
            .iter()
            .find(|s| s.task == single_name)
            .ok_or_else(|| {
                ExperimentError::Models(format!(
                    "the single mixture `{single_name}` is not baked into this build \
                     (run scripts/train-models, then rebuild)"
                ))
            })?;
        let mut mixtures = MixtureBank {
            tasks: &models,
            single: Some(single.regression),
            ..base
        };
        if let Some(update) = settings.update {
            mixtures.gml.update = update;
        }
        if let Some(update) = settings.single_update {
            mixtures.single_update = update;
        }
        if let Some(by_task) = settings.select_by_task {
            mixtures.gml.selection.by_task = by_task;
        }
        if let Some(hold) = settings.hold_selection {
            let selection = mixtures.gml.selection;
            mixtures.gml.selection.switch = match hold {
                true => Switch::NEVER,
                false => selection.switch_as_commit(),
            };
        }
        if let Some(prediction) = settings.prediction {
            mixtures.gml.prediction = prediction;
        }
        if settings.monitor == Some(false) {
            mixtures.monitor = None;
        }
        let record = run(&task, spec.controller, &config, Some(&mixtures))?;
        (record, names)
    } else {
        (run(&task, spec.controller, &config, None)?, Vec::new())
    };
    Ok(Outcome {
        spec: *spec,
        engine: settings.engine,
        bank: names,
        record,
        plant: settings.profile,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tasks::TaskKind;

    #[test]
    fn experiments_run_every_environment_with_the_four_controllers() {
        let exp1 = runs(Experiment::Exp1, 1);
        assert_eq!(exp1.len(), 3 * 4);
        assert_eq!(exp1[0].stem(), "exp1_carry_carry_standard");
        let exp2 = runs(Experiment::Exp2, 1);
        assert_eq!(exp2.len(), 10 * 4);
        assert_eq!(
            exp2.iter().filter(|r| r.env.task == TaskKind::Door).count(),
            20
        );
        assert_eq!(exp2[39].stem(), "exp2_door_E5_gml");
    }
}
