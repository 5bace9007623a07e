//! Initialisation: greedy k-means++ seeding (Arthur & Vassilvitskii 2007, with `2 + ⌊ln K⌋`
//! candidates per centre as in scikit-learn) followed by Lloyd iterations until no assignment
//! changes, the centres stop moving ([`LLOYD_TOL`]) or [`LLOYD_MAX_ITER`] rounds, all in the
//! standardised space. The hard assignments
//! become one-hot responsibilities for the initial M-step.

use super::samples::{BLOCK, Samples};
use multiversion::multiversion;
use rand_core::RngCore;

/// Cap on Lloyd rounds after seeding.
pub const LLOYD_MAX_ITER: usize = 100;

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

/// Cluster labels (one per sample, in order) from k-means++ seeding and Lloyd iterations.
pub fn kmeans(samples: &Samples, w: &[f64], k: usize, rng: &mut impl RngCore) -> Vec<usize> {
    let (n, d) = (samples.n, samples.d);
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
    lloyd(samples, w, k, centers)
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
            );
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
}
