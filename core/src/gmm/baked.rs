//! The mixtures baked into `static` data at build time by `gmlmpc-codegen` from the model files
//! in `models/gmm/` (or `$GMLMPC_MODELS_DIR/gmm/`): for each task a GMM_A over [e_x, a] for the
//! GMR update of eq. (8), a GMM_B over e_x for the task score of eq. (6), and the task's known
//! damping and stiffness for eq. (7); plus the single mixtures of the lgmmMPC baseline (the
//! all-task one, and any trained on one task only).
//! With no model files the bank is empty. The generated source names everything by full path, so
//! other crates can bake and `include!` mixtures of their own the same way (the tests do).
//!
//! [`EX_DIM`] and [`A_DIM`] are the sizes every baked mixture shares (24 and 7 when none is
//! baked); each static keeps its own number of components, so the bank holds trait objects.
//!
//! Each robot's bank is a folder `models/gmm/<robot>/` baked into the module of that name:
//! [`mobile_iiwa14`] (the paper's simulations) and [`mobile_panda`]. Beside its mixtures a
//! folder holds `bank.toml`, the bank's description: its training recipe (read by
//! `models-gen train-bank`) and the run-time profile its mixtures were trained for, baked as
//! the module's [`PROFILE`](mobile_iiwa14::PROFILE) ([`BankProfile`]). Every bank shares
//! [`EX_DIM`] and [`A_DIM`].

use super::{Mixture, Regression};
use crate::adapt::{GmlMpcConfig, MonitorConfig, Update};
use crate::controller::ErrorColumns;

/// A task's known environment, used by eq. (7).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct KnownEnvironment {
    /// Damping b (kg/s).
    pub damping: f64,
    /// Stiffness κ (kg/s²).
    pub stiffness: f64,
}

/// One known task's models, over `EX` task errors with `DA` GMR outputs: this build's
/// [`EX_DIM`] and [`A_DIM`] by default (another crate that bakes mixtures of its own with
/// the same codegen names its own sizes).
#[derive(Clone, Copy)]
pub struct TaskModels<const EX: usize = EX_DIM, const DA: usize = A_DIM> {
    /// Task name, from the model files.
    pub task: &'static str,
    /// GMM_A: E[a | e_x] by GMR (eq. 8).
    pub gmm_a: &'static dyn Regression<EX, DA>,
    /// GMM_B: ln p(e_x) for the task score (eq. 6).
    pub gmm_b: &'static dyn Mixture<EX>,
    /// The task's known damping and stiffness (eq. 7).
    pub known: KnownEnvironment,
}

/// A single mixture of the lgmmMPC baseline, over `EX` task errors with `DA` GMR outputs.
#[derive(Clone, Copy)]
pub struct SingleModel<const EX: usize = EX_DIM, const DA: usize = A_DIM> {
    /// `all` for the all-task mixture, else the task it is trained on (e.g. `push`, `doorf`).
    pub task: &'static str,
    /// E[a | e_x] by GMR.
    pub regression: &'static dyn Regression<EX, DA>,
}

/// How a bank must be run: the settings its mixtures were trained for, the `[profile]` of its
/// `bank.toml`, whose tables map field by field onto the core structs held here (`[profile.gml]`
/// onto [`GmlMpcConfig`], `[profile.monitor]` onto [`MonitorConfig`], …), so that a field
/// added to one of them is one key more in the file.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BankProfile<const EX: usize = EX_DIM, const DA: usize = A_DIM> {
    /// gmL-MPC's settings: the map, bounds, eq. (8) update, eq. (6) selection rule,
    /// prediction and static offset.
    pub gml: GmlMpcConfig<DA>,
    /// Length of the eq. (6) window (ticks).
    pub window: usize,
    /// Control rate (Hz).
    pub rate_hz: f64,
    /// Running nodes of the MPC's horizon.
    pub horizon: usize,
    /// Time step of the MPC's nodes (s).
    pub node_dt: f64,
    /// The e_x columns the mixtures are over, in their order.
    pub columns: ErrorColumns<EX>,
    /// The monitor gmL-MPC runs under, its `trained` range included (the recipe's, computed
    /// by `gmlmpc_sim::experiment::training::trained_range`; none: no range check).
    pub monitor: MonitorConfig,
    /// lgmmMPC's eq. (8) update.
    pub single_update: Update,
}

impl<const EX: usize, const DA: usize> BankProfile<EX, DA> {
    /// The control period (s), `1 / rate_hz`.
    pub const fn period(&self) -> f64 {
        1.0 / self.rate_hz
    }
}

pub use mobile_iiwa14::{A_DIM, EX_DIM};

/// The mobile iiwa14's bank, from `models/gmm/mobile_iiwa14/` (or
/// `$GMLMPC_MODELS_DIR/gmm/mobile_iiwa14/`): its tasks' models ([`TASKS`](mobile_iiwa14::TASKS)),
/// the single mixtures of lgmmMPC ([`SINGLES`](mobile_iiwa14::SINGLES),
/// [`SINGLE`](mobile_iiwa14::SINGLE)) and the profile of its `bank.toml`
/// ([`PROFILE`](mobile_iiwa14::PROFILE)), trained on Table I's simulation rows.
pub mod mobile_iiwa14 {
    include!(concat!(env!("OUT_DIR"), "/gmm_baked_mobile_iiwa14.rs"));
}

/// The mobile Panda's bank, from `models/gmm/mobile_panda/` (or
/// `$GMLMPC_MODELS_DIR/gmm/mobile_panda/`): the same items as [`mobile_iiwa14`], trained on the
/// Panda's tasks.
pub mod mobile_panda {
    include!(concat!(env!("OUT_DIR"), "/gmm_baked_mobile_panda.rs"));
}

/// A robot's baked bank, as [`bank`] finds it by the robot's name.
#[derive(Clone, Copy)]
pub struct Bank {
    /// The robot's name, the bank's folder (`mobile_iiwa14`, `mobile_panda`).
    pub robot: &'static str,
    /// Its tasks' models (empty when no model files were baked).
    pub tasks: &'static [TaskModels],
    /// The all-task mixture of lgmmMPC, if any.
    pub single: Option<&'static dyn Regression<EX_DIM, A_DIM>>,
    /// How it must be run.
    pub profile: &'static BankProfile,
}

/// The baked bank of the robot named `robot`; `None` for a robot this build has no bank for.
pub fn bank(robot: &str) -> Option<Bank> {
    match robot {
        "mobile_iiwa14" => Some(Bank {
            robot: "mobile_iiwa14",
            tasks: mobile_iiwa14::TASKS,
            single: mobile_iiwa14::SINGLE,
            profile: &mobile_iiwa14::PROFILE,
        }),
        "mobile_panda" => Some(Bank {
            robot: "mobile_panda",
            tasks: mobile_panda::TASKS,
            single: mobile_panda::SINGLE,
            profile: &mobile_panda::PROFILE,
        }),
        _ => None,
    }
}
