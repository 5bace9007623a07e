//! M-step: weights, means and covariances from responsibilities (Bishop, PRML eq. 9.24–9.26),
//! with scikit-learn's conventions: `N_k = Σ_i r_ik + 10·ε`, covariances divided by `N_k`
//! (maximum likelihood) and a diagonal regularisation added to every covariance in every
//! M-step, the initial one included.
//!
//! Two passes over the data (means first, then covariances about them), so the covariances are
//! accumulated from centred values; partial sums are taken per block in parallel and added in
//! block order (deterministic for any thread count).

use super::kernel::{R, W_MAX, madd};
use super::mixture::Mixture;
use super::samples::{BLOCK, Samples};
use multiversion::multiversion;
use multiversion::target::match_target;
use rayon::prelude::*;

/// `Σ_i a_i b_i`, in 32 independent lanes (four 8-wide vectors of accumulators, so the
/// multiply-adds do not wait on each other; fixed order; compiled per instruction set).
#[multiversion(targets("x86_64+avx512f+avx512vl+fma", "x86_64+avx2+fma"))]
pub(super) fn dot(a: &[f64], b: &[f64]) -> f64 {
    const L: usize = 32;
    let (ca, ra) = a.as_chunks::<L>();
    let (cb, rb) = b.as_chunks::<L>();
    let mut acc = [0.0; L];
    for (x, y) in ca.iter().zip(cb) {
        for w in 0..L {
            acc[w] += x[w] * y[w];
        }
    }
    let rest: f64 = ra.iter().zip(rb).map(|(x, y)| x * y).sum();
    let mut width = L;
    while width > 1 {
        width /= 2;
        for w in 0..width {
            acc[w] += acc[w + width];
        }
    }
    acc[0] + rest
}

/// Rows `j..j + R` × columns `l0..l0 + W` of `Σ_i rc_i[j..] ⊗ ct_i[l0..]`: `rc` (row stride
/// `dq`) and `ct` (row stride `dp`) sample-major. The samples are the reduction axis, each
/// step [`R`] broadcasts of `rc_i` times a contiguous row of `ct`, so the accumulators stay in
/// registers and no lanes are shuffled.
#[inline(always)]
fn cov_tile<const W: usize, const FMA: bool>(
    rc: &[f64],
    dq: usize,
    ct: &[f64],
    dp: usize,
    j: usize,
    l0: usize,
) -> [[f64; W]; R] {
    let mut a = [[0.0; W]; R];
    for (rrow, crow) in rc.chunks_exact(dq).zip(ct.chunks_exact(dp)) {
        let x = &rrow[j..][..R];
        let t = &crow[l0..][..W];
        for r in 0..R {
            for w in 0..W {
                a[r][w] = madd::<FMA>(x[r], t[w], a[r][w]);
            }
        }
    }
    a
}

/// One block's `Σ_i r_ik (z_i − μ_k)(z_i − μ_k)ᵀ` for every component (lower triangles, the
/// rest zero), `[k][d][d]`. Compiled per instruction set ([`super::kernel`]).
#[multiversion(targets("x86_64+avx512f+avx512vl+fma", "x86_64+avx2+fma"))]
fn block_scatter(zb: &[f64], rb: &[f64], means: &[f64], d: usize, k: usize) -> Vec<f64> {
    match_target! {
        "x86_64+avx512f+fma" => block_scatter_with::<16, true>(zb, rb, means, d, k),
        "x86_64+fma" => block_scatter_with::<8, true>(zb, rb, means, d, k),
        _ => block_scatter_with::<4, false>(zb, rb, means, d, k),
    }
}

/// [`block_scatter`] with `W` lanes per tile: `R × W` tiles covering the lower triangle;
/// entries of a tile above the diagonal are not used.
#[inline(always)]
fn block_scatter_with<const W: usize, const FMA: bool>(
    zb: &[f64],
    rb: &[f64],
    means: &[f64],
    d: usize,
    k: usize,
) -> Vec<f64> {
    let nb = zb.len() / d;
    let dp = d.div_ceil(W_MAX) * W_MAX;
    let dq = d.div_ceil(R) * R;
    let mut p = vec![0.0; k * d * d];
    // The block sample-major (transposed once, not per component), then per component the
    // centred values and the responsibility-weighted ones, zero-padded.
    let mut zt = vec![0.0; nb * dp];
    for l in 0..d {
        for (i, z) in zb[l * nb..][..nb].iter().enumerate() {
            zt[i * dp + l] = *z;
        }
    }
    let mut ct = vec![0.0; nb * dp];
    let mut rc = vec![0.0; nb * dq];
    for c in 0..k {
        let r = &rb[c * nb..][..nb];
        let mu = &means[c * d..][..d];
        for (((ctr, rcr), ztr), ri) in ct
            .chunks_exact_mut(dp)
            .zip(rc.chunks_exact_mut(dq))
            .zip(zt.chunks_exact(dp))
            .zip(r)
        {
            for l in 0..d {
                let v = ztr[l] - mu[l];
                ctr[l] = v;
                rcr[l] = ri * v;
            }
        }
        let pc = &mut p[c * d * d..][..d * d];
        for j in (0..d).step_by(R) {
            for l0 in (0..(j + R).min(d)).step_by(W) {
                let t = cov_tile::<W, FMA>(&rc, dq, &ct, dp, j, l0);
                for (dj, row) in t.iter().enumerate() {
                    let jj = j + dj;
                    for (dl, v) in row.iter().enumerate() {
                        let ll = l0 + dl;
                        if jj < d && ll <= jj {
                            pc[jj * d + ll] = *v;
                        }
                    }
                }
            }
        }
    }
    p
}

/// Adds block partials in block order.
fn sum_partials(partials: Vec<Vec<f64>>, len: usize) -> Vec<f64> {
    partials.into_iter().fold(vec![0.0; len], |mut s, p| {
        s.iter_mut().zip(&p).for_each(|(a, b)| *a += b);
        s
    })
}

/// The mixture maximising the expected complete-data log-likelihood for `resp` (block layout,
/// see [`super::estep::e_step`]), with `reg[j]` added to every covariance's j-th diagonal entry.
/// `None` when a covariance is not positive definite.
pub fn m_step(samples: &Samples, resp: &[f64], k: usize, reg: &[f64]) -> Option<Mixture> {
    let d = samples.d;
    let blocks = || {
        samples
            .data
            .par_chunks(BLOCK * d)
            .zip(resp.par_chunks(BLOCK * k))
    };
    // Pass 1: N_k and Σ_i r_ik z_i.
    let first = blocks()
        .map(|(zb, rb)| {
            let nb = zb.len() / d;
            let mut p = vec![0.0; k * (1 + d)];
            for c in 0..k {
                let r = &rb[c * nb..][..nb];
                p[c * (1 + d)] = r.iter().sum();
                for l in 0..d {
                    p[c * (1 + d) + 1 + l] = dot(r, &zb[l * nb..][..nb]);
                }
            }
            p
        })
        .collect();
    let first = sum_partials(first, k * (1 + d));
    let nk: Vec<f64> = (0..k)
        .map(|c| first[c * (1 + d)] + 10.0 * f64::EPSILON)
        .collect();
    let mut means = vec![0.0; k * d];
    for c in 0..k {
        for l in 0..d {
            means[c * d + l] = first[c * (1 + d) + 1 + l] / nk[c];
        }
    }
    // Pass 2: Σ_i r_ik (z_i − μ_k)(z_i − μ_k)ᵀ, lower triangle ([`block_scatter`]).
    let second = blocks()
        .map(|(zb, rb)| block_scatter(zb, rb, &means, d, k))
        .collect();
    let second = sum_partials(second, k * d * d);
    let mut covariances = vec![0.0; k * d * d];
    for c in 0..k {
        let cov = &mut covariances[c * d * d..][..d * d];
        let sc = &second[c * d * d..][..d * d];
        for j in 0..d {
            for l in 0..=j {
                let v = sc[j * d + l] / nk[c];
                cov[j * d + l] = v;
                cov[l * d + j] = v;
            }
            cov[j * d + j] += reg[j];
        }
    }
    let total: f64 = nk.iter().sum();
    let weights = nk.iter().map(|n| n / total).collect();
    Mixture::new(d, weights, means, covariances)
}

#[cfg(test)]
mod tests {
    use super::*;
    use gmlmpc_codegen::gmm_file::Scaling;

    #[test]
    fn dot_matches_the_plain_sum() {
        let a: Vec<f64> = (0..75).map(|v| v as f64 * 0.5).collect();
        let b: Vec<f64> = (0..75).map(|v| 3.0 - v as f64).collect();
        let want: f64 = a.iter().zip(&b).map(|(x, y)| x * y).sum();
        assert!((dot(&a, &b) - want).abs() < 1e-12);
    }

    /// Hard responsibilities give the per-cluster sample mean and ML covariance + reg.
    #[test]
    fn hard_assignments_give_cluster_moments() {
        let d = 3;
        let n = BLOCK + 9;
        let pts: Vec<f64> = (0..n * d)
            .map(|v| ((v * 29 % 17) as f64) * 0.3 - 2.0)
            .collect();
        let samples = Samples::new(
            &pts,
            d,
            &Scaling {
                offset: vec![0.0; d],
                scale: vec![1.0; d],
            },
        );
        let label = |i: usize| i.is_multiple_of(3);
        let mut resp = vec![0.0; n * 2];
        for i in 0..n {
            let (b, r) = (i / BLOCK, i % BLOCK);
            let nb = if b == 0 { BLOCK } else { 9 };
            resp[b * BLOCK * 2 + if label(i) { 0 } else { nb } + r] = 1.0;
        }
        let reg = [0.1, 0.2, 0.3];
        let mix = m_step(&samples, &resp, 2, &reg).unwrap();
        for (c, want_label) in [(0, true), (1, false)] {
            let rows: Vec<&[f64]> = (0..n)
                .filter(|&i| label(i) == want_label)
                .map(|i| &pts[i * d..][..d])
                .collect();
            let m = rows.len() as f64;
            assert!((mix.weights[c] - m / n as f64).abs() < 1e-14);
            let mu: Vec<f64> = (0..d)
                .map(|l| rows.iter().map(|x| x[l]).sum::<f64>() / m)
                .collect();
            for l in 0..d {
                assert!((mix.mean(c)[l] - mu[l]).abs() < 1e-13);
                for q in 0..d {
                    let cov = rows
                        .iter()
                        .map(|x| (x[l] - mu[l]) * (x[q] - mu[q]))
                        .sum::<f64>()
                        / m
                        + if l == q { reg[l] } else { 0.0 };
                    assert!((mix.covariance(c)[l * d + q] - cov).abs() < 1e-13);
                }
            }
        }
    }
}
