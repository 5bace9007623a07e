//! Training data: every task run under every Table I variation with standardMPC (what the robot
//! does before it knows the environment), one row per controller tick with the task errors
//! e_x and the known environment, one CSV per task; and a manifest of the task models for the
//! trainer (`models.csv`).
//!
//! The dataset columns are `model` (the row's index in the manifest), `variation`, `t`, the
//! Table I parameters `m, mu, b, kappa` (the paper's units), the environment in the
//! controller's terms of eq. (3) ([`Task::truth`]) `mass, ixx, iyy, izz, fs_x, fs_y, fs_z,
//! damping, stiffness`, then the e_x columns of [`E_X_NAMES`]. GMM_A is trained over the e_x
//! columns and `mass … fs_z` (the paper's `a`, in [`ParamMap::A`]'s order), GMM_B over the
//! e_x columns (see `scripts/train-models`).
//!
//! [`ParamMap::A`]: gmlmpc_core::adapt::ParamMap::A

use gmlmpc_core::controller::E_X_NAMES;
use indicatif::ProgressBar;
use rayon::prelude::*;
use std::path::Path;

use super::ExperimentError;
use super::training::ModelSpec;
use crate::closed_loop::{ControllerKind, RunConfig, run};
use crate::plant::{Environment, PlantConfig, SensorNoise};
use crate::report::series::TimeSeries;
use crate::tasks::{Robot, Task, TaskKind, Timing};

/// The parameter columns of a dataset, after `model`, `variation`, `t` and before e_x.
pub const PARAM_COLUMNS: [&str; 13] = [
    "m",
    "mu",
    "b",
    "kappa",
    "mass",
    "ixx",
    "iyy",
    "izz",
    "fs_x",
    "fs_y",
    "fs_z",
    "damping",
    "stiffness",
];

/// The GMM_A outputs, the paper's `a` in [`gmlmpc_core::adapt::ParamMap::A`]'s order.
pub const A_COLUMNS: [&str; 7] = ["mass", "ixx", "iyy", "izz", "fs_x", "fs_y", "fs_z"];

/// How the training runs are made.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CollectSettings {
    /// The robot the tasks run on (its postures, timing and closed-loop settings,
    /// [`RunConfig::for_robot`]).
    pub robot: Robot,
    /// The reference's timing of every run; `None`: each task's own on the robot
    /// ([`Robot::timing`]).
    pub timing: Option<Timing>,
    /// The MPC's horizon; `None`: [`RunConfig::for_robot`]'s.
    pub horizon: Option<usize>,
    /// The sensor noise (its seed is replaced per run).
    pub noise: Option<SensorNoise>,
    /// Seed of the sensor noise; run `n` uses `seed · 2⁶⁴/φ + n` (Weyl sequence).
    pub seed: u64,
}

impl CollectSettings {
    /// The experiments' timing and closed loop of each task, with the sensor noise
    /// [`COLLECT_NOISE`].
    pub fn new(seed: u64) -> Self {
        CollectSettings {
            robot: Robot::MobileIiwa14,
            timing: None,
            horizon: None,
            noise: Some(COLLECT_NOISE),
            seed,
        }
    }

    /// The task `kind` on the settings' robot.
    fn task(
        &self,
        kind: TaskKind,
        environment: Environment,
        timing: Timing,
    ) -> Result<Task, ExperimentError> {
        Ok(Task::on_robot(
            self.robot,
            kind,
            environment,
            timing,
            PlantConfig::default(),
        )?)
    }

    /// The timing and closed-loop settings of run `n` of `task`.
    fn of_run(&self, task: TaskKind, n: u64) -> (Timing, RunConfig) {
        let mut config = RunConfig::for_robot(self.robot, task);
        if let Some(h) = self.horizon {
            config.horizon = h;
        }
        config.noise = self.noise.map(|noise| SensorNoise {
            seed: self
                .seed
                .wrapping_mul(0x9E37_79B9_7F4A_7C15)
                .wrapping_add(n),
            ..noise
        });
        (self.timing.unwrap_or(self.robot.timing(task)), config)
    }
}

/// The sensor noise of the training runs: 10 µrad and 0.1 mrad/s (standard deviations), which
/// spreads the training errors a little around each run's trajectory.
pub const COLLECT_NOISE: SensorNoise = SensorNoise {
    q_std: 1.0e-5,
    v_std: 1.0e-4,
    q_resolution: 0.0,
    v_resolution: 0.0,
    seed: 0,
};

/// One task model of the manifest: what the trainer needs beyond the dataset.
#[derive(Clone, Debug, PartialEq)]
pub struct ManifestEntry {
    /// The model's name.
    pub name: String,
    /// Its task (the dataset file is `<task>.csv`).
    pub task: TaskKind,
    /// Its known damping and stiffness in the controller's terms (eq. 7).
    pub damping: f64,
    /// See `damping`.
    pub stiffness: f64,
}

/// The collected data: one table per task that has models, and the manifest.
#[derive(Clone, Debug, PartialEq)]
pub struct Collection {
    /// `(task, dataset)`, in the order of [`TaskKind::ALL`].
    pub datasets: Vec<(TaskKind, TimeSeries)>,
    /// The task models; a dataset row's `model` is an index into this.
    pub manifest: Vec<ManifestEntry>,
}

/// Runs every variation of every model (in parallel, one progress tick per run).
pub fn collect(
    models: &[ModelSpec],
    settings: &CollectSettings,
    progress: &ProgressBar,
) -> Result<Collection, ExperimentError> {
    let runs: Vec<(usize, usize)> = models
        .iter()
        .enumerate()
        .flat_map(|(m, spec)| (0..spec.variations.len()).map(move |v| (m, v)))
        .collect();
    progress.set_length(runs.len() as u64);
    let results: Vec<Result<Vec<Vec<f64>>, ExperimentError>> = runs
        .par_iter()
        .enumerate()
        .map(|(n, &(m, v))| {
            let rows = one_run(&models[m], m, v, n as u64, settings);
            progress.inc(1);
            rows
        })
        .collect();
    let mut columns: Vec<&str> = vec!["model", "variation", "t"];
    columns.extend(PARAM_COLUMNS);
    columns.extend(E_X_NAMES);
    let mut datasets: Vec<(TaskKind, TimeSeries)> = TaskKind::ALL
        .into_iter()
        .filter(|k| models.iter().any(|m| m.task == *k))
        .map(|k| (k, TimeSeries::new(columns.iter().copied())))
        .collect();
    for (&(m, _), rows) in runs.iter().zip(results) {
        let table = datasets
            .iter_mut()
            .find(|(k, _)| *k == models[m].task)
            .map(|(_, t)| t)
            .ok_or(ExperimentError::Internal("a model's task has no dataset"))?;
        for row in rows? {
            table.push(&row)?;
        }
    }
    let manifest = models
        .iter()
        .map(|spec| {
            let first = spec
                .variations
                .first()
                .ok_or(ExperimentError::Internal("a model without variations"))?;
            let (timing, _) = settings.of_run(spec.task, 0);
            let task = settings.task(spec.task, first.environment(spec.task), timing)?;
            let p = task.truth().params;
            Ok(ManifestEntry {
                name: spec.name.clone(),
                task: spec.task,
                damping: p.damping,
                stiffness: p.stiffness,
            })
        })
        .collect::<Result<_, ExperimentError>>()?;
    Ok(Collection { datasets, manifest })
}

/// The rows of run `n`: model `m`'s variation `v`.
fn one_run(
    spec: &ModelSpec,
    m: usize,
    v: usize,
    n: u64,
    settings: &CollectSettings,
) -> Result<Vec<Vec<f64>>, ExperimentError> {
    let params = spec.variations[v];
    let (timing, config) = settings.of_run(spec.task, n);
    let task = settings.task(spec.task, params.environment(spec.task), timing)?;
    let record = run(&task, ControllerKind::Standard, &config, None)?;
    if record.summary.diverged {
        return Err(ExperimentError::Diverged(format!(
            "training run {} {params}",
            spec.name
        )));
    }
    let truth = task.truth().params;
    let known = [
        params.mass,
        params.mu,
        params.damping,
        params.stiffness,
        truth.mass,
        truth.inertia[0],
        truth.inertia[1],
        truth.inertia[2],
        truth.static_force[0],
        truth.static_force[1],
        truth.static_force[2],
        truth.damping,
        truth.stiffness,
    ];
    Ok(record
        .samples
        .iter()
        .map(|s| {
            let mut row = vec![m as f64, v as f64, s.t];
            row.extend(known);
            row.extend(s.e_x);
            row
        })
        .collect())
}

impl Collection {
    /// Writes `<task>.csv` per dataset and `models.csv` (columns `name, task, model, damping,
    /// stiffness`) into `dir`, creating it.
    pub fn write(&self, dir: &Path) -> Result<(), ExperimentError> {
        super::create_dir(dir)?;
        for (task, table) in &self.datasets {
            table.save(&dir.join(format!("{task}.csv")))?;
        }
        let mut manifest = String::from("name,task,model,damping,stiffness\n");
        for (n, e) in self.manifest.iter().enumerate() {
            manifest += &format!("{},{},{n},{},{}\n", e.name, e.task, e.damping, e.stiffness);
        }
        let path = dir.join("models.csv");
        std::fs::write(&path, manifest).map_err(|source| ExperimentError::Io { path, source })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::experiment::tables::EnvParams;

    /// Two short training runs, twice with one seed and once with another: the same seed gives
    /// the same data bit for bit, another seed other noise.
    #[test]
    fn collection_is_deterministic_for_a_seed() {
        let models = [ModelSpec {
            name: "carry".into(),
            task: TaskKind::Carry,
            variations: vec![EnvParams::mass_mu(0.0, 0.0), EnvParams::mass_mu(3.0, 0.0)],
        }];
        let settings = CollectSettings {
            robot: Robot::MobileIiwa14,
            timing: Some(Timing {
                start: 0.05,
                motion: 0.2,
                hold: 0.05,
            }),
            horizon: Some(10),
            noise: Some(COLLECT_NOISE),
            seed: 7,
        };
        let hidden = ProgressBar::hidden();
        let a = collect(&models, &settings, &hidden).unwrap();
        let b = collect(&models, &settings, &hidden).unwrap();
        let c = collect(
            &models,
            &CollectSettings {
                seed: 8,
                ..settings
            },
            &hidden,
        )
        .unwrap();
        assert_eq!(a.datasets.len(), 1);
        let table = &a.datasets[0].1;
        let bits = |c: &Collection| {
            c.datasets[0]
                .1
                .rows()
                .iter()
                .flatten()
                .map(|x| x.to_bits())
                .collect::<Vec<_>>()
        };
        assert_eq!(bits(&a), bits(&b));
        assert_ne!(bits(&a), bits(&c));
        // 0.3 s at 150 Hz, two runs; the known mass and the controller-term truth columns.
        assert_eq!(table.rows().len(), 2 * 45);
        assert_eq!(
            table.columns().len(),
            3 + PARAM_COLUMNS.len() + E_X_NAMES.len()
        );
        let mass = table.column("mass").unwrap();
        assert_eq!((mass[0], mass[89]), (0.0, 3.0));
        assert_eq!(table.column("variation").unwrap()[89], 1.0);
        assert!(table.rows().iter().flatten().all(|x| x.is_finite()));
        assert_eq!(a.manifest[0].name, "carry");
        assert_eq!((a.manifest[0].damping, a.manifest[0].stiffness), (0.0, 0.0));
    }
}
