//! Properties of the mixture evaluator on random mixtures (codegen factorisation, core kernels):
//! responsibilities sum to 1, the marginal over all dimensions (in any order) is the full
//! mixture, the GMR input marginal is the factorised marginal, and the per-feature scaling
//! is the same as the equivalent raw-unit mixture.

use gmlmpc_codegen::gmm_factor::MixtureSpec;
use gmlmpc_core::gmm::kernel::ConditionTerms;
use gmlmpc_models_gen::gmm_fixture::{InverseForm, mixture_ref, regression_ref};
use proptest::prelude::*;

/// A random mixture: d in 2..6, K in 1..4, covariances A Aᵀ + 0.1 I, raw scaling.
fn mixture() -> impl Strategy<Value = MixtureSpec> {
    (2usize..6, 1usize..4).prop_flat_map(|(d, k)| {
        (
            prop::collection::vec(0.1f64..1.0, k),
            prop::collection::vec(prop::collection::vec(-3.0f64..3.0, d), k),
            prop::collection::vec(prop::collection::vec(-1.0f64..1.0, d * d), k),
            prop::collection::vec(-5.0f64..5.0, d),
            prop::collection::vec(0.01f64..100.0, d),
        )
            .prop_map(move |(w, means, a, offset, scale)| {
                let total: f64 = w.iter().sum();
                let covariances = a
                    .iter()
                    .map(|a| {
                        (0..d * d)
                            .map(|ij| {
                                let (i, j) = (ij / d, ij % d);
                                (0..d).map(|t| a[i * d + t] * a[j * d + t]).sum::<f64>()
                                    + if i == j { 0.1 } else { 0.0 }
                            })
                            .collect()
                    })
                    .collect();
                MixtureSpec {
                    weights: w.iter().map(|v| v / total).collect(),
                    means,
                    covariances,
                    offset,
                    scale,
                }
            })
    })
}

/// A raw point: in the bulk or far out (up to 1e3 scales away).
fn point(d: usize) -> impl Strategy<Value = Vec<f64>> {
    (
        prop::collection::vec(-1.0f64..1.0, d),
        prop::sample::select(vec![1.0, 10.0, 1e3]),
    )
        .prop_map(|(u, r)| u.iter().map(|v| v * r).collect())
}

fn log_density(spec: &MixtureSpec, dims: &[usize], x: &[f64]) -> (f64, Vec<f64>) {
    let g = spec.marginal(dims).unwrap();
    let m = mixture_ref(&g).unwrap();
    let (mut z, mut w) = (vec![0.0; g.dim], vec![0.0; g.dim * g.components()]);
    let mut log_resp = vec![0.0; g.components()];
    (
        m.log_responsibilities(x, &mut z, &mut w, &mut log_resp)
            .unwrap(),
        log_resp,
    )
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn responsibilities_sum_to_one((spec, x) in mixture().prop_flat_map(|s| { let d = s.offset.len(); (Just(s), point(d)) })) {
        let all: Vec<usize> = (0..spec.offset.len()).collect();
        let (log_p, log_resp) = log_density(&spec, &all, &x);
        prop_assert!(log_p.is_finite());
        let sum: f64 = log_resp.iter().map(|l| l.exp()).sum();
        prop_assert!((sum - 1.0).abs() < 1e-12, "sum {sum}");
        prop_assert!(log_resp.iter().all(|&l| l <= 1e-15));
    }

    #[test]
    fn marginal_over_all_dims_in_any_order_is_the_full_mixture(
        (spec, x, perm) in mixture().prop_flat_map(|s| {
            let d = s.offset.len();
            (Just(s), point(d), Just((0..d).collect::<Vec<_>>()).prop_shuffle())
        })
    ) {
        let all: Vec<usize> = (0..spec.offset.len()).collect();
        prop_assert_eq!(spec.marginal(&all).unwrap(), spec.factorise().unwrap());
        let (full, _) = log_density(&spec, &all, &x);
        let xp: Vec<f64> = perm.iter().map(|&i| x[i]).collect();
        let (permuted, _) = log_density(&spec, &perm, &xp);
        prop_assert!((full - permuted).abs() <= 1e-9 * full.abs().max(1.0), "{full} vs {permuted}");
    }

    #[test]
    fn gmr_input_marginal_is_the_factorised_marginal((spec, x) in mixture().prop_flat_map(|s| { let d = s.offset.len(); (Just(s), point(d)) })) {
        let d = spec.offset.len();
        let q = d / 2;
        let inputs: Vec<usize> = (0..q.max(1)).collect();
        let outputs: Vec<usize> = (q.max(1)..d).collect();
        let r = spec.regression(&inputs, &outputs).unwrap();
        let k = spec.weights.len();
        let (mut z, mut w) = (vec![0.0; inputs.len()], vec![0.0; inputs.len() * k]);
        let (mut lw, mut cm, mut mean, mut cov) = (vec![0.0; k], vec![0.0; k * outputs.len()], vec![0.0; outputs.len()], vec![0.0; outputs.len().pow(2)]);
        let x_in = &x[..inputs.len()];
        let inverse = InverseForm::new(&r).unwrap();
        let terms = ConditionTerms { point: &mut z, whitened: &mut w, log_weights: &mut lw, weights: &mut vec![0.0; k], comp_means: &mut cm };
        let marginal = regression_ref(&r, &inverse).unwrap().condition(x_in, terms, &mut mean, Some(&mut cov)).unwrap();
        // The regression whitens with L⁻¹ (its inverse form), the marginal by solves with L:
        // the same values to rounding.
        let (direct, log_resp) = log_density(&spec, &inputs, x_in);
        let close = |a: f64, b: f64| (a - b).abs() <= 1e-9 * a.abs().max(1.0);
        prop_assert!(close(marginal, direct), "{marginal} vs {direct}");
        for (a, b) in lw.iter().zip(&log_resp) {
            prop_assert!(close(*a, *b), "log-weights {lw:?} vs {log_resp:?}");
        }
        // The covariance of the conditional mixture is symmetric with a non-negative diagonal.
        let p = outputs.len();
        for a in 0..p {
            prop_assert!(cov[a * p + a] > 0.0);
            for b in 0..p {
                prop_assert!((cov[a * p + b] - cov[b * p + a]).abs() <= 1e-12 * (cov[a * p + a] * cov[b * p + b]).sqrt());
            }
        }
    }

    #[test]
    fn scaling_is_the_equivalent_raw_mixture((spec, x) in mixture().prop_flat_map(|s| { let d = s.offset.len(); (Just(s), point(d)) })) {
        let d = spec.offset.len();
        let (o, s) = (&spec.offset, &spec.scale);
        let raw = MixtureSpec {
            weights: spec.weights.clone(),
            means: spec.means.iter().map(|m| (0..d).map(|i| o[i] + s[i] * m[i]).collect()).collect(),
            covariances: spec.covariances.iter().map(|c| (0..d * d).map(|ij| c[ij] * s[ij / d] * s[ij % d]).collect()).collect(),
            offset: vec![0.0; d],
            scale: vec![1.0; d],
        };
        let all: Vec<usize> = (0..d).collect();
        let (scaled, _) = log_density(&spec, &all, &x);
        let (unscaled, _) = log_density(&raw, &all, &x);
        prop_assert!((scaled - unscaled).abs() <= 1e-9 * scaled.abs().max(1.0), "{scaled} vs {unscaled}");
    }
}
