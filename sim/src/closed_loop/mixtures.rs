//! The trained mixtures lgmmMPC and gmL-MPC run with, and the settings of the gmL-MPC
//! estimator.

use gmlmpc_core::adapt::{Bounds, GmlMpcConfig, ParamMap, Selection, Update};
use gmlmpc_core::controller::{E_X_LEN, ErrorColumns};
use gmlmpc_core::gmm::Regression;
use gmlmpc_core::gmm::baked::{self, A_DIM, EX_DIM, TaskModels};
use nalgebra::Vector3;

/// Length of gmL-MPC's eq. (6) window (ticks): 0.2 s at 150 Hz.
pub const GML_WINDOW: usize = 30;

/// A bank of trained mixtures: every task's GMM_A and GMM_B (gmL-MPC), the single all-task
/// mixture (lgmmMPC), and which task-error columns they are over.
#[derive(Clone, Copy)]
pub struct MixtureBank<'a> {
    /// The tasks' models, the bank eq. (6) scores.
    pub tasks: &'a [TaskModels],
    /// The all-task mixture, if any.
    pub single: Option<&'a dyn Regression<EX_DIM, A_DIM>>,
    /// The e_x columns the mixtures are over, in their order.
    pub columns: ErrorColumns<EX_DIM>,
    /// gmL-MPC's settings (the map, bounds, eq. 8 update and selection rule).
    pub gml: GmlMpcConfig<A_DIM>,
    /// lgmmMPC's eq. (8) update.
    pub single_update: Update,
}

/// gmL-MPC's default settings: [`ParamMap::A`], default bounds, τ = 0.3 s, a task selected
/// after leading for 15 ticks (0.1 s) by 1 nat.
pub const GML_CONFIG: GmlMpcConfig<A_DIM> = GmlMpcConfig {
    map: ParamMap::A,
    bounds: Bounds::DEFAULT,
    update: Update { tau: 0.3 },
    selection: Selection {
        consecutive: 15,
        margin: 1.0,
    },
    static_offset: Vector3::new(0.0, 0.0, 0.0),
};

impl MixtureBank<'static> {
    /// The mixtures baked into this build, over `columns`; `None` when none are baked.
    pub fn baked(columns: ErrorColumns<EX_DIM>) -> Option<Self> {
        (!baked::TASKS.is_empty()).then_some(MixtureBank {
            tasks: baked::TASKS,
            single: baked::SINGLE,
            columns,
            gml: GML_CONFIG,
            single_update: Update { tau: 0.3 },
        })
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
