//! The controllers the paper compares, and the oracle: which estimator the MPC runs with.

use std::fmt;
use std::str::FromStr;

use gmlmpc_core::adapt::{AdaptiveGains, Params};
use nalgebra::Vector6;
use serde::Serialize;

/// Which estimator feeds the MPC's contact model (section III).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum ControllerKind {
    /// standardMPC: λ_c = 0.
    Standard,
    /// acMPC: the SMD parameters adapted by the Slotine–Li law, [`ACMPC_GAINS`].
    Acmpc,
    /// lgmmMPC: one all-task mixture, GMR.
    Lgmm,
    /// gmL-MPC: the hierarchical estimator.
    Gml,
    /// The true SMD parameters of the task's environment, fixed
    /// ([`Task::truth`](crate::tasks::Task::truth), [`TrueEnvironment::environment`](crate::tasks::TrueEnvironment::environment)).
    Oracle,
}

impl ControllerKind {
    /// Every kind, the paper's four first.
    pub const ALL: [ControllerKind; 5] = [
        ControllerKind::Standard,
        ControllerKind::Acmpc,
        ControllerKind::Lgmm,
        ControllerKind::Gml,
        ControllerKind::Oracle,
    ];

    /// The command-line and record name.
    pub fn name(self) -> &'static str {
        match self {
            ControllerKind::Standard => "standard",
            ControllerKind::Acmpc => "acmpc",
            ControllerKind::Lgmm => "lgmm",
            ControllerKind::Gml => "gml",
            ControllerKind::Oracle => "oracle",
        }
    }

    /// Whether the kind needs trained mixtures.
    pub fn needs_mixtures(self) -> bool {
        matches!(self, ControllerKind::Lgmm | ControllerKind::Gml)
    }
}

impl fmt::Display for ControllerKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for ControllerKind {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, String> {
        ControllerKind::ALL
            .into_iter()
            .find(|k| k.name() == s)
            .ok_or_else(|| {
                format!("unknown controller `{s}` (expected standard, acmpc, lgmm, gml or oracle)")
            })
    }
}

/// acMPC's one hand-tuned set of gains for every task (the baseline's premise): adaptation
/// rates Γ for `[m, I_xx, I_yy, I_zz, b, κ, f_sx, f_sy, f_sz]` and the sliding-variable
/// gains Λ.
pub const ACMPC_GAINS: AdaptiveGains = AdaptiveGains {
    gamma: Params {
        mass: 5.0,
        inertia: [0.1; 3],
        damping: 2.0,
        stiffness: 20.0,
        static_force: [500.0; 3],
    },
    lambda: Vector6::new(5.0, 5.0, 5.0, 5.0, 5.0, 5.0),
};
