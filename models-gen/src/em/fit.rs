//! Expectation–maximisation for one K, with restarts (Dempster, Laird & Rubin 1977), following
//! scikit-learn's `GaussianMixture.fit` step for step: initial responsibilities (here k-means++
//! and Lloyd in the standardised space, [`super::kmeans`]), an initial M-step, then E- and
//! M-steps until the mean per-sample log-likelihood (the lower bound, computed in the E-step)
//! changes by less than `tol`, or `max_iter` rounds. Of `n_init` restarts the one with the
//! highest final lower bound is kept (ties: the first).
//!
//! k-means can cluster in the standardised space or in raw units ([`Init`]): on the fixture's
//! all-task data the standardised clusters reach optima 2–4 nats/sample higher than raw ones,
//! while on single-task data the raw ones (dominated by mass and force, i.e. by the parameter
//! variation) are often better; the default alternates between the two over the restarts.

use super::estep::{e_step, log_likelihood};
use super::kmeans::{kmeans, one_hot};
use super::mixture::Mixture;
use super::mstep::m_step;
use super::samples::Samples;
use rand_chacha::ChaCha8Rng;
use rand_core::SeedableRng;

/// The space k-means initialises in.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Init {
    /// k-means on standardised features (every feature weighs the same).
    Standardised,
    /// k-means on raw features (scikit-learn's default; large-variance columns dominate).
    Raw,
    /// Alternate: even restarts standardised, odd restarts raw.
    Both,
}

impl Init {
    /// Whether restart `r` clusters in raw units.
    pub fn raw_metric(self, r: usize) -> bool {
        match self {
            Init::Standardised => false,
            Init::Raw => true,
            Init::Both => r % 2 == 1,
        }
    }
}

/// EM settings (scikit-learn's names and meanings).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EmSettings {
    /// Restarts per K; the best lower bound is kept.
    pub n_init: usize,
    /// Added to every covariance diagonal in raw units, every M-step (see [`super::scaling`]).
    pub reg_covar: f64,
    /// Convergence threshold on the change of the mean per-sample log-likelihood.
    pub tol: f64,
    /// Cap on EM iterations per restart.
    pub max_iter: usize,
    /// Seed of all randomness; results are a function of it (and the data) only.
    pub seed: u64,
    /// The k-means space of each restart.
    pub init: Init,
}

impl Default for EmSettings {
    /// scikit-learn's defaults, with the fixture's `n_init = 3`.
    fn default() -> Self {
        Self {
            n_init: 3,
            reg_covar: 1e-6,
            tol: 1e-3,
            max_iter: 100,
            seed: 0,
            init: Init::Both,
        }
    }
}

/// One EM run's result (standardised space).
#[derive(Clone, Debug)]
pub struct Fit {
    /// The fitted mixture.
    pub mixture: Mixture,
    /// The last E-step's mean per-sample log-likelihood (standardised units).
    pub lower_bound: f64,
    /// Mean per-sample log-likelihood of the returned mixture (standardised units).
    pub mean_loglik: f64,
    /// EM iterations performed.
    pub n_iter: usize,
    /// Whether `tol` was reached within `max_iter`.
    pub converged: bool,
}

/// SplitMix64 finaliser: decorrelates the per-(K, restart) seeds.
fn mix64(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// The seed of restart `r` at `k` components: a function of `(seed, k, r)` only, so the order in
/// which restarts run (rayon) does not matter.
pub fn restart_seed(seed: u64, k: usize, r: usize) -> u64 {
    mix64(mix64(mix64(seed) ^ k as u64) ^ r as u64)
}

/// One EM run from k-means++ (distance `Σ_l metric_l (z_l − c_l)²`) seeded with `seed`; `None` when a covariance stops being positive
/// definite.
pub fn fit_once(
    samples: &Samples,
    metric: &[f64],
    k: usize,
    reg: &[f64],
    settings: &EmSettings,
    seed: u64,
) -> Option<Fit> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut resp = one_hot(&kmeans(samples, metric, k, &mut rng), k);
    let mut mixture = m_step(samples, &resp, k, reg)?;
    let n = samples.n as f64;
    let mut lower_bound = f64::NEG_INFINITY;
    let mut converged = false;
    let mut n_iter = 0;
    for it in 1..=settings.max_iter {
        let prev = lower_bound;
        lower_bound = e_step(&mixture, samples, &mut resp) / n;
        mixture = m_step(samples, &resp, k, reg)?;
        n_iter = it;
        if (lower_bound - prev).abs() < settings.tol {
            converged = true;
            break;
        }
    }
    let mean_loglik = log_likelihood(&mixture, samples) / n;
    Some(Fit {
        mixture,
        lower_bound,
        mean_loglik,
        n_iter,
        converged,
    })
}

/// The run with the highest lower bound, the first among equals.
pub fn best(runs: Vec<Option<Fit>>) -> Option<Fit> {
    runs.into_iter()
        .flatten()
        .fold(None, |b: Option<Fit>, f| match b {
            Some(b) if b.lower_bound >= f.lower_bound => Some(b),
            _ => Some(f),
        })
}
