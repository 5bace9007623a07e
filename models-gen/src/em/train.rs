//! The whole `train` pipeline: load, standardise, fit the K grid, choose K, write a
//! [`GmmFile`].

use super::data::{RowFilter, Table, load, pick_names, pick_specs};
use super::error::TrainError;
use super::estep::log_likelihood;
use super::fit::EmSettings;
use super::grid::{Criterion, KResult, choose, fit_grid};
use super::samples::Samples;
use super::scaling::{ConstantOutputs, log_jacobian, standardise};
use gmlmpc_codegen::gmm_file::{DataSource, FORMAT, GmmFile, KnownEnvironment, Role, Scaling};
use std::path::PathBuf;

/// What to train.
#[derive(Clone, Debug)]
pub struct TrainSpec {
    /// Training CSV.
    pub data: PathBuf,
    /// Input columns: comma-separated names or globs.
    pub inputs: String,
    /// Output columns (GMM_A, single); `None` for GMM_B.
    pub outputs: Option<String>,
    /// Whether an output column constant over the training rows is an error or kept.
    pub constant_outputs: ConstantOutputs,
    /// Keep only rows where a column has a value (both files).
    pub filter: Option<RowFilter>,
    /// Held-out CSV, scored with the same columns.
    pub holdout: Option<PathBuf>,
    /// The K values to fit.
    pub ks: Vec<usize>,
    /// How K is chosen.
    pub select: Criterion,
    /// EM settings.
    pub settings: EmSettings,
    /// Task name written to the file.
    pub task: String,
    /// Role written to the file.
    pub role: Role,
    /// Known damping and stiffness written to the file.
    pub known: KnownEnvironment,
}

/// The result: the file for the chosen K and the whole grid.
#[derive(Clone, Debug)]
pub struct Trained {
    /// The model file of the chosen K.
    pub file: GmmFile,
    /// Every K fitted, in grid order.
    pub grid: Vec<KResult>,
    /// Index of the chosen K in `grid`.
    pub chosen: usize,
}

/// Checks the settings that EM cannot work with.
fn check(spec: &TrainSpec) -> Result<(), TrainError> {
    let s = &spec.settings;
    if s.reg_covar.is_nan() || s.reg_covar < 0.0 || s.reg_covar.is_infinite() {
        return Err(TrainError::Setting(format!(
            "--reg-covar {} must be finite and ≥ 0",
            s.reg_covar
        )));
    }
    if s.tol.is_nan() || s.tol < 0.0 || s.tol.is_infinite() {
        return Err(TrainError::Setting(format!(
            "--tol {} must be finite and ≥ 0",
            s.tol
        )));
    }
    if s.max_iter == 0 || s.n_init == 0 {
        return Err(TrainError::Setting(
            "--max-iter and --n-init must be at least 1".into(),
        ));
    }
    if spec.ks.is_empty() {
        return Err(TrainError::Setting("the K grid is empty".into()));
    }
    if spec.select == Criterion::Holdout && spec.holdout.is_none() {
        return Err(TrainError::Setting(
            "--select holdout needs --holdout FILE.csv".into(),
        ));
    }
    Ok(())
}

/// A spec's data, loaded and standardised: what EM runs on.
#[derive(Clone, Debug)]
pub struct Prepared {
    /// The selected training columns, raw.
    pub table: Table,
    /// How many of the columns are inputs.
    pub n_inputs: usize,
    /// The standardisation of the training rows.
    pub scaling: Scaling,
    /// The training rows, standardised.
    pub samples: Samples,
    /// The held-out rows, standardised with the training rows' scaling, when given.
    pub holdout: Option<Samples>,
}

/// Checks the settings, loads the training (and held-out) rows and standardises them.
pub fn prepare(spec: &TrainSpec) -> Result<Prepared, TrainError> {
    check(spec)?;
    let mut specs = vec![spec.inputs.as_str()];
    specs.extend(spec.outputs.as_deref());
    let table = load(&spec.data, &pick_specs(&specs), spec.filter.as_ref())?;
    let n_inputs = count_inputs(&table, spec)?;
    let scaling = standardise(&table, n_inputs, spec.constant_outputs)?;
    let d = table.dim();
    let samples = Samples::new(&table.values, d, &scaling);
    let holdout = spec
        .holdout
        .as_ref()
        .map(|h| load(h, &pick_names(&table.columns), spec.filter.as_ref()))
        .transpose()?
        .map(|h| Samples::new(&h.values, d, &scaling));
    Ok(Prepared {
        table,
        n_inputs,
        scaling,
        samples,
        holdout,
    })
}

/// Runs the pipeline; `done` is called after each (K, restart) run, `jobs` tells how many
/// there are before the first.
pub fn train(
    spec: &TrainSpec,
    jobs: &dyn Fn(usize),
    done: &(dyn Fn() + Sync),
) -> Result<Trained, TrainError> {
    let Prepared {
        table,
        n_inputs,
        scaling,
        samples,
        holdout,
    } = prepare(spec)?;
    let d = table.dim();
    jobs(spec.ks.len() * spec.settings.n_init);
    let grid = fit_grid(
        &samples,
        &spec.ks,
        &spec.settings,
        &scaling,
        holdout.as_ref(),
        done,
    )?;
    let chosen = choose(&grid, spec.select)?;
    let r = &grid[chosen];
    let mix = &r.fit.mixture;
    let finite = |v: &[f64]| v.iter().all(|x| x.is_finite());
    let ok = finite(&mix.weights)
        && finite(&mix.means)
        && finite(&mix.covariances)
        && r.train_mean_loglik.is_finite()
        && r.bic.is_finite()
        && r.holdout_mean_loglik.is_none_or(f64::is_finite);
    if !ok {
        return Err(TrainError::NonFiniteModel { k: r.k });
    }
    let file = GmmFile {
        format: FORMAT.to_owned(),
        task: spec.task.clone(),
        role: spec.role,
        columns: table.columns.clone(),
        inputs: table.columns[..n_inputs].to_vec(),
        outputs: table.columns[n_inputs..].to_vec(),
        scaling,
        k: r.k,
        weights: mix.weights.clone(),
        means: (0..mix.k).map(|c| mix.mean(c).to_vec()).collect(),
        covariances: (0..mix.k)
            .map(|c| mix.covariance(c).chunks(d).map(<[f64]>::to_vec).collect())
            .collect(),
        reg_covar: spec.settings.reg_covar,
        reg_units: spec.settings.reg_units,
        train_mean_loglik: r.train_mean_loglik,
        bic: r.bic,
        holdout_mean_loglik: r.holdout_mean_loglik,
        known: spec.known,
        data: DataSource {
            path: table.path.clone(),
            rows: table.rows,
            hash: table.hash.clone(),
        },
    };
    Ok(Trained { file, grid, chosen })
}

impl Trained {
    /// Mean per-sample log-likelihood (raw units) of the chosen mixture on the rows of `path`
    /// passing `filter`, with the model's columns.
    pub fn score_csv(
        &self,
        path: &std::path::Path,
        filter: Option<&RowFilter>,
    ) -> Result<f64, TrainError> {
        let t = load(path, &pick_names(&self.file.columns), filter)?;
        let samples = Samples::new(&t.values, t.dim(), &self.file.scaling);
        let mix = &self.grid[self.chosen].fit.mixture;
        Ok(log_likelihood(mix, &samples) / t.rows as f64 - log_jacobian(&self.file.scaling))
    }
}

/// How many of the table's columns are inputs (the inputs spec resolved alone).
fn count_inputs(table: &Table, spec: &TrainSpec) -> Result<usize, TrainError> {
    let header = &table.columns;
    let n = pick_specs(&[spec.inputs.as_str()])(header, &table.path)?.len();
    Ok(n)
}
