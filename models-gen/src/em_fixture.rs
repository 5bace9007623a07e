//! The EM fixture (`tests/fixtures/gmm/README.md`, "EM fixture"): its seven subsets as
//! [`TrainSpec`]s on `em_train.csv` with `em_test.csv` held out, scikit-learn's fits from
//! `em_sklearn.json`, and the README's one-sided check against them.

use crate::em::data::RowFilter;
use crate::em::fit::EmSettings;
use crate::em::grid::Criterion;
use crate::em::scaling::ConstantOutputs;
use crate::em::train::TrainSpec;
use gmlmpc_codegen::gmm_file::{KnownEnvironment, Role};
use serde_json::Value;
use std::path::Path;

/// The fixture's subsets: all rows over [e_x, a], and each task's GMM_A (`_ex_a`) and GMM_B
/// (`_ex`).
pub const SUBSETS: [&str; 7] = [
    "all_ex_a",
    "task0_ex_a",
    "task0_ex",
    "task1_ex_a",
    "task1_ex",
    "task2_ex_a",
    "task2_ex",
];

/// The e_x columns.
pub const EX: &str = "ee_*,base_*";

/// The environment parameter columns a.
pub const A: &str = "mass,Ixx,Iyy,Izz,Fx,Fy,Fz";

/// How far below scikit-learn's mean log-likelihood (nats per sample) a fit may be.
pub const MARGIN: f64 = 0.05;

/// The training spec of `subset` in the fixture folder `dir`: rows of its task only (if it
/// names one), e_x columns and, for `_ex_a`, the a columns; `em_test.csv` held out; K by BIC.
pub fn spec(dir: &Path, subset: &str, ks: Vec<usize>, settings: EmSettings) -> TrainSpec {
    let task = subset
        .strip_prefix("task")
        .and_then(|s| s.split('_').next());
    let gmm_a = subset.ends_with("_a");
    TrainSpec {
        data: dir.join("em_train.csv"),
        inputs: EX.into(),
        outputs: gmm_a.then(|| A.to_owned()),
        constant_outputs: ConstantOutputs::Refuse,
        filter: task.map(|t| RowFilter {
            column: "task".into(),
            value: t.into(),
        }),
        holdout: Some(dir.join("em_test.csv")),
        ks,
        select: Criterion::Bic,
        settings,
        task: subset.into(),
        role: if gmm_a { Role::GmmA } else { Role::GmmB },
        known: KnownEnvironment::default(),
    }
}

/// scikit-learn's default fit (`em_sklearn.json`, `fits.<subset>[K − 1]`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Reference {
    /// Mean train log-likelihood (raw units).
    pub train: f64,
    /// Mean held-out log-likelihood (raw units).
    pub test: f64,
    /// BIC on the training rows.
    pub bic: f64,
}

impl Reference {
    /// The record of `subset` at `k` in the parsed `em_sklearn.json`; `None` if it is missing.
    pub fn of(fixture: &Value, subset: &str, k: usize) -> Option<Self> {
        let fit = fixture["fits"][subset].get(k.checked_sub(1)?)?;
        (fit["K"].as_u64()? == k as u64).then_some(())?;
        Some(Self {
            train: fit["train_mean_loglik"].as_f64()?,
            test: fit["test_mean_loglik"].as_f64()?,
            bic: fit["bic"].as_f64()?,
        })
    }

    /// Whether a train mean log-likelihood passes: at least scikit-learn's − [`MARGIN`].
    pub fn train_ok(&self, train: f64) -> bool {
        train >= self.train - MARGIN
    }

    /// Whether a held-out mean log-likelihood passes: at least scikit-learn's − [`MARGIN`].
    pub fn test_ok(&self, test: f64) -> bool {
        test >= self.test - MARGIN
    }
}
