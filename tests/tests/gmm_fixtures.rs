//! The three public evaluator fixtures, through the run-time path (codegen factorisation, core
//! kernels: what `models-gen verify-gmm` runs) and through core's const-generic `Gmm`/`Gmr`
//! (what the build bakes), every quantity within the fixture README's tolerances.

use gmlmpc_models_gen::gmm_fixture::{EvalFixture, Evaluator, RuntimeEvaluator, check};
use gmlmpc_tests::gmm_const::ConstEvaluator;
use std::path::Path;

fn fixture(name: &str) -> EvalFixture {
    let path = Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../tests/fixtures/gmm"
    ))
    .join(name);
    EvalFixture::load(&path).unwrap()
}

fn assert_passes(name: &str, f: &EvalFixture, e: &dyn Evaluator) {
    let report = check(f, e).unwrap();
    assert!(report.passes(), "{name}:\n{report}");
    // Every quantity was compared, tails included.
    assert!(report.quantities.iter().all(|q| q.compared > 0), "{report}");
    assert!(f.query_kind.iter().any(|k| k == "tail"));
}

fn run<const D: usize, const DI: usize, const DO: usize, const K: usize>(name: &str) {
    let f = fixture(name);
    assert_eq!((f.d, f.k, f.gmr.output_dims.len()), (D, K, DO));
    assert_eq!(f.gmr.input_dims, (0..DI).collect::<Vec<_>>());
    let runtime = RuntimeEvaluator::new(&f).unwrap();
    assert_passes(name, &f, &runtime);
    let baked_types =
        ConstEvaluator::<D, DI, DO, K>::new(&runtime.mixture, &runtime.regression).unwrap();
    assert_passes(name, &f, &baked_types);
    // One implementation: both paths give the same bits.
    for x in &f.queries {
        assert_eq!(runtime.point(x).unwrap(), baked_types.point(x).unwrap());
    }
}

#[test]
fn fixture_i_d31_k4() {
    run::<31, 24, 7, 4>("eval_i_d31_K4.json");
}

#[test]
fn fixture_ii_d6_k1() {
    run::<6, 4, 2, 1>("eval_ii_d6_K1.json");
}

#[test]
fn fixture_iii_d10_k8() {
    run::<10, 7, 3, 8>("eval_iii_d10_K8.json");
}

#[test]
fn non_finite_queries_are_errors() {
    let f = fixture("eval_iii_d10_K8.json");
    let runtime = RuntimeEvaluator::new(&f).unwrap();
    let baked_types =
        ConstEvaluator::<10, 7, 3, 8>::new(&runtime.mixture, &runtime.regression).unwrap();
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        for i in [0, 6, 9] {
            let mut x = f.queries[0].clone();
            x[i] = bad;
            assert_eq!(
                runtime.point(&x),
                Err(gmlmpc_core::gmm::GmmError::NonFinite)
            );
            assert_eq!(
                baked_types.point(&x),
                Err(gmlmpc_core::gmm::GmmError::NonFinite)
            );
        }
    }
}
