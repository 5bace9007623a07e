//! The trained mixtures lgmmMPC and gmL-MPC run with, and the settings of the gmL-MPC
//! estimator.

use gmlmpc_core::adapt::{Bounds, GmlMpcConfig, ParamMap, Selection, TaskModel, Update};
use gmlmpc_core::controller::{E_X_LEN, ErrorColumns};
use gmlmpc_core::gmm::Regression;
use gmlmpc_core::gmm::baked::{self, A_DIM, EX_DIM, TaskModels};
use nalgebra::Vector3;

use crate::plant::PAYLOAD_EDGE;

/// Length of gmL-MPC's eq. (6) window (ticks): 0.2 s at 150 Hz.
pub const GML_WINDOW: usize = 30;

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
}

/// Where the estimators apply the static force `f_s` (end-effector axes): the centre of a
/// 0.1 m object on the flange, 5 cm out along the flange normal (the angular part of `λ_s`
/// from the kinematics, section II-B). For the push and door tasks `f_s` is nearly along the
/// flange normal, so the lever hardly matters there.
pub const STATIC_OFFSET: Vector3<f64> = Vector3::new(0.0, 0.0, PAYLOAD_EDGE / 2.0);

/// gmL-MPC's default settings: [`ParamMap::A`], default bounds, the eq. (8) filter with
/// τ = 0.3 s ([`Update`] says why not the literal integral), a task selected after leading
/// the other tasks for 15 ticks (0.1 s) by 1 nat, `f_s` at [`STATIC_OFFSET`].
pub const GML_CONFIG: GmlMpcConfig<A_DIM> = GmlMpcConfig {
    map: ParamMap::A,
    bounds: Bounds::DEFAULT,
    update: Update::Filter { tau: 0.3 },
    selection: Selection {
        consecutive: 15,
        margin: 1.0,
    },
    static_offset: STATIC_OFFSET,
};

/// lgmmMPC's default eq. (8) update: τ = 0.3 s, as gmL-MPC's.
pub const SINGLE_UPDATE: Update = Update::Filter { tau: 0.3 };

impl<'a, M: TaskModel<EX, A_DIM>, const EX: usize> MixtureBank<'a, M, EX> {
    /// A bank of `tasks` and `single` over `columns` with the default settings
    /// ([`GML_CONFIG`], [`SINGLE_UPDATE`]).
    pub fn new(
        tasks: &'a [M],
        single: Option<&'a dyn Regression<EX, A_DIM>>,
        columns: ErrorColumns<EX>,
    ) -> Self {
        MixtureBank {
            tasks,
            single,
            columns,
            gml: GML_CONFIG,
            single_update: SINGLE_UPDATE,
        }
    }
}

impl MixtureBank<'static> {
    /// The mixtures baked into this build, over `columns`; `None` when none are baked.
    pub fn baked(columns: ErrorColumns<EX_DIM>) -> Option<Self> {
        (!baked::TASKS.is_empty()).then(|| MixtureBank::new(baked::TASKS, baked::SINGLE, columns))
    }

    /// The baked mixtures when they are over the full e_x layout in its order
    /// (`EX_DIM == E_X_LEN`, what the data collection writes); `None` when none are baked or
    /// they are over another number of columns (whose names the bake does not export, so
    /// pass them to [`baked`](Self::baked)).
    pub fn baked_full_layout() -> Option<Self> {
        let columns = core::array::from_fn(|i| i);
        ErrorColumns::<EX_DIM>::new(columns)
            .ok()
            .filter(|_| EX_DIM == E_X_LEN)
            .and_then(Self::baked)
    }
}
