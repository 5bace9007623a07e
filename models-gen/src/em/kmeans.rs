//! Initialisation: greedy k-means++ seeding (Arthur & Vassilvitskii 2007, with `2 + ⌊ln K⌋`
//! candidates per centre as in scikit-learn) followed by Lloyd iterations until no assignment
//! changes, the centres stop moving ([`LLOYD_TOL`]) or [`LLOYD_MAX_ITER`] rounds, all in the
//! standardised space under a per-feature metric. The hard assignments become one-hot
//! responsibilities for the initial M-step.
//!
//! With the raw-unit metric (`s_j²`, [`super::fit::KMeansMetrics`]) this is scikit-learn's
//! `GaussianMixture(init_params='kmeans')`: a full `KMeans(n_init=1)` on the raw features
//! (k-means++ then Lloyd to convergence, same tolerance and cap), its labels giving the first
//! M-step. The one difference: a cluster that Lloyd empties keeps its centre here, where
//! scikit-learn moves it to the farthest sample (k-means++ seeding makes that rare: in none of
//! the 2352 k-means runs of `examples/em_restarts.rs` on the EM fixture did a cluster empty).

use super::samples::{BLOCK, Samples};
use multiversion::multiversion;
use rand_core::RngCore;
use thiserror::Error;

/// Cap on Lloyd rounds after seeding (scikit-learn's `KMeans(max_iter=300)`). On the EM
/// fixture's all_ex_a, task1_ex_a and task0_ex (24 restarts, K = 2..8) raw-unit Lloyd stopped
/// within 80 rounds; one of the 504 standardised runs reached the former cap of 100.
pub const LLOYD_MAX_ITER: usize = 300;

/// Lloyd's relative tolerance on the centres' movement (scikit-learn's `KMeans(tol=1e-4)`).
pub const LLOYD_TOL: f64 = 1e-4;

/// A uniform draw in `[0, 1)` with 53 random bits.
fn uniform(rng: &mut impl RngCore) -> f64 {
    (rng.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
}

/// `out[i] = Σ_l w_l (z_il − p_l)²` for every sample, in sample order (compiled per
/// instruction set, see [`super::kernel`]).
#[multiversion(targets("x86_64+avx512f+avx512vl+fma", "x86_64+avx2+fma"))]
fn dist2_to(samples: &Samples, w: &[f64], p: &[f64], out: &mut [f64]) {
    let d = samples.d;
    for (b, zb) in samples.blocks().enumerate() {
        let nb = zb.len() / d;
        let o = &mut out[b * BLOCK..][..nb];
        o.fill(0.0);
        for l in 0..d {
            for (oi, zi) in o.iter_mut().zip(&zb[l * nb..][..nb]) {
                let t = zi - p[l];
                *oi += w[l] * t * t;
            }
        }
    }
}

/// Index `i` with probability `w_i / Σ w`.
fn draw(weights: &[f64], rng: &mut impl RngCore) -> usize {
    let total: f64 = weights.iter().sum();
    let target = uniform(rng) * total;
    let mut acc = 0.0;
    for (i, w) in weights.iter().enumerate() {
        acc += w;
        if acc > target {
            return i;
        }
    }
    weights.len() - 1
}

/// Why k-means cannot run on its input.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Error)]
pub enum KMeansError {
    /// K is 0, or larger than the number of samples.
    #[error("k-means needs 1 ≤ K ≤ {n} (the number of samples), not K = {k}")]
    ClusterCount {
        /// Clusters asked for.
        k: usize,
        /// Samples.
        n: usize,
    },
    /// The metric does not have one finite weight ≥ 0 per feature, at least one of them > 0.
    #[error("the k-means metric needs {d} finite weights ≥ 0, not all 0")]
    Metric {
        /// Features.
        d: usize,
    },
}

/// Cluster labels (one per sample, in order) from k-means++ seeding and Lloyd iterations
/// under the distance `Σ_l w_l (z_l − c_l)²`.
///
/// Deterministic for a given `rng` state: the same seed gives the same labels.
pub fn kmeans(
    samples: &Samples,
    w: &[f64],
    k: usize,
    rng: &mut impl RngCore,
) -> Result<Vec<usize>, KMeansError> {
    let (n, d) = (samples.n, samples.d);
    if k == 0 || k > n {
        return Err(KMeansError::ClusterCount { k, n });
    }
    if w.len() != d || !w.iter().all(|w| w.is_finite() && *w >= 0.0) || !w.iter().any(|w| *w > 0.0)
    {
        return Err(KMeansError::Metric { d });
    }
    let mut centers = Vec::with_capacity(k * d);
    let first = (uniform(rng) * n as f64) as usize;
    centers.extend(samples.row(first.min(n - 1)));
    let mut closest = vec![0.0; n];
    dist2_to(samples, w, &centers, &mut closest);
    let trials = 2 + (k as f64).ln() as usize;
    let mut cand_d2 = vec![0.0; n];
    let mut best_d2 = vec![0.0; n];
    for _ in 1..k {
        let mut best: Option<(f64, Vec<f64>)> = None;
        for _ in 0..trials {
            let p = samples.row(draw(&closest, rng));
            dist2_to(samples, w, &p, &mut cand_d2);
            cand_d2
                .iter_mut()
                .zip(&closest)
                .for_each(|(c, o)| *c = c.min(*o));
            let pot: f64 = cand_d2.iter().sum();
            if best.as_ref().is_none_or(|(bp, _)| pot < *bp) {
                best = Some((pot, p));
                best_d2.copy_from_slice(&cand_d2);
            }
        }
        if let Some((_, p)) = best {
            centers.extend(p);
            closest.copy_from_slice(&best_d2);
        }
    }
    Ok(lloyd(samples, w, k, centers))
}

/// Lloyd's algorithm from `centers`, stopped as scikit-learn's `KMeans` stops: when no
/// assignment changes, or when the centres move by at most [`LLOYD_TOL`] times the mean feature
/// variance under the metric (`Σ_c Σ_l w_l Δc_l²`; the standardised features have variance 1,
/// so the mean is that of `w`), after which the samples are assigned to the final centres.
/// The cluster sums are updated by the samples that changed cluster only. An emptied cluster
/// keeps its centre.
fn lloyd(samples: &Samples, w: &[f64], k: usize, mut centers: Vec<f64>) -> Vec<usize> {
    let (n, d) = (samples.n, samples.d);
    let tol = LLOYD_TOL * w.iter().sum::<f64>() / d as f64;
    let mut labels = vec![usize::MAX; n];
    let mut next = vec![0; n];
    let mut score = vec![0.0; n];
    let mut sums = vec![0.0; k * d];
    let mut counts = vec![0usize; k];
    for _ in 0..LLOYD_MAX_ITER {
        assign(samples, w, k, &centers, &mut next, &mut score);
        if next == labels {
            break;
        }
        for (b, zb) in samples.blocks().enumerate() {
            let nb = zb.len() / d;
            let moved = labels[b * BLOCK..][..nb]
                .iter()
                .zip(&next[b * BLOCK..][..nb])
                .enumerate()
                .filter(|(_, (old, new))| old != new);
            for (i, (&old, &new)) in moved {
                if old != usize::MAX {
                    counts[old] -= 1;
                    for l in 0..d {
                        sums[old * d + l] -= zb[l * nb + i];
                    }
                }
                counts[new] += 1;
                for l in 0..d {
                    sums[new * d + l] += zb[l * nb + i];
                }
            }
        }
        labels.copy_from_slice(&next);
        let mut shift = 0.0;
        for c in 0..k {
            if counts[c] > 0 {
                for l in 0..d {
                    let new = sums[c * d + l] / counts[c] as f64;
                    shift += w[l] * (new - centers[c * d + l]).powi(2);
                    centers[c * d + l] = new;
                }
            }
        }
        if shift <= tol {
            assign(samples, w, k, &centers, &mut labels, &mut score);
            break;
        }
    }
    labels
}

/// Labels of the nearest centre (the first among equals), with `score` (`n` values) as
/// scratch. The nearest centre minimises `‖c‖²_w − 2 zᵀ(w ⊙ c)` (the distance less the
/// sample's own `‖z‖²_w`, which all centres share): one multiply-add per sample, feature and
/// centre. Compiled per instruction set ([`super::kernel`]).
#[multiversion(targets("x86_64+avx512f+avx512vl+fma", "x86_64+avx2+fma"))]
fn assign(
    samples: &Samples,
    w: &[f64],
    k: usize,
    centers: &[f64],
    labels: &mut [usize],
    score: &mut [f64],
) {
    let d = samples.d;
    let scaled: Vec<f64> = centers
        .iter()
        .enumerate()
        .map(|(j, c)| -2.0 * w[j % d] * c)
        .collect();
    let norms: Vec<f64> = centers
        .chunks_exact(d)
        .map(|c| c.iter().zip(w).map(|(c, w)| w * c * c).sum())
        .collect();
    let mut acc = [0.0; BLOCK];
    for (b, zb) in samples.blocks().enumerate() {
        let nb = zb.len() / d;
        let (lb, sb) = (
            &mut labels[b * BLOCK..][..nb],
            &mut score[b * BLOCK..][..nb],
        );
        for c in 0..k {
            let a = &mut acc[..nb];
            a.fill(norms[c]);
            for (l, f) in scaled[c * d..][..d].iter().enumerate() {
                for (ai, zi) in a.iter_mut().zip(&zb[l * nb..][..nb]) {
                    *ai += f * zi;
                }
            }
            for ((li, si), ai) in lb.iter_mut().zip(sb.iter_mut()).zip(a.iter()) {
                if c == 0 || *ai < *si {
                    *si = *ai;
                    *li = c;
                }
            }
        }
    }
}

/// One-hot responsibilities in block layout for `labels`.
pub fn one_hot(labels: &[usize], k: usize) -> Vec<f64> {
    let n = labels.len();
    let mut resp = vec![0.0; n * k];
    for (b, chunk) in resp.chunks_mut(BLOCK * k).enumerate() {
        let nb = chunk.len() / k;
        for i in 0..nb {
            chunk[labels[b * BLOCK + i] * nb + i] = 1.0;
        }
    }
    resp
}

#[cfg(test)]
mod tests {
    use super::*;
    use gmlmpc_codegen::gmm_file::Scaling;
    use rand_chacha::ChaCha8Rng;
    use rand_core::SeedableRng;

    /// Three well-separated blobs are found exactly, whatever the seed.
    #[test]
    fn separates_three_blobs() {
        let d = 2;
        let centres = [[0.0, 0.0], [10.0, 0.0], [0.0, 10.0]];
        let n = 300;
        let pts: Vec<f64> = (0..n)
            .flat_map(|i| {
                let c = centres[i % 3];
                let e = (
                    (i * 7919 % 101) as f64 / 101.0 - 0.5,
                    (i * 104_729 % 97) as f64 / 97.0 - 0.5,
                );
                [c[0] + e.0, c[1] + e.1]
            })
            .collect();
        let samples = Samples::new(
            &pts,
            d,
            &Scaling {
                offset: vec![0.0; d],
                scale: vec![1.0; d],
            },
        );
        for seed in 0..5 {
            let labels = kmeans(
                &samples,
                &[1.0, 1.0],
                3,
                &mut ChaCha8Rng::seed_from_u64(seed),
            )
            .expect("valid input");
            for i in 0..n {
                assert_eq!(labels[i], labels[i % 3], "seed {seed}, sample {i}");
            }
            assert_ne!(labels[0], labels[1]);
            assert_ne!(labels[1], labels[2]);
            assert_ne!(labels[0], labels[2]);
        }
        let resp = one_hot(&[0, 1, 1], 2);
        assert_eq!(resp, [1.0, 0.0, 0.0, 0.0, 1.0, 1.0]);
    }

    /// `n` points of four overlapping uniform blobs in 3 dimensions, unscaled.
    fn overlapping(n: usize) -> Samples {
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let pts: Vec<f64> = (0..n)
            .flat_map(|i| {
                let c = [(i % 2) as f64, (i / 2 % 2) as f64, 0.0];
                c.map(|c| 1.5 * c + uniform(&mut rng) * 2.0)
            })
            .collect();
        let unit = Scaling {
            offset: vec![0.0; 3],
            scale: vec![1.0; 3],
        };
        Samples::new(&pts, 3, &unit)
    }

    /// Squared distances of sample `i` to the means of the clusters that `labels` form.
    fn distances_to_cluster_means(
        s: &Samples,
        w: &[f64],
        labels: &[usize],
        k: usize,
        i: usize,
    ) -> Vec<f64> {
        let d = s.d;
        let mut sums = vec![0.0; k * d];
        let mut counts = vec![0.0; k];
        for (j, &c) in labels.iter().enumerate() {
            counts[c] += 1.0;
            for (l, x) in s.row(j).iter().enumerate() {
                sums[c * d + l] += x;
            }
        }
        let x = s.row(i);
        (0..k)
            .map(|c| {
                (0..d)
                    .map(|l| w[l] * (x[l] - sums[c * d + l] / counts[c]).powi(2))
                    .sum()
            })
            .collect()
    }

    /// Lloyd runs to its fixed point on overlapping clusters (where seeding alone is far from
    /// it): every sample is nearest to the mean of its own cluster, and every cluster is used.
    #[test]
    fn lloyd_reaches_its_fixed_point() {
        let (n, k, w) = (600, 4, [1.0, 1.0, 1.0]);
        let samples = overlapping(n);
        for seed in 0..4 {
            let labels =
                kmeans(&samples, &w, k, &mut ChaCha8Rng::seed_from_u64(seed)).expect("valid");
            for c in 0..k {
                assert!(labels.contains(&c), "seed {seed}: cluster {c} empty");
            }
            for i in 0..n {
                let dist = distances_to_cluster_means(&samples, &w, &labels, k, i);
                let nearest = dist.iter().copied().fold(f64::INFINITY, f64::min);
                assert!(
                    dist[labels[i]] <= nearest + 1e-12,
                    "seed {seed}, sample {i}: {dist:?} {}",
                    labels[i]
                );
            }
        }
    }

    /// The same seed gives the same labels.
    #[test]
    fn labels_are_deterministic_for_a_seed() {
        let samples = overlapping(300);
        let run = |seed| {
            kmeans(
                &samples,
                &[1.0, 1.0, 1.0],
                5,
                &mut ChaCha8Rng::seed_from_u64(seed),
            )
            .expect("valid")
        };
        assert_eq!(run(3), run(3));
        assert_eq!(run(11), run(11));
    }

    /// The metric weighs the features: bimodal along x (small spread) and uniform along y
    /// (a thousand times wider), the standardised metric splits the x modes, the raw one (`s²`
    /// weights) cuts y in halves, as k-means on the raw features would.
    #[test]
    fn the_metric_chooses_the_split() {
        let n = 400;
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let pts: Vec<f64> = (0..n)
            .flat_map(|i| {
                let x = if i % 2 == 0 { -1.0 } else { 1.0 } + 0.1 * uniform(&mut rng);
                [x, 1000.0 * uniform(&mut rng)]
            })
            .collect();
        let raw = Scaling {
            offset: vec![0.0; 2],
            scale: vec![1.0; 2],
        };
        let x_std = 1.0f64;
        let y_std = 1000.0 / 12f64.sqrt();
        let scaling = Scaling {
            offset: vec![0.0, 500.0],
            scale: vec![x_std, y_std],
        };
        let z = Samples::new(&pts, 2, &scaling);
        let rows = Samples::new(&pts, 2, &raw);
        let same = |a: &[usize], b: &dyn Fn(usize) -> bool| {
            let first = b(0);
            (0..n).all(|i| (a[i] == a[0]) == (b(i) == first))
        };
        let std_labels =
            kmeans(&z, &[1.0, 1.0], 2, &mut ChaCha8Rng::seed_from_u64(0)).expect("valid");
        assert!(same(&std_labels, &|i| rows.row(i)[0] > 0.0));
        let raw_metric = [x_std * x_std, y_std * y_std];
        let raw_labels =
            kmeans(&z, &raw_metric, 2, &mut ChaCha8Rng::seed_from_u64(0)).expect("valid");
        let (raw_labels, rows) = (&raw_labels, &rows);
        let ys = |c: usize| {
            (0..n)
                .filter(move |&i| raw_labels[i] == c)
                .map(move |i| rows.row(i)[1])
        };
        let mean0 = ys(0).sum::<f64>() / ys(0).count() as f64;
        let (lo, hi) = if mean0 < 500.0 { (0, 1) } else { (1, 0) };
        let top_of_low = ys(lo).fold(f64::NEG_INFINITY, f64::max);
        let bottom_of_high = ys(hi).fold(f64::INFINITY, f64::min);
        assert!(
            top_of_low <= bottom_of_high + 1.0,
            "{top_of_low} {bottom_of_high}"
        );
        assert!((400.0..600.0).contains(&top_of_low), "{top_of_low}");
    }

    /// K = 0, K > n and a metric of the wrong length, negative, non-finite or all zero are
    /// errors, not panics.
    #[test]
    fn rejects_bad_input() {
        let samples = overlapping(10);
        let mut rng = ChaCha8Rng::seed_from_u64(0);
        let w = [1.0; 3];
        assert_eq!(
            kmeans(&samples, &w, 0, &mut rng),
            Err(KMeansError::ClusterCount { k: 0, n: 10 })
        );
        assert_eq!(
            kmeans(&samples, &w, 11, &mut rng),
            Err(KMeansError::ClusterCount { k: 11, n: 10 })
        );
        for bad in [
            &[1.0, 1.0][..],
            &[1.0, -1.0, 1.0],
            &[1.0, f64::NAN, 1.0],
            &[f64::INFINITY, 1.0, 1.0],
            &[0.0; 3],
        ] {
            assert_eq!(
                kmeans(&samples, bad, 2, &mut rng),
                Err(KMeansError::Metric { d: 3 }),
                "{bad:?}"
            );
        }
        assert_eq!(kmeans(&samples, &w, 10, &mut rng).map(|l| l.len()), Ok(10));
    }
}
