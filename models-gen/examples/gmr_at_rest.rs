//! GMM_A's residual predictions at rest against the labels, per held fraction α of a residual
//! collection: the bias behind the regularisation `scripts/train-models` gives the mobile
//! iiwa14's regressions (issue 6). Eq. (8)'s integral stops where the prediction is 0, so a
//! model that predicts a residual at α = 1 (the truth) moves the estimate past it.
//!
//! ```sh
//! scripts/train-models   # the residual collection lands in target/training-data-mobile_iiwa14
//! # door_b2_k9 (model 8) from t = 6.5 s on, the static force along the door's opening at the
//! # goal: the committed file against one trained otherwise into target/ (e.g. with
//! # `models-gen train --reg-covar 1e-6`, scikit-learn's raw default)
//! cargo run --release -p gmlmpc-models-gen --example gmr_at_rest -- \
//!     target/training-data-mobile_iiwa14/door.csv --model 8 --from 6.5 \
//!     --along r_fs_x=-0.8660254,r_fs_y=-0.5 \
//!     models/gmm/door_b2_k9.gmm_a.json target/door_b2_k9.raw.gmm_a.json
//! ```
//!
//! Prints, per α, the mean label and each file's mean GMR prediction of `Σ c_j r_j` over the
//! kept rows (the GMR as core evaluates it, `RegressionRef::condition`).

use clap::Parser;
use gmlmpc_codegen::gmm_file::{Factorised, GmmFile};
use gmlmpc_core::gmm::kernel::{ConditionTerms, RegressionRef};
use gmlmpc_models_gen::em::data::{RowFilter, load, pick_names};
use gmlmpc_models_gen::gmm_fixture::{InverseForm, regression_ref};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// The command line.
#[derive(Parser, Debug)]
struct Args {
    /// A residual collection's dataset (`gmlmpc-sim collect --residual`).
    data: PathBuf,
    /// GMM_A files (`gmm_a` or `single`) over the same inputs.
    #[arg(required = true)]
    models: Vec<PathBuf>,
    /// The task model's rows (the dataset's `model` column).
    #[arg(long)]
    model: String,
    /// Rows from this time on (s): the task at rest.
    #[arg(long, default_value_t = 6.5)]
    from: f64,
    /// The combination of outputs to compare, `NAME=COEF,NAME=COEF`.
    #[arg(long)]
    along: String,
}

/// `NAME=COEF,…` as names and coefficients.
fn parse_along(s: &str) -> Result<(Vec<String>, Vec<f64>), String> {
    s.split(',')
        .map(|term| {
            let (name, coef) = term
                .split_once('=')
                .ok_or_else(|| format!("`{term}`: expected NAME=COEF"))?;
            let c = coef
                .parse::<f64>()
                .map_err(|_| format!("`{coef}` is not a number"))?;
            Ok((name.to_string(), c))
        })
        .collect::<Result<Vec<_>, String>>()
        .map(|terms| terms.into_iter().unzip())
}

/// A model file's regression, with what its borrowed view needs.
struct Model {
    name: String,
    file: GmmFile,
    regression: gmlmpc_codegen::gmm_factor::FactorisedGmr,
    inverse: InverseForm,
}

impl Model {
    fn load(path: &Path) -> Result<Self, String> {
        let file = GmmFile::load(path).map_err(|e| e.to_string())?;
        let Factorised::Regression(regression) = file.factorise().map_err(|e| e.to_string())?
        else {
            return Err(format!(
                "{}: not a regression (gmm_a or single)",
                path.display()
            ));
        };
        let inverse = InverseForm::new(&regression).map_err(|e| format!("{e:?}"))?;
        Ok(Model {
            name: path.display().to_string(),
            file,
            regression,
            inverse,
        })
    }

    /// `Σ c_j E[r_j | x]` at the raw inputs `x`.
    fn predict(&self, x: &[f64], along: &(Vec<String>, Vec<f64>)) -> Result<f64, String> {
        let r: RegressionRef<'_> =
            regression_ref(&self.regression, &self.inverse).map_err(|e| format!("{e:?}"))?;
        let (k, q, p) = (r.components(), r.in_dim(), r.out_dim());
        let mut mean = vec![0.0; p];
        let terms = ConditionTerms {
            point: &mut vec![0.0; q],
            whitened: &mut vec![0.0; k * q],
            log_weights: &mut vec![0.0; k],
            weights: &mut vec![0.0; k],
            comp_means: &mut vec![0.0; k * p],
        };
        r.condition(x, terms, &mut mean, None)
            .map_err(|e| format!("{e:?}"))?;
        along
            .0
            .iter()
            .zip(&along.1)
            .try_fold(0.0, |sum, (name, c)| {
                let j = self
                    .file
                    .outputs
                    .iter()
                    .position(|o| o == name)
                    .ok_or_else(|| format!("{}: no output `{name}`", self.name))?;
                Ok(sum + c * mean[j])
            })
    }
}

fn main() -> Result<(), String> {
    let args = Args::parse();
    let along = parse_along(&args.along)?;
    let models = args
        .models
        .iter()
        .map(|p| Model::load(p))
        .collect::<Result<Vec<_>, _>>()?;
    let inputs = models[0].file.inputs.clone();
    if let Some(m) = models.iter().find(|m| m.file.inputs != inputs) {
        return Err(format!("{}: other inputs than {}", m.name, models[0].name));
    }
    let mut columns = vec!["alpha".to_string(), "t".to_string()];
    columns.extend(along.0.iter().cloned());
    columns.extend(inputs.iter().cloned());
    let filter = RowFilter::parse(&format!("model={}", args.model)).map_err(|e| e.to_string())?;
    let table =
        load(&args.data, &pick_names(&columns), Some(&filter)).map_err(|e| e.to_string())?;
    let d = table.dim();
    let first_input = 2 + along.0.len();
    // α (as its text, exact) → rows, Σ label, Σ prediction per model.
    let mut sums: BTreeMap<String, (usize, f64, Vec<f64>)> = BTreeMap::new();
    for row in table.values.chunks_exact(d).filter(|r| r[1] >= args.from) {
        let label: f64 = row[2..first_input]
            .iter()
            .zip(&along.1)
            .map(|(v, c)| c * v)
            .sum();
        let entry = sums
            .entry(format!("{}", row[0]))
            .or_insert_with(|| (0, 0.0, vec![0.0; models.len()]));
        entry.0 += 1;
        entry.1 += label;
        for (s, m) in entry.2.iter_mut().zip(&models) {
            *s += m.predict(&row[first_input..], &along)?;
        }
    }
    println!("α, rows, mean label, then each model's mean prediction:");
    for m in &models {
        println!("  {}", m.name);
    }
    for (alpha, (n, label, predictions)) in &sums {
        let n_f = *n as f64;
        let shown: Vec<String> = predictions
            .iter()
            .map(|p| format!("{:+.3}", p / n_f))
            .collect();
        println!(
            "{alpha:>5} {n:>6} {:+.3}   {}",
            label / n_f,
            shown.join("  ")
        );
    }
    Ok(())
}
