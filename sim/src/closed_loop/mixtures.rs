//! The trained mixtures lgmmMPC and gmL-MPC run with, and the settings they run with: each
//! baked bank's profile (`gmm::baked::<robot>::PROFILE`, from its `bank.toml`).

use gmlmpc_core::adapt::{GmlMpcConfig, MonitorConfig, TaskModel, Update};
use gmlmpc_core::controller::{E_X_LEN, ErrorColumns};
use gmlmpc_core::gmm::Regression;
use gmlmpc_core::gmm::baked::{self, A_DIM, BankProfile, EX_DIM, TaskModels};
use nalgebra::Vector3;

use crate::plant::PAYLOAD_EDGE;
use crate::tasks::Robot;

/// Length of gmL-MPC's eq. (6) window (ticks) in the closed loop: the banks' profile's
/// (`window` of their `bank.toml`), one for every baked bank (checked when this compiles).
pub const GML_WINDOW: usize = baked::mobile_iiwa14::PROFILE.window;
const _: () = assert!(
    baked::mobile_panda::PROFILE.window == GML_WINDOW,
    "the closed loop runs one eq. (6) window: every bank.toml's profile.window must agree"
);

/// A bank of trained mixtures over `EX` task-error columns: every task's GMM_A and GMM_B
/// (gmL-MPC), the single all-task mixture (lgmmMPC), and which columns they are over. `M` is
/// the baked [`TaskModels`] by default, or any [`TaskModel`] (e.g. `adapt::Task` over
/// mixtures built at run time).
#[derive(Clone, Copy)]
pub struct MixtureBank<'a, M = TaskModels, const EX: usize = EX_DIM> {
    /// The tasks' models, the bank eq. (6) scores.
    pub tasks: &'a [M],
    /// The all-task mixture, if any.
    pub single: Option<&'a dyn Regression<EX, A_DIM>>,
    /// The e_x columns the mixtures are over, in their order.
    pub columns: ErrorColumns<EX>,
    /// gmL-MPC's settings (the map, bounds, eq. 8 update and selection rule).
    pub gml: GmlMpcConfig<A_DIM>,
    /// lgmmMPC's eq. (8) update.
    pub single_update: Update,
    /// The monitor gmL-MPC runs under ([`Monitored`](gmlmpc_core::adapt::Monitored)), `None` for none.
    pub monitor: Option<MonitorConfig>,
}

/// Where the adaptive-control baseline applies the static force `f_s` (end-effector axes):
/// the centre of a 0.1 m object on the flange, 5 cm out along the flange normal (the angular
/// part of `λ_s` from the kinematics, section II-B), as the banks' profiles
/// (`static_offset` of their `bank.toml`) for gmL-MPC and lgmmMPC. For the push and door
/// tasks `f_s` is nearly along the flange normal, so the lever hardly matters there.
pub const STATIC_OFFSET: Vector3<f64> = Vector3::new(0.0, 0.0, PAYLOAD_EDGE / 2.0);

impl<'a, M: TaskModel<EX, A_DIM>, const EX: usize> MixtureBank<'a, M, EX> {
    /// A bank of `tasks` and `single` over `columns`, run with the settings of `profile`
    /// (gmL-MPC's and lgmmMPC's; no monitor).
    pub fn new(
        tasks: &'a [M],
        single: Option<&'a dyn Regression<EX, A_DIM>>,
        columns: ErrorColumns<EX>,
        profile: &BankProfile,
    ) -> Self {
        MixtureBank {
            tasks,
            single,
            columns,
            gml: profile.gml,
            single_update: profile.single_update,
            monitor: None,
        }
    }
}

impl MixtureBank<'static> {
    /// The mixtures baked into this build (the mobile iiwa14's bank), over `columns`; `None`
    /// when none are baked.
    pub fn baked(columns: ErrorColumns<EX_DIM>) -> Option<Self> {
        Self::baked_for(Robot::MobileIiwa14, columns)
    }

    /// `robot`'s baked bank (`gmm::baked::<robot>`) over `columns`, with the settings of its
    /// profile and its monitor (the profile's, trained range included); `None` when it is empty.
    pub fn baked_for(robot: Robot, columns: ErrorColumns<EX_DIM>) -> Option<Self> {
        let bank = baked::bank(robot.name())?;
        (!bank.tasks.is_empty()).then(|| MixtureBank {
            monitor: Some(robot.profile().monitor),
            ..MixtureBank::new(bank.tasks, bank.single, columns, bank.profile)
        })
    }

    /// The baked mixtures when they are over the full e_x layout in its order
    /// (`EX_DIM == E_X_LEN`, what the data collection writes); `None` when none are baked or
    /// they are over another number of columns (whose names the bake does not export, so
    /// pass them to [`baked`](Self::baked)).
    pub fn baked_full_layout() -> Option<Self> {
        Self::baked_full_layout_for(Robot::MobileIiwa14)
    }

    /// [`baked_full_layout`](Self::baked_full_layout) of `robot`'s bank: over its profile's
    /// columns when they are the full layout.
    pub fn baked_full_layout_for(robot: Robot) -> Option<Self> {
        let columns = robot.profile().columns;
        let full = EX_DIM == E_X_LEN && columns.indices().iter().enumerate().all(|(i, &c)| i == c);
        full.then(|| Self::baked_for(robot, columns)).flatten()
    }
}
