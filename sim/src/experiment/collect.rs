//! Training data: every task run under every Table I variation, one row per controller tick
//! with the task errors e_x and the known environment, one CSV per task; and a manifest of the
//! task models for the trainer (`models.csv`).
//!
//! By default each variation is run once with standardMPC (what the robot does before it knows
//! the environment). A *residual* collection ([`RESIDUAL_ALPHAS`], `gmlmpc-sim collect
//! --residual`) runs each variation once per fraction α with the controller holding the partial
//! estimate `â = α a` of the true `a = [m, I, f_s]` and the true b and κ (what eq. (7) gives
//! after selection; the model's known values), α = 0 being standardMPC (λ_c = 0, b and κ
//! too): the states the estimator visits on its way to the truth. Each row is labelled with
//! the residual `r = a − â`, so a GMM_A trained on it predicts `E[r | e_x]`, which is ≈ 0 at
//! the right estimate, and eq. (8)'s integral `â̇ = g E[r | e_x]` stops there
//! ([`Update::Integral`]).
//!
//! The dataset columns are `model` (the row's index in the manifest), `variation`, `alpha`,
//! `t`, the Table I parameters `m, mu, b, kappa` (the paper's units), the environment in the
//! controller's terms of eq. (3) ([`Task::truth`]) `mass, ixx, iyy, izz, fs_x, fs_y, fs_z,
//! damping, stiffness`, the residuals [`RESIDUAL_COLUMNS`] (`r_mass … r_fs_z`, equal to
//! `mass … fs_z` at α = 0), then the e_x columns of [`E_X_NAMES`]. GMM_A is trained over the
//! e_x columns and `mass … fs_z` (the paper's `a`, in [`ParamMap::A`]'s order) or, on a
//! residual collection, `r_mass … r_fs_z`; GMM_B over the e_x columns (see
//! `models-gen train-bank`).
//!
//! [`ParamMap::A`]: gmlmpc_core::adapt::ParamMap::A
//! [`Update::Integral`]: gmlmpc_core::adapt::Update::Integral

use gmlmpc_core::adapt::{ParamMap, Params};
use gmlmpc_core::controller::E_X_NAMES;
use indicatif::ProgressBar;
use rayon::prelude::*;
use std::path::Path;

use super::ExperimentError;
use super::training::ModelSpec;
use crate::closed_loop::{ControllerKind, PlantProfile, RunConfig, run, run_known};
use crate::plant::{Engine, Environment, PlantConfig, SensorNoise};
use crate::report::series::TimeSeries;
use crate::tasks::{Robot, Task, TaskKind, Timing, TrueEnvironment};

/// The Table I columns of a dataset, after `model`, `variation`, `alpha`, `t` and before the
/// environment in the controller's terms ([`ParamMap::ALL_NAMES`]) and the residuals
/// [`RESIDUAL_COLUMNS`].
///
/// [`ParamMap::ALL_NAMES`]: gmlmpc_core::adapt::ParamMap::ALL_NAMES
pub const TABLE_I_COLUMNS: [&str; 4] = ["m", "mu", "b", "kappa"];

/// The GMM_A outputs, the paper's `a` in [`gmlmpc_core::adapt::ParamMap::A`]'s order.
pub const A_COLUMNS: [&str; 7] = ["mass", "ixx", "iyy", "izz", "fs_x", "fs_y", "fs_z"];

/// The residuals `r = a − â` of the GMM_A outputs, in [`A_COLUMNS`]' order.
pub const RESIDUAL_COLUMNS: [&str; 7] = [
    "r_mass", "r_ixx", "r_iyy", "r_izz", "r_fs_x", "r_fs_y", "r_fs_z",
];

/// The fractions α of the true `a` a residual collection's runs hold: from none (standardMPC)
/// to twice the truth, so that the residuals cover both signs around it, and an estimate that
/// overshoots is told to come back. Up to 1.25 only, an estimate past 1.25 × the truth met no
/// training state, and experiment 2's door E5 (m = 15, b = 11, κ = 14) diverged with its
/// static force at 2.5 × the friction; with 1.5 and 2.0 added it stays below standardMPC.
pub const RESIDUAL_ALPHAS: [f64; 8] = [0.0, 0.25, 0.5, 0.75, 1.0, 1.25, 1.5, 2.0];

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
    /// The fractions α of the true `a` the controller holds, one run per variation each
    /// (see the [module](self) docs); α = 0 is standardMPC. `[0.0]` (the default) is the
    /// standard collection, [`RESIDUAL_ALPHAS`] the residual one.
    pub alphas: &'static [f64],
    /// The plant's physics engine (default: the built-in plant).
    pub engine: Engine,
    /// The plant's imperfections: a profile other than [`PlantProfile::Ideal`] is drawn anew
    /// for every run (domain randomisation: run `n`'s mismatch and noise are seeded by the
    /// same Weyl sequence as its sensor noise), so that the mixtures see the spread of robots
    /// the profile describes.
    pub profile: PlantProfile,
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
            alphas: &[0.0],
            engine: Engine::Builtin,
            profile: PlantProfile::Ideal,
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
        config.engine = self.engine;
        if let Some(h) = self.horizon {
            config.horizon = h;
        }
        let seed = run_seed(self.seed, n);
        config.noise = self.noise.map(|noise| SensorNoise { seed, ..noise });
        if self.profile != PlantProfile::Ideal {
            config = self.profile.apply(config, seed);
        }
        (self.timing.unwrap_or(self.robot.timing(task)), config)
    }
}

/// Run `n`'s seed of a collection seeded by `seed`: the Weyl sequence `seed · 2⁶⁴/φ + n`.
pub fn run_seed(seed: u64, n: u64) -> u64 {
    seed.wrapping_mul(0x9E37_79B9_7F4A_7C15).wrapping_add(n)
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

/// Runs every variation of every model under every α of the settings (in parallel, one
/// progress tick per run).
pub fn collect(
    models: &[ModelSpec],
    settings: &CollectSettings,
    progress: &ProgressBar,
) -> Result<Collection, ExperimentError> {
    if settings.alphas.is_empty() || !settings.alphas.iter().all(|a| a.is_finite() && *a >= 0.0) {
        return Err(ExperimentError::InvalidSettings(
            "the collection needs fractions α, each finite and ≥ 0",
        ));
    }
    let runs: Vec<(usize, usize, f64)> = models
        .iter()
        .enumerate()
        .flat_map(|(m, spec)| {
            (0..spec.variations.len())
                .flat_map(move |v| settings.alphas.iter().map(move |&alpha| (m, v, alpha)))
        })
        .collect();
    progress.set_length(runs.len() as u64);
    let results: Vec<Result<Vec<Vec<f64>>, ExperimentError>> = runs
        .par_iter()
        .enumerate()
        .map(|(n, &(m, v, alpha))| {
            let rows = one_run(&models[m], (m, v, alpha), n as u64, settings);
            progress.inc(1);
            rows
        })
        .collect();
    let mut columns: Vec<&str> = vec!["model", "variation", "alpha", "t"];
    columns.extend(TABLE_I_COLUMNS);
    columns.extend(ParamMap::ALL_NAMES);
    columns.extend(RESIDUAL_COLUMNS);
    columns.extend(E_X_NAMES);
    let mut datasets: Vec<(TaskKind, TimeSeries)> = TaskKind::ALL
        .into_iter()
        .filter(|k| models.iter().any(|m| m.task == *k))
        .map(|k| (k, TimeSeries::new(columns.iter().copied())))
        .collect();
    for (&(m, _, _), rows) in runs.iter().zip(results) {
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

/// The estimate a residual run holds: `α a` of the truth's `a = [m, I, f_s]`, its b and κ.
pub fn held_estimate(truth: &TrueEnvironment, alpha: f64) -> TrueEnvironment {
    let p = truth.params;
    let scaled = |v: [f64; 3]| v.map(|x| alpha * x);
    TrueEnvironment {
        params: Params {
            mass: alpha * p.mass,
            inertia: scaled(p.inertia),
            static_force: scaled(p.static_force),
            ..p
        },
        static_offset: truth.static_offset,
    }
}

/// The rows of run `n`: model `m`'s variation `v` holding `α` of the truth.
fn one_run(
    spec: &ModelSpec,
    (m, v, alpha): (usize, usize, f64),
    n: u64,
    settings: &CollectSettings,
) -> Result<Vec<Vec<f64>>, ExperimentError> {
    let params = spec.variations[v];
    let (timing, config) = settings.of_run(spec.task, n);
    let task = settings.task(spec.task, params.environment(spec.task), timing)?;
    let (record, held) = if alpha == 0.0 {
        (
            run(&task, ControllerKind::Standard, &config, None)?,
            Params::ZERO,
        )
    } else {
        let held = held_estimate(task.truth(), alpha);
        (run_known(&task, &held, &config)?, held.params)
    };
    if record.summary.diverged {
        return Err(ExperimentError::Diverged(format!(
            "training run {} {params} at α = {alpha}",
            spec.name
        )));
    }
    let truth = task.truth().params;
    let (a, a_held) = (a_of(&truth), a_of(&held));
    let table_i = [params.mass, params.mu, params.damping, params.stiffness];
    let smd = [truth.damping, truth.stiffness];
    let residual: [f64; 7] = core::array::from_fn(|i| a[i] - a_held[i]);
    Ok(record
        .samples
        .iter()
        .map(|s| {
            let mut row = vec![m as f64, v as f64, alpha, s.t];
            row.extend(table_i);
            row.extend(a);
            row.extend(smd);
            row.extend(residual);
            row.extend(s.e_x);
            row
        })
        .collect())
}

/// `a = [m, I_xx, I_yy, I_zz, f_sx, f_sy, f_sz]` of `p`, [`A_COLUMNS`]' order.
fn a_of(p: &Params) -> [f64; 7] {
    let [ix, iy, iz] = p.inertia;
    let [fx, fy, fz] = p.static_force;
    [p.mass, ix, iy, iz, fx, fy, fz]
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

    /// Short runs (0.3 s, 10 nodes) of the carry task with seed 7.
    fn short(alphas: &'static [f64]) -> CollectSettings {
        CollectSettings {
            robot: Robot::MobileIiwa14,
            timing: Some(Timing {
                start: 0.05,
                motion: 0.2,
                hold: 0.05,
            }),
            horizon: Some(10),
            noise: Some(COLLECT_NOISE),
            seed: 7,
            alphas,
            engine: Engine::Builtin,
            profile: PlantProfile::Ideal,
        }
    }

    fn carry(masses: &[f64]) -> [ModelSpec; 1] {
        [ModelSpec {
            name: "carry".into(),
            task: TaskKind::Carry,
            variations: masses.iter().map(|&m| EnvParams::mass_mu(m, 0.0)).collect(),
        }]
    }

    fn bits(c: &Collection) -> Vec<u64> {
        c.datasets[0]
            .1
            .rows()
            .iter()
            .flatten()
            .map(|x| x.to_bits())
            .collect()
    }

    /// Two short training runs, twice with one seed and once with another: the same seed gives
    /// the same data bit for bit, another seed other noise.
    #[test]
    fn collection_is_deterministic_for_a_seed() {
        let models = carry(&[0.0, 3.0]);
        let settings = short(&[0.0]);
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
        assert_eq!(bits(&a), bits(&b));
        assert_ne!(bits(&a), bits(&c));
        // 0.3 s at 150 Hz, two runs; the known mass and the controller-term truth columns.
        assert_eq!(table.rows().len(), 2 * 45);
        assert_eq!(
            table.columns().len(),
            4 + TABLE_I_COLUMNS.len() + 9 + RESIDUAL_COLUMNS.len() + E_X_NAMES.len()
        );
        let mass = table.column("mass").unwrap();
        assert_eq!((mass[0], mass[89]), (0.0, 3.0));
        assert_eq!(table.column("variation").unwrap()[89], 1.0);
        // Standard MPC holds nothing: the residual is the truth.
        assert_eq!(table.column("r_mass").unwrap(), mass);
        assert!(table.column("alpha").unwrap().iter().all(|&a| a == 0.0));
        assert!(table.rows().iter().flatten().all(|x| x.is_finite()));
        assert_eq!(a.manifest[0].name, "carry");
        assert_eq!((a.manifest[0].damping, a.manifest[0].stiffness), (0.0, 0.0));
    }

    /// A residual collection of one 3 kg payload at α = 0, 1 and 1.25: deterministic, one run
    /// per α labelled with `r = (1 − α) a`, and holding the true payload (α = 1) leaves less
    /// sag than holding none.
    #[test]
    fn residual_collection_labels_what_the_held_estimate_misses() {
        let models = carry(&[3.0]);
        let settings = short(&[0.0, 1.0, 1.25]);
        let hidden = ProgressBar::hidden();
        let a = collect(&models, &settings, &hidden).unwrap();
        assert_eq!(
            bits(&a),
            bits(&collect(&models, &settings, &hidden).unwrap())
        );
        let table = &a.datasets[0].1;
        assert_eq!(table.rows().len(), 3 * 45);
        let (alpha, r_mass, r_fz, fz) = (
            table.column("alpha").unwrap(),
            table.column("r_mass").unwrap(),
            table.column("r_fs_z").unwrap(),
            table.column("fs_z").unwrap(),
        );
        for (n, want) in [(0, 0.0), (45, 1.0), (90, 1.25)] {
            assert_eq!(alpha[n], want);
            assert!(
                (r_mass[n] - (1.0 - want) * 3.0).abs() < 1e-12,
                "{}",
                r_mass[n]
            );
            assert!((r_fz[n] - (1.0 - want) * fz[n]).abs() < 1e-9);
        }
        let sag = |run: usize| -> f64 {
            let z = table.column("ee_pz").unwrap();
            z[run * 45..(run + 1) * 45].iter().map(|e| e.abs()).sum()
        };
        // Only below 0.9 of it: the short run is mostly the start's transient.
        assert!(
            sag(1) < 0.9 * sag(0),
            "held {} against none {}",
            sag(1),
            sag(0)
        );
        let bad = CollectSettings {
            alphas: &[],
            ..settings
        };
        assert!(matches!(
            collect(&models, &bad, &hidden),
            Err(ExperimentError::InvalidSettings(_))
        ));
    }
}
