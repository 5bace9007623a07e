//! The paper's experiments (section III): the environment tables, the compared controllers and
//! the two simulated experiments.

pub mod tables;

use serde::{Deserialize, Serialize};

/// The simulated experiments of the paper's section III.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Experiment {
    /// Experiment 1, task variability (section III-A, Fig. 3): carry, push, door, with models
    /// of all tasks.
    Exp1,
    /// Experiment 2, increasing task complexity (section III-B, Fig. 4, Table II): five unseen
    /// push and five unseen door environments, models of the respective task only.
    Exp2,
}

impl Experiment {
    /// The experiment's name in files and tables (`exp1`, `exp2`).
    pub fn name(self) -> &'static str {
        match self {
            Experiment::Exp1 => "exp1",
            Experiment::Exp2 => "exp2",
        }
    }
}

/// The four MPC methods the paper compares (section III).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Controller {
    /// standardMPC: no adaptation, λc = 0.
    Standard,
    /// acMPC: SMD parameters adapted online by adaptive control, gains tuned by hand.
    Acmpc,
    /// lgmmMPC: one GMM/GMR over the data of all tasks.
    Lgmm,
    /// gmL-MPC: the hierarchical likelihood-based estimator (section II).
    Gml,
}

impl Controller {
    /// All four, in the paper's order.
    pub const ALL: [Controller; 4] = [
        Controller::Standard,
        Controller::Acmpc,
        Controller::Lgmm,
        Controller::Gml,
    ];

    /// The controller's key in files (`standard`, `acmpc`, `lgmm`, `gml`).
    pub fn name(self) -> &'static str {
        match self {
            Controller::Standard => "standard",
            Controller::Acmpc => "acmpc",
            Controller::Lgmm => "lgmm",
            Controller::Gml => "gml",
        }
    }

    /// The paper's name of the method (`standardMPC`, `acMPC`, `lgmmMPC`, `gmL-MPC`), for plot
    /// legends and tables.
    pub fn label(self) -> &'static str {
        match self {
            Controller::Standard => "standardMPC",
            Controller::Acmpc => "acMPC",
            Controller::Lgmm => "lgmmMPC",
            Controller::Gml => "gmL-MPC",
        }
    }
}
