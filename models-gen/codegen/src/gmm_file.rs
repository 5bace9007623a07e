//! The trained-mixture file format, `gmlmpc-gmm/1` (JSON, serde).
//!
//! One file holds one full-covariance Gaussian mixture (paper eq. 5) over `columns`, in the
//! *standardised* space `z = (x − offset) / scale` that the trainer fitted in. The run-time
//! evaluator applies the same scaling, so callers pass raw units.
//!
//! Roles (`role`):
//! - `gmm_a` — a task's GMM_A over `[e_x, a]`: `inputs` are the e_x columns, `outputs` the
//!   environment parameters `a = [m, Ixx, Iyy, Izz, Fx, Fy, Fz]` predicted by GMR (eq. 8);
//! - `gmm_b` — a task's GMM_B over `e_x` only (`outputs` empty), scored by eq. (6);
//! - `single` — the one all-task mixture of the lgmmMPC baseline, inputs and outputs as `gmm_a`.
//!
//! `known` carries the task's known damping `b` and stiffness `κ` (eq. 7); zero where the task
//! has none.

use serde::{Deserialize, Serialize};

/// The format tag every file carries in `format`.
pub const FORMAT: &str = "gmlmpc-gmm/1";

/// What a mixture file is for.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Role {
    /// A task's GMM_A over `[e_x, a]`.
    GmmA,
    /// A task's GMM_B over `e_x`.
    GmmB,
    /// The single all-task mixture (lgmmMPC baseline).
    Single,
}

/// Per-feature affine scaling: `z = (x − offset) / scale`, one entry per column.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Scaling {
    /// Subtracted from each raw feature (the training mean when standardised).
    pub offset: Vec<f64>,
    /// Divides each centred feature (the training standard deviation when standardised); > 0.
    pub scale: Vec<f64>,
}

/// The known environment of a task, used by eq. (7).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct KnownEnvironment {
    /// Damping b (kg/s).
    pub damping: f64,
    /// Stiffness κ (kg/s²).
    pub stiffness: f64,
}

/// Where the training data came from.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct DataSource {
    /// Path of the CSV file as given to the trainer.
    pub path: String,
    /// Number of data rows used.
    pub rows: usize,
    /// Hash of the file's bytes (`fnv1a64:` followed by 16 hex digits).
    pub hash: String,
}

/// One trained mixture.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct GmmFile {
    /// Always [`FORMAT`].
    pub format: String,
    /// Task name (e.g. `carry`, `push`, `door_b2_k3`; `all` for the single mixture).
    pub task: String,
    /// What the mixture is for.
    pub role: Role,
    /// Names of the `d` dimensions, in order: inputs first, then outputs.
    pub columns: Vec<String>,
    /// The input (e_x) columns.
    pub inputs: Vec<String>,
    /// The output (environment parameter) columns; empty for `gmm_b`.
    pub outputs: Vec<String>,
    /// Scaling applied before the mixture.
    pub scaling: Scaling,
    /// Number of components.
    pub k: usize,
    /// Component weights, summing to 1.
    pub weights: Vec<f64>,
    /// Component means in the scaled space, `[k][d]`.
    pub means: Vec<Vec<f64>>,
    /// Component covariances in the scaled space, `[k][d][d]`, symmetric positive definite.
    pub covariances: Vec<Vec<Vec<f64>>>,
    /// The regularisation added to every covariance diagonal during EM, in **raw** units
    /// (scikit-learn's `reg_covar`; in the scaled space it is `reg_covar / scale[j]²` on entry j).
    pub reg_covar: f64,
    /// Mean per-sample log-likelihood of the training rows, in raw units.
    pub train_mean_loglik: f64,
    /// Bayesian information criterion on the training rows, in raw units.
    pub bic: f64,
    /// Mean per-sample log-likelihood of the held-out rows, in raw units, when given.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub holdout_mean_loglik: Option<f64>,
    /// The task's known damping and stiffness (eq. 7).
    #[serde(default)]
    pub known: KnownEnvironment,
    /// The data the mixture was trained on.
    pub data: DataSource,
}
