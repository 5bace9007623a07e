//! The trained mixtures lgmmMPC and gmL-MPC run with, and the settings of the gmL-MPC
//! estimator.

use gmlmpc_core::adapt::{GmlMpcConfig, MonitorConfig, RateLimits, TaskModel, Update};
use gmlmpc_core::controller::{E_X_LEN, ErrorColumns};
use gmlmpc_core::gmm::Regression;
use gmlmpc_core::gmm::baked::{self, A_DIM, EX_DIM, TaskModels};
use nalgebra::Vector3;

use crate::plant::PAYLOAD_EDGE;
use crate::tasks::Robot;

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
    /// The monitor gmL-MPC runs under ([`Monitored`](gmlmpc_core::adapt::Monitored)), `None` for none.
    pub monitor: Option<MonitorConfig>,
}

/// Where the estimators apply the static force `f_s` (end-effector axes): the centre of a
/// 0.1 m object on the flange, 5 cm out along the flange normal (the angular part of `λ_s`
/// from the kinematics, section II-B). For the push and door tasks `f_s` is nearly along the
/// flange normal, so the lever hardly matters there.
pub const STATIC_OFFSET: Vector3<f64> = Vector3::new(0.0, 0.0, PAYLOAD_EDGE / 2.0);

/// gmL-MPC's default settings: core's [`GmlMpcConfig::DEFAULT`] (eq. (8) as a filter, for a
/// bank whose GMM_A predict the environment `a`, as the mobile Panda's), with `f_s` at
/// [`STATIC_OFFSET`].
pub const GML_CONFIG: GmlMpcConfig<A_DIM> = GmlMpcConfig {
    static_offset: STATIC_OFFSET,
    ..GmlMpcConfig::DEFAULT
};

/// gmL-MPC's settings with `robot`'s baked bank: [`GML_CONFIG`], with the integral, the held
/// task selection and the task-averaged eq. (8) of [`GmlMpcConfig::RESIDUAL`] on the mobile
/// iiwa14 (its GMM_A are trained on residuals); the mobile Panda's bank predicts `a` and keeps
/// the filter, the selection of models and GMM_A*.
pub fn gml_config(robot: Robot) -> GmlMpcConfig<A_DIM> {
    match robot {
        Robot::MobileIiwa14 => GmlMpcConfig {
            update: GmlMpcConfig::RESIDUAL.update,
            selection: GmlMpcConfig::RESIDUAL.selection,
            prediction: GmlMpcConfig::RESIDUAL.prediction,
            ..GML_CONFIG
        },
        Robot::MobilePanda => GML_CONFIG,
    }
}

/// The evidence (best eq. (6) score, nats of mean log-likelihood over the window) below which
/// the mobile iiwa14's bank explains none of the errors ([`monitor_config`]): 100 nats below
/// the least evidence any gmL-MPC run of experiments 1 and 2 reaches under the bank's own
/// profile, `ideal` (the 12 kg carry before adaptation, twice the training's heaviest
/// payload); read off the `evidence` column of `gmlmpc-sim experiment all`'s run files.
pub const IIWA14_MIN_EVIDENCE: f64 = -500.0;

/// The monitor gmL-MPC runs under with `robot`'s baked bank ([`Monitored`](gmlmpc_core::adapt::Monitored)): out of
/// distribution below the bank's evidence threshold for one eq. (6) window, the trained range
/// of [`trained_range`](crate::experiment::training::trained_range), no tracking check (before
/// adaptation the robot of these tasks is at rest on its reference, so the errors before are
/// no measure of what standard MPC would do during the motion: with three times the RMS twist
/// error before and a 5 cm/s floor it tripped on the pushes and doors that adaptation helps),
/// the estimate moving
/// at most 50 kg/s, 5 kg·m²/s and 200 N/s (far above what eq. (8)'s integral asks on the
/// trained tasks: it only bounds a runaway).
pub fn monitor_config(robot: Robot) -> MonitorConfig {
    MonitorConfig {
        min_evidence: match robot {
            Robot::MobileIiwa14 => IIWA14_MIN_EVIDENCE,
            Robot::MobilePanda => f64::NEG_INFINITY,
        },
        persist: GML_WINDOW as u32,
        trained: Some(crate::experiment::training::trained_range(robot)),
        ratio: f64::INFINITY,
        floor: 0.0,
        rate: RateLimits {
            mass: 50.0,
            inertia: 5.0,
            static_force: 200.0,
        },
        static_offset: STATIC_OFFSET,
    }
}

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

    /// `robot`'s baked bank (`gmm::baked` for the iiwa14, `gmm::baked::mobile_panda` for the
    /// Panda) over `columns`, with gmL-MPC's settings of [`gml_config`]; `None` when it is
    /// empty.
    pub fn baked_for(robot: Robot, columns: ErrorColumns<EX_DIM>) -> Option<Self> {
        let (tasks, single) = match robot {
            Robot::MobileIiwa14 => (baked::TASKS, baked::SINGLE),
            Robot::MobilePanda => (baked::mobile_panda::TASKS, baked::mobile_panda::SINGLE),
        };
        (!tasks.is_empty()).then(|| MixtureBank {
            gml: gml_config(robot),
            monitor: Some(monitor_config(robot)),
            ..MixtureBank::new(tasks, single, columns)
        })
    }

    /// The baked mixtures when they are over the full e_x layout in its order
    /// (`EX_DIM == E_X_LEN`, what the data collection writes); `None` when none are baked or
    /// they are over another number of columns (whose names the bake does not export, so
    /// pass them to [`baked`](Self::baked)).
    pub fn baked_full_layout() -> Option<Self> {
        Self::baked_full_layout_for(Robot::MobileIiwa14)
    }

    /// [`baked_full_layout`](Self::baked_full_layout) of `robot`'s bank.
    pub fn baked_full_layout_for(robot: Robot) -> Option<Self> {
        let columns = core::array::from_fn(|i| i);
        ErrorColumns::<EX_DIM>::new(columns)
            .ok()
            .filter(|_| EX_DIM == E_X_LEN)
            .and_then(|c| Self::baked_for(robot, c))
    }
}
