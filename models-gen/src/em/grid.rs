//! The grid over K and the choice of K: by the Bayesian information criterion on the training
//! rows (Schwarz 1978), or by the mean log-likelihood of held-out rows.
//!
//! All (K, restart) runs of the grid are independent jobs run in parallel with rayon; each
//! draws from its own seed ([`restart_seed`]), so the result does not depend on scheduling.

use super::error::TrainError;
use super::estep::log_likelihood;
use super::fit::{EmSettings, Fit, best, fit_once, restart_seed};
use super::samples::Samples;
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
}

/// Free parameters of a full-covariance mixture: `K·d(d+1)/2 + K·d + K − 1`.
pub fn n_parameters(k: usize, d: usize) -> usize {
    k * d * (d + 1) / 2 + k * d + k - 1
}

/// `−2·n·mean_loglik + p·ln n`.
pub fn bic(mean_loglik: f64, n: usize, k: usize, d: usize) -> f64 {
    -2.0 * n as f64 * mean_loglik + n_parameters(k, d) as f64 * (n as f64).ln()
}

/// Fits every K of `ks`; `log_jacobian` (`Σ log s_j`) turns standardised log-likelihoods into
/// raw ones. `done` is called after each (K, restart) run.
pub fn fit_grid(
    samples: &Samples,
    ks: &[usize],
    reg: &[f64],
    settings: &EmSettings,
    log_jacobian: f64,
    holdout: Option<&Samples>,
    done: &(dyn Fn() + Sync),
) -> Result<Vec<KResult>, TrainError> {
    let (n, d) = (samples.n, samples.d);
    for &k in ks {
        if k == 0 {
            return Err(TrainError::Setting("K must be at least 1".into()));
        }
        let params = n_parameters(k, d);
        if n < params {
            return Err(TrainError::TooFewRows {
                rows: n,
                params,
                k,
                d,
            });
        }
    }
    let restarts = settings.n_init.max(1);
    let jobs: Vec<(usize, usize)> = ks
        .iter()
        .flat_map(|&k| (0..restarts).map(move |r| (k, r)))
        .collect();
    let mut runs: Vec<Option<Fit>> = jobs
        .par_iter()
        .map(|&(k, r)| {
            let f = fit_once(samples, k, reg, settings, restart_seed(settings.seed, k, r));
            done();
            f
        })
        .collect();
    let mut out = Vec::with_capacity(ks.len());
    for (g, &k) in ks.iter().enumerate().rev() {
        let group = runs.split_off(g * restarts);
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
