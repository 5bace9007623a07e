//! Expectation–maximisation for one K, with restarts (Dempster, Laird & Rubin 1977), following
//! scikit-learn's `GaussianMixture.fit` step for step: initial responsibilities (here k-means++
//! and Lloyd in the standardised space, [`super::kmeans`]), an initial M-step, then E- and
//! M-steps until the mean per-sample log-likelihood (the lower bound, computed in the E-step)
//! changes by less than `tol`, or `max_iter` rounds. Of `n_init` restarts the one with the
//! highest final lower bound is kept (ties: the first).
//!
//! Each restart starts from one of three initialisations ([`Start`]), and [`Init`] says which
//! restart uses which. They land on different local optima, and none is best everywhere on the
//! fixture's data: k-means on standardised features reaches optima 2–4 nats/sample higher than
//! the others on all-task data; k-means on raw units (scikit-learn's default, clustering on the
//! large-variance mass and force columns, i.e. on the parameter variation) is often better on
//! single-task data; K random samples as means (scikit-learn's `random_from_data`) reach
//! optima that split off whole variations where both k-means partitions cut across them.
//! The default cycles through the three; `docs/em-init.md` tabulates what each reaches on the
//! fixture against scikit-learn, on training and held-out rows.

use super::estep::{e_step, log_likelihood};
use super::kmeans::{kmeans, one_hot};
use super::mixture::Mixture;
use super::mstep::m_step;
use super::samples::{BLOCK, Samples};
use gmlmpc_codegen::gmm_file::{RegUnits, Scaling};
use rand_chacha::ChaCha8Rng;
use rand_core::{RngCore, SeedableRng};

/// How one restart's initial responsibilities are drawn.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Start<'a> {
    /// k-means++ and Lloyd with the distance `Σ_l metric_l (z_l − c_l)²`; the hard clusters
    /// are the responsibilities.
    KMeans(&'a [f64]),
    /// K distinct samples drawn uniformly, each the only member of its component (mean at the
    /// sample, covariance the regularisation alone; scikit-learn's `random_from_data`).
    Points,
}

/// The initialisation of each restart.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Init {
    /// k-means on standardised features (every feature weighs the same).
    Standardised,
    /// k-means on raw features (scikit-learn's default; large-variance columns dominate).
    Raw,
    /// K random samples as means.
    Points,
    /// Cycle: restart r uses standardised k-means, raw k-means and random samples for
    /// r mod 3 = 0, 1, 2.
    Cycle,
}

/// What [`Init`] resolves to for one restart.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StartKind {
    /// k-means in the standardised space.
    Standardised,
    /// k-means in raw units.
    Raw,
    /// Random samples.
    Points,
}

impl Init {
    /// The initialisation of restart `r`.
    pub fn start(self, r: usize) -> StartKind {
        match self {
            Init::Standardised => StartKind::Standardised,
            Init::Raw => StartKind::Raw,
            Init::Points => StartKind::Points,
            Init::Cycle => [StartKind::Standardised, StartKind::Raw, StartKind::Points][r % 3],
        }
    }
}

/// The k-means metrics of the standardised space: every feature alike, or raw units (weights
/// `s_j²`, so that distances are those between the raw features).
#[derive(Clone, Debug, PartialEq)]
pub struct KMeansMetrics {
    standardised: Vec<f64>,
    raw: Vec<f64>,
}

impl KMeansMetrics {
    /// The metrics for features standardised with `scaling`.
    pub fn new(scaling: &Scaling) -> Self {
        Self {
            standardised: vec![1.0; scaling.scale.len()],
            raw: scaling.scale.iter().map(|s| s * s).collect(),
        }
    }

    /// The start of a restart of kind `kind`.
    pub fn start(&self, kind: StartKind) -> Start<'_> {
        match kind {
            StartKind::Standardised => Start::KMeans(&self.standardised),
            StartKind::Raw => Start::KMeans(&self.raw),
            StartKind::Points => Start::Points,
        }
    }
}

/// EM settings (scikit-learn's names and meanings).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EmSettings {
    /// Restarts per K; the best lower bound is kept.
    pub n_init: usize,
    /// Added to every covariance diagonal, every M-step, in the units of `reg_units` (see
    /// [`super::scaling`]).
    pub reg_covar: f64,
    /// The units of `reg_covar`: raw (scikit-learn's) or standardised.
    pub reg_units: RegUnits,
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
            reg_units: RegUnits::Raw,
            tol: 1e-3,
            max_iter: 100,
            seed: 0,
            init: Init::Cycle,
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

/// One-hot responsibilities (block layout) of `k` distinct samples drawn uniformly (Floyd's
/// algorithm), sample `j`-th drawn the only member of component `j`.
fn random_points(samples: &Samples, k: usize, rng: &mut impl RngCore) -> Vec<f64> {
    let n = samples.n;
    let mut chosen: Vec<usize> = Vec::with_capacity(k);
    for j in n - k.min(n)..n {
        let t = (rng.next_u64() % (j as u64 + 1)) as usize;
        chosen.push(if chosen.contains(&t) { j } else { t });
    }
    let mut resp = vec![0.0; n * k];
    for (c, &i) in chosen.iter().enumerate() {
        let (b, r) = (i / BLOCK, i % BLOCK);
        let nb = (n - b * BLOCK).min(BLOCK);
        resp[b * BLOCK * k + c * nb + r] = 1.0;
    }
    resp
}

/// One EM run from `start` seeded with `seed`; `None` when a covariance stops being positive
/// definite (a [`Start::Points`] run needs `reg` > 0: its initial covariances are `reg` alone),
/// or when k-means rejects `k` or its metric ([`super::kmeans::KMeansError`]; the grid checks
/// both beforehand).
pub fn fit_once(
    samples: &Samples,
    start: Start<'_>,
    k: usize,
    reg: &[f64],
    settings: &EmSettings,
    seed: u64,
) -> Option<Fit> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut resp = match start {
        Start::KMeans(metric) => one_hot(&kmeans(samples, metric, k, &mut rng).ok()?, k),
        Start::Points => random_points(samples, k, &mut rng),
    };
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

/// Index of the highest of `lower_bounds` (`None`: a failed run), the first among equals: the
/// restart that [`best`] keeps.
pub fn best_index(lower_bounds: impl IntoIterator<Item = Option<f64>>) -> Option<usize> {
    lower_bounds
        .into_iter()
        .enumerate()
        .filter_map(|(i, b)| b.map(|b| (i, b)))
        .fold(None, |kept: Option<(usize, f64)>, (i, b)| match kept {
            Some((_, k)) if k >= b => kept,
            _ => Some((i, b)),
        })
        .map(|(i, _)| i)
}

/// The run with the highest lower bound, the first among equals.
pub fn best(mut runs: Vec<Option<Fit>>) -> Option<Fit> {
    let i = best_index(runs.iter().map(|f| f.as_ref().map(|f| f.lower_bound)))?;
    runs.swap_remove(i)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// K distinct samples, each the only member of its component, in block layout.
    #[test]
    fn random_points_are_distinct_one_hot_samples() {
        let (n, d, k) = (BLOCK + 5, 1, 7);
        let values: Vec<f64> = (0..n).map(|i| i as f64).collect();
        let scaling = Scaling {
            offset: vec![0.0],
            scale: vec![1.0],
        };
        let samples = Samples::new(&values, d, &scaling);
        for seed in 0..20 {
            let resp = random_points(&samples, k, &mut ChaCha8Rng::seed_from_u64(seed));
            let mut members = Vec::new();
            for (b, chunk) in resp.chunks(BLOCK * k).enumerate() {
                let nb = chunk.len() / k;
                for c in 0..k {
                    for i in 0..nb {
                        if chunk[c * nb + i] == 1.0 {
                            members.push((c, b * BLOCK + i));
                        }
                    }
                }
            }
            assert_eq!(resp.iter().sum::<f64>(), k as f64, "seed {seed}");
            members.sort();
            let comps: Vec<usize> = members.iter().map(|m| m.0).collect();
            assert_eq!(comps, (0..k).collect::<Vec<_>>(), "seed {seed}");
            let mut rows: Vec<usize> = members.iter().map(|m| m.1).collect();
            rows.dedup();
            assert_eq!(rows.len(), k, "seed {seed}");
        }
    }
}
