//! The trained-mixture file format, `gmlmpc-gmm/1` (JSON, serde).
//!
//! One file holds one full-covariance Gaussian mixture (paper eq. 5) over `columns`, in the
//! *standardised* space `z = (x − offset) / scale` that the trainer fitted in. The run-time
//! evaluator applies the same scaling, so callers pass raw units. An output column that was
//! constant over the training rows (kept by `models-gen train --constant-outputs keep`) has
//! `offset` its value and `scale` 1: its scaled values are all 0, so every component has mean 0,
//! variance `reg_covar` (scaled as `reg_units` says) and zero covariance with the other columns there, and GMR predicts
//! `offset` exactly.
//!
//! Roles (`role`):
//! - `gmm_a` — a task's GMM_A over `[e_x, a]`: `inputs` are the e_x columns, `outputs` the
//!   environment parameters `a = [m, Ixx, Iyy, Izz, Fx, Fy, Fz]` predicted by GMR (eq. 8);
//! - `gmm_b` — a task's GMM_B over `e_x` only (`outputs` empty), scored by eq. (6);
//! - `single` — the one all-task mixture of the lgmmMPC baseline, inputs and outputs as `gmm_a`.
//!
//! `known` carries the task's known damping `b` and stiffness `κ` (eq. 7); zero where the task
//! has none.

use crate::gmm_factor::{FactorisedGmm, FactorisedGmr, FieldError, MixtureSpec};
use serde::{Deserialize, Serialize};
use std::path::Path;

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

/// The units `reg_covar` is given in.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RegUnits {
    /// Raw units, scikit-learn's meaning: `reg_covar` on every raw variance, i.e.
    /// `reg_covar / scale[j]²` on entry j of the scaled covariance.
    #[default]
    Raw,
    /// The scaled space: `reg_covar` on every scaled variance, a fraction `reg_covar` of each
    /// column's variance over the training rows (`reg_covar · scale[j]²` in raw units), the same
    /// for a column of millimetres as for one of newtons.
    Standardised,
}

impl RegUnits {
    /// The regularisation of every scaled variance, given `reg_covar` in these units and the
    /// columns' scales.
    pub fn scaled(self, reg_covar: f64, scale: &[f64]) -> Vec<f64> {
        match self {
            RegUnits::Raw => scale.iter().map(|s| reg_covar / (s * s)).collect(),
            RegUnits::Standardised => vec![reg_covar; scale.len()],
        }
    }
}

/// Per-feature affine scaling: `z = (x − offset) / scale`, one entry per column.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Scaling {
    /// Subtracted from each raw feature (the training mean when standardised; a kept constant
    /// output's value).
    pub offset: Vec<f64>,
    /// Divides each centred feature (the training standard deviation when standardised; 1 for
    /// a kept constant output); > 0.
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
    /// The regularisation added to every covariance diagonal during EM, in the units
    /// `reg_units` says (raw: scikit-learn's `reg_covar`, `reg_covar / scale[j]²` on entry j of
    /// the scaled space).
    pub reg_covar: f64,
    /// The units of `reg_covar` (raw when absent, the files written before it existed).
    #[serde(default)]
    pub reg_units: RegUnits,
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

/// A model file that cannot be used, naming the file and the field.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ModelError {
    /// The file, as given.
    pub file: String,
    /// What is wrong, and in which field.
    pub error: FieldError,
}

impl std::fmt::Display for ModelError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}: {}", self.file, self.error)
    }
}

impl std::error::Error for ModelError {}

impl GmmFile {
    /// Reads and validates a model file.
    pub fn load(path: &Path) -> Result<Self, ModelError> {
        let error = |error| ModelError {
            file: path.display().to_string(),
            error,
        };
        let text = std::fs::read_to_string(path)
            .map_err(|e| error(FieldError::new("(file)", e.to_string())))?;
        let file: Self = serde_json::from_str(&text)
            .map_err(|e| error(FieldError::new("(json)", e.to_string())))?;
        file.validate().map_err(error)?;
        Ok(file)
    }

    /// Checks everything the format promises except positive definiteness (which
    /// [`MixtureSpec::factorise`] checks): the format tag, the column lists, the role's outputs,
    /// the shapes, weights, scales and symmetry, and the known environment.
    pub fn validate(&self) -> Result<(), FieldError> {
        if self.format != FORMAT {
            return Err(FieldError::new(
                "format",
                format!("{:?} is not {FORMAT:?}", self.format),
            ));
        }
        if self.task.is_empty() {
            return Err(FieldError::new("task", "empty"));
        }
        if self.inputs.is_empty() {
            return Err(FieldError::new("inputs", "empty"));
        }
        for (n, c) in self.columns.iter().enumerate() {
            if self.columns[..n].contains(c) {
                return Err(FieldError::new("columns", format!("{c:?} repeated")));
            }
        }
        if !self
            .columns
            .iter()
            .eq(self.inputs.iter().chain(&self.outputs))
        {
            return Err(FieldError::new(
                "columns",
                "must be the inputs followed by the outputs",
            ));
        }
        match (self.role, self.outputs.is_empty()) {
            (Role::GmmB, false) => {
                return Err(FieldError::new("outputs", "a gmm_b mixture has no outputs"));
            }
            (Role::GmmA | Role::Single, true) => {
                return Err(FieldError::new(
                    "outputs",
                    "a gmm_a or single mixture needs outputs",
                ));
            }
            _ => {}
        }
        let d = self.columns.len();
        if self.scaling.offset.len() != d {
            return Err(FieldError::new(
                "scaling.offset",
                format!("has {} entries, expected {d}", self.scaling.offset.len()),
            ));
        }
        if self.k != self.weights.len() {
            return Err(FieldError::new(
                "k",
                format!("is {} but there are {} weights", self.k, self.weights.len()),
            ));
        }
        for (c, cov) in self.covariances.iter().enumerate() {
            if cov.len() != d {
                return Err(FieldError::new(
                    format!("covariances[{c}]"),
                    format!("has {} rows, expected {d}", cov.len()),
                ));
            }
            if let Some(i) = cov.iter().position(|row| row.len() != d) {
                return Err(FieldError::new(
                    format!("covariances[{c}][{i}]"),
                    format!("has {} entries, expected {d}", cov[i].len()),
                ));
            }
        }
        for (field, v) in [
            ("known.damping", self.known.damping),
            ("known.stiffness", self.known.stiffness),
        ] {
            if !(v >= 0.0 && v.is_finite()) {
                return Err(FieldError::new(
                    field,
                    format!("{v} is not a finite non-negative value"),
                ));
            }
        }
        self.spec().validate()
    }

    /// The mixture in the form the factorisation takes.
    pub fn spec(&self) -> MixtureSpec {
        MixtureSpec {
            weights: self.weights.clone(),
            means: self.means.clone(),
            covariances: self.covariances.iter().map(|c| c.concat()).collect(),
            offset: self.scaling.offset.clone(),
            scale: self.scaling.scale.clone(),
        }
    }

    /// Validates and factorises the mixture for its role: the regression of the outputs given
    /// the inputs for `gmm_a` and `single`, the whole mixture for `gmm_b`.
    pub fn factorise(&self) -> Result<Factorised, FieldError> {
        self.validate()?;
        let q = self.inputs.len();
        let spec = self.spec();
        Ok(match self.role {
            Role::GmmB => Factorised::Mixture(spec.factorise()?),
            Role::GmmA | Role::Single => {
                let inputs: Vec<usize> = (0..q).collect();
                let outputs: Vec<usize> = (q..self.columns.len()).collect();
                Factorised::Regression(spec.regression(&inputs, &outputs)?)
            }
        })
    }
}

/// A model file's mixture, factorised for its role.
#[derive(Clone, Debug, PartialEq)]
pub enum Factorised {
    /// A `gmm_b` mixture.
    Mixture(FactorisedGmm),
    /// A `gmm_a` or `single` regression.
    Regression(FactorisedGmr),
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// A valid gmm_a file over 2 inputs and 1 output with 2 components.
    pub(crate) fn example(role: Role) -> GmmFile {
        let outputs = if role == Role::GmmB {
            vec![]
        } else {
            vec!["mass".to_string()]
        };
        let d = 2 + outputs.len();
        let cov = |s: f64| {
            (0..d)
                .map(|i| (0..d).map(|j| if i == j { s } else { 0.1 * s }).collect())
                .collect()
        };
        GmmFile {
            format: FORMAT.to_string(),
            task: "carry".to_string(),
            role,
            columns: ["ee_pose_x", "ee_pose_y"]
                .iter()
                .map(|s| s.to_string())
                .chain(outputs.clone())
                .collect(),
            inputs: vec!["ee_pose_x".to_string(), "ee_pose_y".to_string()],
            outputs,
            scaling: Scaling {
                offset: vec![0.5; d],
                scale: vec![2.0; d],
            },
            k: 2,
            weights: vec![0.4, 0.6],
            means: vec![vec![0.0; d], vec![1.0; d]],
            covariances: vec![cov(1.0), cov(2.0)],
            reg_covar: 1e-6,
            reg_units: RegUnits::Raw,
            train_mean_loglik: -1.0,
            bic: 10.0,
            holdout_mean_loglik: None,
            known: KnownEnvironment {
                damping: 3.0,
                stiffness: 0.0,
            },
            data: DataSource {
                path: "x.csv".to_string(),
                rows: 10,
                hash: "fnv1a64:0000000000000000".to_string(),
            },
        }
    }

    fn field_of(f: impl FnOnce(&mut GmmFile)) -> String {
        let mut file = example(Role::GmmA);
        f(&mut file);
        file.factorise().unwrap_err().field
    }

    #[test]
    fn valid_files_factorise_for_their_role() {
        assert!(matches!(
            example(Role::GmmA).factorise(),
            Ok(Factorised::Regression(_))
        ));
        assert!(matches!(
            example(Role::GmmB).factorise(),
            Ok(Factorised::Mixture(_))
        ));
    }

    #[test]
    fn every_malformed_field_is_named() {
        assert_eq!(field_of(|f| f.format = "gmlmpc-gmm/0".into()), "format");
        assert_eq!(field_of(|f| f.task.clear()), "task");
        assert_eq!(field_of(|f| f.columns.swap(0, 2)), "columns");
        assert_eq!(field_of(|f| f.columns[1] = "ee_pose_x".into()), "columns");
        assert_eq!(field_of(|f| f.outputs.clear()), "columns");
        assert_eq!(field_of(|f| f.k = 3), "k");
        assert_eq!(field_of(|f| f.weights = vec![0.5, 0.6]), "weights");
        assert_eq!(field_of(|f| f.scaling.scale[1] = -1.0), "scaling.scale[1]");
        assert_eq!(field_of(|f| f.scaling.offset.push(0.0)), "scaling.offset");
        assert_eq!(
            field_of(|f| f.means[0].pop().map(drop).unwrap_or(())),
            "means[0]"
        );
        assert_eq!(
            field_of(|f| f.covariances[1][2].push(0.0)),
            "covariances[1][2]"
        );
        assert_eq!(
            field_of(|f| f.covariances[0].pop().map(drop).unwrap_or(())),
            "covariances[0]"
        );
        assert_eq!(field_of(|f| f.covariances[1][0][1] = 5.0), "covariances[1]");
        assert_eq!(
            field_of(|f| f.covariances[1][2][2] = -1.0),
            "covariances[1]"
        );
        assert_eq!(field_of(|f| f.known.damping = -2.0), "known.damping");
        assert_eq!(field_of(|f| f.role = Role::GmmB), "outputs");
    }

    #[test]
    fn load_names_the_file() {
        let dir = std::env::temp_dir().join(format!("gmlmpc-gmm-file-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("bad.json");
        std::fs::write(&path, "{\"format\": 3}").unwrap();
        let e = GmmFile::load(&path).unwrap_err();
        assert!(
            e.to_string().starts_with(&path.display().to_string()),
            "{e}"
        );
        assert_eq!(e.error.field, "(json)");
        let mut file = example(Role::GmmA);
        file.weights[0] = 0.3;
        std::fs::write(&path, serde_json::to_string(&file).unwrap()).unwrap();
        assert_eq!(GmmFile::load(&path).unwrap_err().error.field, "weights");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
