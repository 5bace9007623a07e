//! The grid over K and the choice of K: by the Bayesian information criterion on the training
//! rows (Schwarz 1978), or by the mean log-likelihood of held-out rows.
//!
//! All (K, restart) runs of the grid are independent jobs run in parallel with rayon; each
//! draws from its own seed ([`restart_seed`]), so the result does not depend on scheduling.

use super::error::TrainError;
use super::estep::log_likelihood;
use super::fit::{EmSettings, Fit, KMeansMetrics, best, fit_once, restart_seed};
use super::samples::Samples;
use super::scaling::{log_jacobian, scaled_reg};
use gmlmpc_codegen::gmm_file::Scaling;
use rayon::prelude::*;

/// How K is chosen.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Criterion {
    /// Lowest BIC on the training rows.
    Bic,
    /// Highest mean log-likelihood on the held-out rows.
    Holdout,
}

/// The kept fit at one K and its scores, in raw units.
#[derive(Clone, Debug)]
pub struct KResult {
    /// Number of components.
    pub k: usize,
    /// The best restart.
    pub fit: Fit,
    /// Mean per-sample log-likelihood of the training rows (raw units).
    pub train_mean_loglik: f64,
    /// BIC on the training rows (raw units).
    pub bic: f64,
    /// Mean per-sample log-likelihood of the held-out rows (raw units), when given.
    pub holdout_mean_loglik: Option<f64>,
    /// EM iterations summed over all restarts at this K.
    pub total_iter: usize,
}

/// Free parameters of a full-covariance mixture: `K·d(d+1)/2 + K·d + K − 1`.
pub fn n_parameters(k: usize, d: usize) -> usize {
    k * d * (d + 1) / 2 + k * d + k - 1
}

/// The fewest rows a K-component fit accepts: the `d(d+3)/2` parameters of one Gaussian, and
/// `d + 1` rows per component (the least for non-singular sample covariances).
///
/// Larger K may have more parameters than rows in all, as in scikit-learn and the fixture's
/// per-task grids; BIC penalises them.
pub fn min_rows(k: usize, d: usize) -> usize {
    n_parameters(1, d).max(k * (d + 1))
}

/// `−2·n·mean_loglik + p·ln n`.
pub fn bic(mean_loglik: f64, n: usize, k: usize, d: usize) -> f64 {
    -2.0 * n as f64 * mean_loglik + n_parameters(k, d) as f64 * (n as f64).ln()
}

/// Fits every K of `ks` to `samples`, standardised with `scaling` (which gives the raw-unit
/// regularisation, the raw k-means metric and the Jacobian to report raw log-likelihoods). `done` is called after each (K, restart) run.
pub fn fit_grid(
    samples: &Samples,
    ks: &[usize],
    settings: &EmSettings,
    scaling: &Scaling,
    holdout: Option<&Samples>,
    done: &(dyn Fn() + Sync),
) -> Result<Vec<KResult>, TrainError> {
    let (n, d) = (samples.n, samples.d);
    for &k in ks {
        if k == 0 {
            return Err(TrainError::Setting("K must be at least 1".into()));
        }
        let needed = min_rows(k, d);
        if n < needed {
            return Err(TrainError::TooFewRows {
                rows: n,
                needed,
                k,
                d,
            });
        }
    }
    let restarts = settings.n_init.max(1);
    let metrics = KMeansMetrics::new(scaling);
    let reg = scaled_reg(settings.reg_covar, settings.reg_units, scaling);
    let log_jacobian = log_jacobian(scaling);
    let jobs: Vec<(usize, usize)> = ks
        .iter()
        .flat_map(|&k| (0..restarts).map(move |r| (k, r)))
        .collect();
    let mut runs: Vec<Option<Fit>> = jobs
        .par_iter()
        .map(|&(k, r)| {
            let f = fit_once(
                samples,
                metrics.start(settings.init.start(r)),
                k,
                &reg,
                settings,
                restart_seed(settings.seed, k, r),
            );
            done();
            f
        })
        .collect();
    let mut out = Vec::with_capacity(ks.len());
    for (g, &k) in ks.iter().enumerate().rev() {
        let group = runs.split_off(g * restarts);
        let total_iter = group.iter().flatten().map(|f| f.n_iter).sum();
        let fit = best(group).ok_or(TrainError::NotPositiveDefinite { k })?;
        let train_mean_loglik = fit.mean_loglik - log_jacobian;
        let holdout_mean_loglik =
            holdout.map(|h| log_likelihood(&fit.mixture, h) / h.n as f64 - log_jacobian);
        out.push(KResult {
            k,
            bic: bic(train_mean_loglik, n, k, d),
            fit,
            train_mean_loglik,
            holdout_mean_loglik,
            total_iter,
        });
    }
    out.reverse();
    Ok(out)
}

/// Index of the chosen K in `results` (the first among equals).
pub fn choose(results: &[KResult], criterion: Criterion) -> Result<usize, TrainError> {
    let score = |r: &KResult| match criterion {
        Criterion::Bic => Some(-r.bic),
        Criterion::Holdout => r.holdout_mean_loglik,
    };
    let mut chosen: Option<(usize, f64)> = None;
    for (i, r) in results.iter().enumerate() {
        let s = score(r).ok_or_else(|| {
            TrainError::Setting("selection by held-out likelihood needs --holdout FILE.csv".into())
        })?;
        if chosen.is_none_or(|(_, b)| s > b) {
            chosen = Some((i, s));
        }
    }
    chosen
        .map(|(i, _)| i)
        .ok_or_else(|| TrainError::Setting("the K grid is empty".into()))
}

/// Parses `--k`: `4`, `1..8` (inclusive) or `2,4,6`.
pub fn parse_k(s: &str) -> Result<Vec<usize>, String> {
    let bad = || format!("--k '{s}' is not a number, a range A..B or a list A,B,C of K ≥ 1");
    let num = |t: &str| {
        t.trim()
            .parse::<usize>()
            .ok()
            .filter(|&k| k >= 1)
            .ok_or_else(bad)
    };
    if let Some((a, b)) = s.split_once("..") {
        let (a, b) = (num(a)?, num(b.trim_start_matches('='))?);
        if a > b {
            return Err(bad());
        }
        Ok((a..=b).collect())
    } else {
        s.split(',').map(num).collect()
    }
}
