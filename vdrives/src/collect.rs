//! Training runs over the in-process bus: standard MPC at a bank's profile, following a task's
//! reference against the virtual drives, every tick recorded (`gmlmpc run --record`'s
//! [`Recorder`]) and labelled with the task model it trains and the environment's true
//! parameters. These recordings are what `models-gen train-bank --recordings` trains a bank
//! on, so that the bank's mixtures are over the errors of the path the robot runs: its drives'
//! modes and resolutions, the base's admittance, the bus's timing.

use std::path::Path;
use std::sync::atomic::AtomicBool;

use gmlmpc_adapter_linux::config::{Config, ControllerConfig, EX, MpcConfig, NV};
use gmlmpc_adapter_linux::controller::CycleController;
use gmlmpc_adapter_linux::mpc::{Mpc, Source};
use gmlmpc_adapter_linux::record::{Labels, Recorder};
use gmlmpc_adapter_linux::reference::Waypoints;
use gmlmpc_adapter_linux::run::{Report, run};
use gmlmpc_codegen::bank_toml::{Profile, Recipe, TaskSource};
use gmlmpc_core::gmm::baked::BankProfile;
use gmlmpc_sim::closed_loop::{PlantProfile, RunConfig};
use gmlmpc_sim::experiment::collect::run_seed;
use gmlmpc_sim::plant::{Environment, PlantConfig};
use gmlmpc_sim::tasks::{PANDA_TIMING, TaskKind};

use crate::panda_task;
use crate::rig::Rig;

/// Stack of a thread that builds a controller (on the stack, before it is boxed).
pub const CONTROLLER_STACK_BYTES: usize = 64 << 20;

/// Runs `f` on a thread with room to build a controller.
///
/// # Panics
/// When `f` panics.
pub fn on_controller_stack<T: Send + 'static>(f: impl FnOnce() -> T + Send + 'static) -> T {
    std::thread::Builder::new()
        .stack_size(CONTROLLER_STACK_BYTES)
        .spawn(f)
        .expect("a controller thread")
        .join()
        .expect("the controller thread")
}

/// One training run: a task in an environment on a plant, recorded as rows of `model`.
#[derive(Clone, Debug)]
pub struct Episode {
    /// The task (its reference's shape and the dataset's name).
    pub kind: TaskKind,
    /// The task model its rows train (e.g. `carry`, `pull_mu0.05`).
    pub model: String,
    /// The environment the drives' plant holds.
    pub environment: Environment,
    /// The plant's physics (friction, inertial mismatch; the period is the configuration's).
    pub plant: PlantConfig,
}

/// The episodes of a bank's `recipe` under the plant profile `plant`: `recipe.draws` per mass
/// of each of its listed task models (`carry` holds a payload of that mass, `push` pulls a cart of it on
/// the model's floor), episode `n`'s friction and inertial mismatch drawn from `seed` as
/// `gmlmpc-sim collect` draws run `n`'s (domain randomisation). `Err` for a recipe of Table I
/// (the iiwa14's tasks, which have no bus here) or an unknown task.
pub fn episodes(recipe: &Recipe, plant: PlantProfile, seed: u64) -> Result<Vec<Episode>, String> {
    if recipe.tasks != TaskSource::Listed {
        return Err("the recipe's tasks are Table I's; the bus collects listed tasks".into());
    }
    let mut episodes = Vec::new();
    for _ in 0..recipe.draws {
        for spec in &recipe.task {
            let kind: TaskKind = spec.task.parse()?;
            for &mass in &spec.masses {
                let environment = match kind {
                    TaskKind::Carry => Environment::Payload { mass },
                    TaskKind::Push => Environment::Cube { mass, mu: spec.mu },
                    TaskKind::Door => return Err(format!("{}: the bus has no door", spec.name)),
                };
                episodes.push(Episode {
                    kind,
                    model: spec.name.clone(),
                    environment,
                    plant: plant_draw(plant, run_seed(seed, episodes.len() as u64)),
                });
            }
        }
    }
    Ok(episodes)
}

/// The drives' plant of `profile` drawn from `seed`: its joint friction and inertial mismatch.
/// The bus itself brings the rest of a real link (the drives' encoder and torque resolutions,
/// their modes, the admittance of the base, the loop's timing).
pub fn plant_draw(profile: PlantProfile, seed: u64) -> PlantConfig {
    let drawn = profile.apply(RunConfig::default(), seed);
    PlantConfig {
        friction: drawn.friction,
        mismatch: drawn.mismatch,
        ..PlantConfig::default()
    }
}

/// The timing a bank's mixtures are trained at and must be run at: its profile's rate, horizon
/// and node step (`[profile]` of its `bank.toml`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BankTiming {
    /// Control rate (Hz).
    pub rate_hz: f64,
    /// Running nodes.
    pub horizon: usize,
    /// Node step (s).
    pub node_dt: f64,
}

impl<const EX: usize, const A: usize> From<&BankProfile<EX, A>> for BankTiming {
    fn from(p: &BankProfile<EX, A>) -> Self {
        BankTiming {
            rate_hz: p.rate_hz,
            horizon: p.horizon,
            node_dt: p.node_dt,
        }
    }
}

impl From<&Profile> for BankTiming {
    fn from(p: &Profile) -> Self {
        BankTiming {
            rate_hz: p.rate_hz,
            horizon: p.horizon,
            node_dt: p.node_dt,
        }
    }
}

/// `gml`'s configuration with standard MPC at the horizon and node step of a bank's `timing`:
/// the controller whose errors the bank's mixtures are trained on. Its e_x columns are the
/// first six (a recording writes every column). `Err` when `gml` is not gmL-MPC's or runs at
/// another rate than the bank's.
pub fn standard_for_bank(gml: &Config, timing: BankTiming) -> Result<Config, String> {
    let ControllerConfig::Gml(m) = &gml.controller else {
        return Err("the configuration's controller is not kind = \"gml\"".into());
    };
    if gml.rate_hz != timing.rate_hz {
        return Err(format!(
            "the configuration runs at {} Hz, the bank at {} Hz",
            gml.rate_hz, timing.rate_hz
        ));
    }
    let standard = MpcConfig {
        horizon: Some(timing.horizon),
        node_dt: Some(timing.node_dt),
        columns: Some((0..EX).collect()),
        ..m.clone()
    };
    Ok(Config {
        controller: ControllerConfig::Mpc(standard),
        ..gml.clone()
    })
}

/// Runs `controller` for `ticks` periods over the in-process bus against the drives' plant of
/// `plant`'s physics in `environment`. `Err` when the loop did not end on request (a fault) or
/// the drives stopped early.
pub fn over_the_bus<C: CycleController<NV>>(
    config: &Config,
    controller: C,
    environment: Environment,
    plant: PlantConfig,
    ticks: u64,
) -> Result<Report, String> {
    let mut rig = Rig::with_plant(config, environment, &[], plant);
    let report = run(
        rig.endpoint(),
        config,
        controller,
        Some(ticks),
        &AtomicBool::new(false),
    )
    .map_err(|e| e.to_string())?;
    rig.finish().map_err(|e| e.to_string())?;
    if report.exit_code() != 0 {
        return Err(format!("the run faulted:\n{report}"));
    }
    Ok(report)
}

/// The labels of `episode`: its task, model and the environment's true parameters in the
/// estimator's terms.
pub fn labels(episode: &Episode) -> Result<Labels, String> {
    let truth = panda_task(episode.kind, episode.environment)?
        .truth()
        .params;
    let [ixx, iyy, izz] = truth.inertia;
    let [fx, fy, fz] = truth.static_force;
    format!(
        "task={},model={},mass={},ixx={ixx},iyy={iyy},izz={izz},fs_x={fx},fs_y={fy},fs_z={fz}",
        episode.kind.name(),
        episode.model,
        truth.mass
    )
    .parse()
}

/// Records `episode` into `path`: standard MPC at a bank's `timing` of `gml`'s configuration,
/// following `reference` for the task's length. Call it on [`on_controller_stack`].
pub fn record(
    gml: &Config,
    timing: BankTiming,
    episode: &Episode,
    reference: Waypoints,
    path: &Path,
) -> Result<Report, String> {
    let config = standard_for_bank(gml, timing)?;
    let ControllerConfig::Mpc(m) = &config.controller else {
        unreachable!("standard_for_bank gives standard MPC");
    };
    let model = config.model().map_err(|e| e.to_string())?;
    let source = Some(Source::Path(reference));
    let mut mpc =
        Mpc::standard(model, m, 1.0 / config.rate_hz, source).map_err(|e| e.to_string())?;
    let recorder = Recorder::create(path, model, &labels(episode)?)
        .map_err(|e| format!("{}: {e}", path.display()))?;
    mpc.record(recorder);
    let ticks = task_ticks(&config);
    over_the_bus(&config, mpc, episode.environment, episode.plant, ticks)
}

/// The periods of a Panda task at `config`'s rate.
pub fn task_ticks(config: &Config) -> u64 {
    (PANDA_TIMING.duration() * config.rate_hz).round() as u64
}

#[cfg(test)]
mod tests {
    use super::*;
    use gmlmpc_core::gmm::baked::mobile_panda::PROFILE;

    const GML: &str = include_str!("../../configs/mobile_panda_gml.toml");

    #[test]
    fn a_banks_standard_mpc_runs_at_its_profile_and_only_gml_has_one() {
        let gml = Config::from_toml(GML).unwrap();
        let standard = standard_for_bank(&gml, (&PROFILE).into()).unwrap();
        let ControllerConfig::Mpc(m) = &standard.controller else {
            panic!("standard MPC");
        };
        assert_eq!(m.horizon, Some(PROFILE.horizon));
        assert_eq!(m.node_dt, Some(PROFILE.node_dt));
        assert_eq!(m.columns.as_deref(), Some(&[0, 1, 2, 3, 4, 5][..]));
        assert_eq!(
            (standard.rate_hz, m.kp.clone()),
            (gml.rate_hz, {
                let ControllerConfig::Gml(g) = &gml.controller else {
                    panic!("gmL-MPC");
                };
                g.kp.clone()
            })
        );
        let e = standard_for_bank(&standard, (&PROFILE).into()).unwrap_err();
        assert!(e.contains("not kind = \"gml\""), "{e}");
        let other = BankTiming {
            rate_hz: 2.0 * PROFILE.rate_hz,
            ..(&PROFILE).into()
        };
        let e = standard_for_bank(&gml, other).unwrap_err();
        assert!(e.contains("the bank at"), "{e}");
    }

    #[test]
    fn a_recipes_episodes_are_its_listed_masses_each_on_its_own_drawn_plant() {
        let bank = gmlmpc_codegen::bank_toml::BankToml::parse(
            include_str!("../../models/gmm/mobile_panda/bank.toml"),
            "bank.toml",
        )
        .unwrap();
        let recipe = &bank.recipe;
        let ideal = episodes(recipe, PlantProfile::Ideal, 0).unwrap();
        let masses: usize = recipe.task.iter().map(|t| t.masses.len()).sum();
        assert_eq!(ideal.len(), recipe.draws * masses);
        assert!(ideal.iter().all(|e| e.plant == PlantConfig::default()));
        let pull = recipe.task.iter().find(|t| t.task == "push").unwrap();
        assert!(ideal.iter().any(|e| e.model == pull.name
            && e.environment
                == Environment::Cube {
                    mass: pull.masses[0],
                    mu: pull.mu
                }));
        let real = episodes(recipe, PlantProfile::Realistic, 0).unwrap();
        assert!(real.iter().all(|e| e.plant.friction.is_some()));
        let mismatch = |e: &Episode| e.plant.mismatch.unwrap().seed;
        assert_ne!(mismatch(&real[0]), mismatch(&real[1]));
        let again = episodes(recipe, PlantProfile::Realistic, 0).unwrap();
        assert_eq!(mismatch(&real[1]), mismatch(&again[1]));
        let table_i = Recipe {
            tasks: TaskSource::TableI,
            ..recipe.clone()
        };
        assert!(episodes(&table_i, PlantProfile::Ideal, 0).is_err());
    }

    #[test]
    fn an_episodes_labels_are_its_environments_true_parameters() {
        let episode = Episode {
            kind: TaskKind::Push,
            model: "pull_mu0.05".into(),
            environment: Environment::Cube {
                mass: 20.0,
                mu: 0.05,
            },
            plant: PlantConfig::default(),
        };
        let Labels(labels) = labels(&episode).unwrap();
        let get = |k: &str| labels.iter().find(|(key, _)| key == k).unwrap().1.clone();
        assert_eq!(
            (get("task"), get("model")),
            ("push".into(), "pull_mu0.05".into())
        );
        assert_eq!(get("mass").parse::<f64>().unwrap(), 20.0);
        let fs_x: f64 = get("fs_x").parse().unwrap();
        assert!((fs_x + 0.05 * 20.0 * 9.81).abs() < 1e-9, "{fs_x}");
    }
}
