//! E-step: per-component log-densities, their log-sum-exp (the sample log-likelihood) and the
//! responsibilities `r_ik = w_k N(z_i; μ_k, Σ_k) / Σ_j w_j N(z_i; μ_j, Σ_j)` (Dempster, Laird &
//! Rubin 1977; Bishop, PRML §9.2.2).
//!
//! `log N(z; μ, Σ) = log det U − ½ d log 2π − ½ ‖Uᵀ (z − μ)‖²` with `U = L⁻ᵀ`, evaluated a block
//! of samples at a time with the samples in the inner loop (see [`super::samples`]).

use super::kernel::{R, W_MAX, madd};
use super::mixture::Mixture;
use super::samples::{BLOCK, Samples};
use multiversion::multiversion;
use multiversion::target::match_target;
use rayon::prelude::*;

const LN_2PI: f64 = 1.837_877_066_409_345_5;

/// Responsibilities below e^−460 ≈ 1e−200 are set to 0. Their contribution to any M-step sum
/// is below 1e−200 (the sums they enter are at least scikit-learn's floor 10·ε ≈ 2e−15), but
/// left in they make the M-step's products subnormal, and subnormal arithmetic takes a
/// micro-code assist of about a hundred cycles per operation on x86.
const LOG_RESP_FLOOR: f64 = -460.0;

/// Fills `resp` (block layout: block `b` holds `k · nb` values, component-major) and returns
/// `Σ_i log p(z_i)`. Blocks run in parallel; the sum is taken in block order, so the result does
/// not depend on the number of threads.
pub fn e_step(mix: &Mixture, samples: &Samples, resp: &mut [f64]) -> f64 {
    let d = samples.d;
    let partial: Vec<f64> = samples
        .data
        .par_chunks(BLOCK * d)
        .zip(resp.par_chunks_mut(BLOCK * mix.k))
        .map(|(zb, rb)| block(mix, zb, rb))
        .collect();
    partial.iter().sum()
}

/// `Σ_i log p(z_i)` only.
pub fn log_likelihood(mix: &Mixture, samples: &Samples) -> f64 {
    let mut resp = vec![0.0; samples.n * mix.k];
    e_step(mix, samples, &mut resp)
}

/// `‖Uᵀ c_i‖²` for the `W` samples of `c` (feature-major, row stride `stride`) starting at
/// `i0`: `y_j = Σ_{l ≤ j} U_lj c_l`, [`R`] rows `j` at a time sharing the loads of `c_l`, the
/// accumulators in registers. `up` is `U` with its columns padded to `dq` (a multiple of `R`)
/// by zeros, so whole tiles need no bounds on `j` (`U_lj = 0` for `l > j` does the rest).
#[inline(always)]
fn maha_tile<const W: usize, const FMA: bool>(
    up: &[f64],
    dq: usize,
    d: usize,
    c: &[f64],
    stride: usize,
    i0: usize,
) -> [f64; W] {
    let mut m = [0.0; W];
    for j in (0..dq).step_by(R) {
        let mut a = [[0.0; W]; R];
        for l in 0..(j + R).min(d) {
            let cl = &c[l * stride + i0..][..W];
            let ul = &up[l * dq + j..][..R];
            for r in 0..R {
                for w in 0..W {
                    a[r][w] = madd::<FMA>(ul[r], cl[w], a[r][w]);
                }
            }
        }
        for ar in &a {
            for w in 0..W {
                m[w] = madd::<FMA>(ar[w], ar[w], m[w]);
            }
        }
    }
    m
}

/// One block: component log-densities into `rb`, then normalised in place; returns the
/// block's `Σ_i log p(z_i)`. Compiled per instruction set ([`super::kernel`]).
#[multiversion(targets("x86_64+avx512f+avx512vl+fma", "x86_64+avx2+fma"))]
fn block(mix: &Mixture, zb: &[f64], rb: &mut [f64]) -> f64 {
    match_target! {
        "x86_64+avx512f+fma" => block_with::<16, true>(mix, zb, rb),
        "x86_64+fma" => block_with::<8, true>(mix, zb, rb),
        _ => block_with::<4, false>(mix, zb, rb),
    }
}

/// [`block`] with `W` lanes per tile.
#[inline(always)]
fn block_with<const W: usize, const FMA: bool>(mix: &Mixture, zb: &[f64], rb: &mut [f64]) -> f64 {
    let d = mix.d;
    let nb = zb.len() / d;
    // Centred samples, padded with zeros to whole tiles.
    let stride = nb.div_ceil(W_MAX) * W_MAX;
    let mut c = vec![0.0; d * stride];
    let dq = d.div_ceil(R) * R;
    let mut up = vec![0.0; d * dq];
    for k in 0..mix.k {
        let mu = mix.mean(k);
        let u = &mix.prec_chol[k * d * d..][..d * d];
        for (upr, ur) in up.chunks_exact_mut(dq).zip(u.chunks_exact(d)) {
            upr[..d].copy_from_slice(ur);
        }
        for l in 0..d {
            for (ci, zi) in c[l * stride..][..nb].iter_mut().zip(&zb[l * nb..][..nb]) {
                *ci = zi - mu[l];
            }
        }
        let cst = mix.weights[k].ln() + mix.log_det_prec_chol[k] - 0.5 * d as f64 * LN_2PI;
        let r = &mut rb[k * nb..][..nb];
        for i0 in (0..nb).step_by(W) {
            let m = maha_tile::<W, FMA>(&up, dq, d, &c, stride, i0);
            for (ri, mi) in r[i0..].iter_mut().zip(m) {
                *ri = cst - 0.5 * mi;
            }
        }
    }
    let mut total = 0.0;
    for i in 0..nb {
        let max = (0..mix.k).fold(f64::NEG_INFINITY, |m, k| m.max(rb[k * nb + i]));
        if max == f64::NEG_INFINITY {
            // Beyond every component's range: no information, and log p = −∞.
            (0..mix.k).for_each(|k| rb[k * nb + i] = 1.0 / mix.k as f64);
            total = f64::NEG_INFINITY;
            continue;
        }
        let s: f64 = (0..mix.k).map(|k| (rb[k * nb + i] - max).exp()).sum();
        let lse = max + s.ln();
        for k in 0..mix.k {
            let log_r = rb[k * nb + i] - lse;
            rb[k * nb + i] = if log_r < LOG_RESP_FLOOR {
                0.0
            } else {
                log_r.exp()
            };
        }
        total += lse;
    }
    total
}

#[cfg(test)]
mod tests {
    use super::*;
    use gmlmpc_codegen::gmm_file::Scaling;

    /// Direct evaluation of a 2-D, 2-component mixture against the closed form.
    #[test]
    fn log_likelihood_and_resp_match_a_direct_evaluation() {
        let d = 2;
        let mix = Mixture::new(
            d,
            vec![0.3, 0.7],
            vec![0.0, 0.0, 1.0, -1.0],
            vec![1.0, 0.5, 0.5, 2.0, 0.5, 0.0, 0.0, 0.25],
        )
        .unwrap();
        let pts: Vec<f64> = (0..(BLOCK + 3) * d)
            .map(|v| ((v * 37 % 11) as f64 - 5.0) * 0.4)
            .collect();
        let scaling = Scaling {
            offset: vec![0.0; d],
            scale: vec![1.0; d],
        };
        let samples = Samples::new(&pts, d, &scaling);
        let mut resp = vec![0.0; samples.n * 2];
        let total = e_step(&mix, &samples, &mut resp);
        let dens = |x: &[f64], k: usize| {
            let c = mix.covariance(k);
            let det = c[0] * c[3] - c[1] * c[2];
            let (a, b) = (x[0] - mix.mean(k)[0], x[1] - mix.mean(k)[1]);
            let q = (c[3] * a * a - 2.0 * c[1] * a * b + c[0] * b * b) / det;
            mix.weights[k] * (-0.5 * q).exp() / (2.0 * std::f64::consts::PI * det.sqrt())
        };
        let mut want = 0.0;
        for i in 0..samples.n {
            let x = &pts[i * d..][..d];
            let (p0, p1) = (dens(x, 0), dens(x, 1));
            want += (p0 + p1).ln();
            let (b, r) = (i / BLOCK, i % BLOCK);
            let nb = if b == 0 { BLOCK } else { 3 };
            let r0 = resp[b * BLOCK * 2 + r];
            let r1 = resp[b * BLOCK * 2 + nb + r];
            assert!((r0 - p0 / (p0 + p1)).abs() < 1e-14, "resp {i}");
            assert!((r0 + r1 - 1.0).abs() < 1e-14);
        }
        assert!((total - want).abs() < 1e-12 * want.abs(), "{total} {want}");
    }
}
