//! `models-gen train`: fit a Gaussian mixture to CSV columns and write a `gmlmpc-gmm/1` file.

use clap::{Args, ValueEnum};
use gmlmpc_codegen::gmm_file::{KnownEnvironment, RegUnits, Role};
use gmlmpc_models_gen::em::data::RowFilter;
use gmlmpc_models_gen::em::fit::{EmSettings, Init};
use gmlmpc_models_gen::em::grid::{Criterion, parse_k};
use gmlmpc_models_gen::em::scaling::ConstantOutputs;
use gmlmpc_models_gen::em::train::{TrainSpec, Trained, train};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::io::IsTerminal;
use std::path::PathBuf;
use std::time::{Duration, Instant};

/// The long help of `train` (semantics that a user must know).
pub const ABOUT: &str =
    "Fit a full-covariance Gaussian mixture by EM and write it as JSON (gmlmpc-gmm/1).

Features are standardised (mean 0, standard deviation 1) before fitting; the file stores that \
scaling and the mixture in the standardised space. A column with one value in every training \
row is an error, except an output under --constant-outputs keep: it is stored with offset its \
value and scale 1, so GMR predicts that value exactly. --reg-covar keeps scikit-learn's meaning by \
default: it is added to every covariance diagonal in RAW units, in every M-step including the \
initial one (in the standardised space that is reg / s_j^2 on the j-th diagonal entry, exactly); \
with --reg-units standardised it is added in the standardised space instead, a fraction reg of \
every column's variance (a raw 1e-6 is a 1 mm^2 blur on a task error that varies by tenths of a \
millimetre, and nothing on a force). \
Initialisation (--init): a full k-means (greedy k-means++ seeding, then Lloyd iterations to \
convergence) on standardised or on raw features ('raw' is scikit-learn's init_params='kmeans'), \
or K random samples as means, then one M-step from the hard assignments; the default 'cycle' \
takes the three by turns over the restarts (docs/em-init.md compares the kinds on the EM \
fixture). Of the \
--n-init restarts per K the one with the best final lower bound is kept. Log-likelihoods and BIC are reported \
in raw units. The same seed gives the same file for any number of threads.";

/// Arguments of `models-gen train` (see [`ABOUT`]).
#[derive(Args, Debug)]
pub struct TrainArgs {
    /// Training data: CSV with a header; columns not selected are ignored.
    pub data: PathBuf,
    /// Input (e_x) columns: comma-separated names or globs, e.g. 'ee_*,base_*'.
    #[arg(long)]
    pub inputs: String,
    /// Output (environment parameter) columns, e.g. 'mass,Ixx,Iyy,Izz,Fx,Fy,Fz'. Omit for a
    /// GMM_B over the inputs only.
    #[arg(long)]
    pub outputs: Option<String>,
    /// An output column with one value in every training row: 'refuse' (an error naming it)
    /// or 'keep' it with offset its value and scale 1, so its variance is --reg-covar, its
    /// cross-covariances 0 and GMR predicts the constant exactly (for banks whose files share
    /// their outputs while a task does not vary one, e.g. a pushed cube's inertia). A constant
    /// input is always an error.
    #[arg(long, value_enum, default_value_t = ConstantOutputsArg::Refuse)]
    pub constant_outputs: ConstantOutputsArg,
    /// Keep only rows where COLUMN equals VALUE (training and held-out), e.g. 'task=0'.
    #[arg(long, value_name = "COLUMN=VALUE")]
    pub filter: Option<String>,
    /// Number of components: one ('4'), an inclusive range ('1..8') or a list ('2,4,6').
    #[arg(long, default_value = "1..8")]
    pub k: String,
    /// How K is chosen on the grid.
    #[arg(long, value_enum, default_value_t = Select::Bic)]
    pub select: Select,
    /// Held-out CSV (same columns): its mean log-likelihood is recorded, and used by
    /// '--select holdout'.
    #[arg(long)]
    pub holdout: Option<PathBuf>,
    /// EM restarts per K; the one with the best final lower bound is kept.
    #[arg(long, default_value_t = 3)]
    pub n_init: usize,
    /// Added to every covariance diagonal, in the units of --reg-units.
    #[arg(long, default_value_t = 1e-6)]
    pub reg_covar: f64,
    /// The units of --reg-covar: 'raw' (scikit-learn semantics) or 'standardised' (a fraction
    /// of each column's variance over the training rows).
    #[arg(long, value_enum, default_value_t = RegUnitsArg::Raw)]
    pub reg_units: RegUnitsArg,
    /// Stop when the mean per-sample log-likelihood changes by less than this.
    #[arg(long, default_value_t = 1e-3)]
    pub tol: f64,
    /// Cap on EM iterations per restart.
    #[arg(long, default_value_t = 100)]
    pub max_iter: usize,
    /// How each restart is initialised: k-means on standardised features, k-means in raw units
    /// (scikit-learn's default), K random samples as means, or cycle through the three.
    #[arg(long, value_enum, default_value_t = InitArg::Cycle)]
    pub init: InitArg,
    /// Seed of the initialisation; equal seeds give identical files.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Task name written to the file.
    #[arg(long)]
    pub task: String,
    /// Role written to the file [default: gmm_a with --outputs, gmm_b without].
    #[arg(long, value_enum)]
    pub role: Option<RoleArg>,
    /// The task's known damping b (kg/s), for eq. (7).
    #[arg(long, default_value_t = 0.0)]
    pub damping: f64,
    /// The task's known stiffness κ (kg/s²), for eq. (7).
    #[arg(long, default_value_t = 0.0)]
    pub stiffness: f64,
    /// Where to write the model file.
    #[arg(long)]
    pub out: PathBuf,
    /// Print no progress bar and no summary.
    #[arg(long, short)]
    pub quiet: bool,
}

/// `--constant-outputs`.
#[derive(Clone, Copy, Debug, ValueEnum)]
pub enum ConstantOutputsArg {
    /// A constant output column is an error.
    Refuse,
    /// A constant output column is kept and predicted exactly.
    Keep,
}

/// `--select`.
#[derive(Clone, Copy, Debug, ValueEnum)]
pub enum Select {
    /// Lowest Bayesian information criterion on the training rows.
    Bic,
    /// Highest mean log-likelihood on the --holdout rows.
    Holdout,
}

/// `--init`.
#[derive(Clone, Copy, Debug, ValueEnum)]
pub enum InitArg {
    /// k-means on standardised features.
    Standardised,
    /// k-means on raw features: scikit-learn's `init_params='kmeans'`.
    Raw,
    /// K random samples as means (scikit-learn's `random_from_data`).
    Points,
    /// Cycle over the restarts: standardised, raw, points.
    Cycle,
}

/// `--reg-units`.
#[derive(Clone, Copy, Debug, ValueEnum)]
pub enum RegUnitsArg {
    /// Raw units: scikit-learn's `reg_covar`.
    Raw,
    /// The standardised space: a fraction of each column's variance.
    Standardised,
}

/// `--role`.
#[derive(Clone, Copy, Debug, ValueEnum)]
#[value(rename_all = "snake_case")]
pub enum RoleArg {
    /// A task's GMM_A over [e_x, a].
    GmmA,
    /// A task's GMM_B over e_x.
    GmmB,
    /// The single all-task mixture.
    Single,
}

impl TrainArgs {
    fn spec(&self) -> Result<TrainSpec, String> {
        let role = match (self.role, &self.outputs) {
            (Some(RoleArg::GmmA), _) => Role::GmmA,
            (Some(RoleArg::GmmB), _) => Role::GmmB,
            (Some(RoleArg::Single), _) => Role::Single,
            (None, Some(_)) => Role::GmmA,
            (None, None) => Role::GmmB,
        };
        if role == Role::GmmB && self.outputs.is_some() {
            return Err("--role gmm_b takes no --outputs".into());
        }
        if role != Role::GmmB && self.outputs.is_none() {
            return Err("--role gmm_a and single need --outputs".into());
        }
        if !(self.damping.is_finite() && self.stiffness.is_finite()) {
            return Err("--damping and --stiffness must be finite".into());
        }
        Ok(TrainSpec {
            data: self.data.clone(),
            inputs: self.inputs.clone(),
            outputs: self.outputs.clone(),
            constant_outputs: match self.constant_outputs {
                ConstantOutputsArg::Refuse => ConstantOutputs::Refuse,
                ConstantOutputsArg::Keep => ConstantOutputs::Keep,
            },
            filter: self
                .filter
                .as_deref()
                .map(RowFilter::parse)
                .transpose()
                .map_err(|e| e.to_string())?,
            holdout: self.holdout.clone(),
            ks: parse_k(&self.k)?,
            select: match self.select {
                Select::Bic => Criterion::Bic,
                Select::Holdout => Criterion::Holdout,
            },
            settings: EmSettings {
                n_init: self.n_init,
                reg_covar: self.reg_covar,
                reg_units: match self.reg_units {
                    RegUnitsArg::Raw => RegUnits::Raw,
                    RegUnitsArg::Standardised => RegUnits::Standardised,
                },
                tol: self.tol,
                max_iter: self.max_iter,
                seed: self.seed,
                init: match self.init {
                    InitArg::Standardised => Init::Standardised,
                    InitArg::Raw => Init::Raw,
                    InitArg::Points => Init::Points,
                    InitArg::Cycle => Init::Cycle,
                },
            },
            task: self.task.clone(),
            role,
            known: KnownEnvironment {
                damping: self.damping,
                stiffness: self.stiffness,
            },
        })
    }
}

/// Runs `train`; the error is one line for the caller to print.
pub fn run(args: &TrainArgs) -> Result<(), String> {
    let spec = args.spec()?;
    // A bar on a terminal only, and only once the run has taken a second.
    let bar = ProgressBar::with_draw_target(None, ProgressDrawTarget::hidden());
    bar.set_style(
        ProgressStyle::with_template("EM fits {bar:30} {pos}/{len} [{elapsed}]")
            .map_err(|e| e.to_string())?,
    );
    let tty = !args.quiet && std::io::stderr().is_terminal();
    let start = Instant::now();
    let done = || {
        bar.inc(1);
        if tty && bar.is_hidden() && start.elapsed() > Duration::from_secs(1) {
            bar.set_draw_target(ProgressDrawTarget::stderr());
        }
    };
    let trained = train(&spec, &|n| bar.set_length(n as u64), &done).map_err(|e| e.to_string())?;
    bar.finish_and_clear();
    let json = serde_json::to_string_pretty(&trained.file).map_err(|e| e.to_string())?;
    std::fs::write(&args.out, json + "\n")
        .map_err(|e| format!("{}: cannot write: {e}", args.out.display()))?;
    if !args.quiet {
        summary(&trained, start.elapsed());
    }
    Ok(())
}

/// The grid table on stderr.
fn summary(t: &Trained, elapsed: Duration) {
    eprintln!("   K  train_mean_loglik            bic  holdout_mean_loglik  iter  converged");
    for (i, r) in t.grid.iter().enumerate() {
        let h = r
            .holdout_mean_loglik
            .map_or("-".into(), |h| format!("{h:.4}"));
        eprintln!(
            "{} {:2}  {:17.4}  {:13.1}  {:>19}  {:4}  {}",
            if i == t.chosen { '*' } else { ' ' },
            r.k,
            r.train_mean_loglik,
            r.bic,
            h,
            r.fit.n_iter,
            r.fit.converged
        );
    }
    eprintln!(
        "chose K = {} for task '{}' ({} rows, {} columns) in {:.2} s",
        t.file.k,
        t.file.task,
        t.file.data.rows,
        t.file.columns.len(),
        elapsed.as_secs_f64()
    );
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn k_grid_forms() {
        assert_eq!(parse_k("4"), Ok(vec![4]));
        assert_eq!(parse_k("1..4"), Ok(vec![1, 2, 3, 4]));
        assert_eq!(parse_k("1..=3"), Ok(vec![1, 2, 3]));
        assert_eq!(parse_k("2, 4,6"), Ok(vec![2, 4, 6]));
        for bad in ["0", "4..1", "a", "", "1..", "-1"] {
            assert!(parse_k(bad).is_err(), "{bad}");
        }
    }
}
