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
use gmlmpc_core::gmm::baked::BankProfile;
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

/// `gml`'s configuration with standard MPC at the horizon and node step of the bank profile
/// `profile`: the controller whose errors the bank's mixtures are trained on. Its e_x columns
/// are the first six (a recording writes every column).
pub fn standard_for_bank(gml: &Config, profile: &BankProfile) -> Result<Config, String> {
    let ControllerConfig::Gml(m) = &gml.controller else {
        return Err("the configuration's controller is not kind = \"gml\"".into());
    };
    let standard = MpcConfig {
        horizon: Some(profile.horizon),
        node_dt: Some(profile.node_dt),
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

/// Records `episode` into `path`: standard MPC at the bank profile `profile` of `gml`'s
/// configuration, following `reference` for the task's length. Call it on
/// [`on_controller_stack`].
pub fn record(
    gml: &Config,
    profile: &BankProfile,
    episode: &Episode,
    reference: Waypoints,
    path: &Path,
) -> Result<Report, String> {
    let config = standard_for_bank(gml, profile)?;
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
        let standard = standard_for_bank(&gml, &PROFILE).unwrap();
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
        let e = standard_for_bank(&standard, &PROFILE).unwrap_err();
        assert!(e.contains("not kind = \"gml\""), "{e}");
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
