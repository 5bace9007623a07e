//! Mixtures baked by codegen into `static` data (from model files derived from fixture (i), see
//! `build.rs`) evaluate to the fixture's references through the bank's trait objects: GMM_B's
//! log-likelihood = the fixture's marginal log-likelihood, GMM_A's GMR mean and covariance.

mod baked {
    include!(concat!(env!("OUT_DIR"), "/gmm_baked.rs"));
}

use gmlmpc_models_gen::gmm_fixture::EvalFixture;
use std::path::Path;

fn fixture() -> EvalFixture {
    EvalFixture::load(
        &Path::new(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../tests/fixtures/gmm"
        ))
        .join("eval_i_d31_K4.json"),
    )
    .unwrap()
}

#[test]
fn the_bank_holds_the_baked_task() {
    assert_eq!((baked::EX_DIM, baked::A_DIM), (24, 7));
    // Tasks in name order: the fixture-derived one, then the trained one (gmm_round_trip.rs).
    let names: Vec<&str> = baked::TASKS.iter().map(|t| t.task).collect();
    assert_eq!(names, ["fixture_i", "task0"]);
    let task = &baked::TASKS[0];
    assert_eq!(task.task, "fixture_i");
    assert_eq!((task.known.damping, task.known.stiffness), (12.5, 3.0));
    assert_eq!((task.gmm_a.components(), task.gmm_b.components()), (4, 4));
    assert!(baked::SINGLE.is_some());
    let singles: Vec<&str> = baked::SINGLES.iter().map(|s| s.task).collect();
    assert_eq!(singles, ["all"]);
}

#[test]
fn baked_statics_match_the_fixture_references() {
    let f = fixture();
    let task = &baked::TASKS[0];
    let single = baked::SINGLE.unwrap();
    for (n, x) in f.queries.iter().enumerate() {
        let x_in: [f64; baked::EX_DIM] = x[..baked::EX_DIM].try_into().unwrap();
        let reference = f.marginal_loglik[n];
        let tol = 1e-9 * reference.abs().max(1.0);
        let b = task.gmm_b.log_density(&x_in).unwrap();
        assert!(
            (b - reference).abs() <= tol,
            "query {n} ({}): {b} vs {reference}",
            f.query_kind[n]
        );
        let a = task.gmm_a.marginal_log_density(&x_in).unwrap();
        assert!(
            (a - reference).abs() <= tol,
            "query {n}: {a} vs {reference}"
        );
        let p = task.gmm_a.predict(&x_in).unwrap();
        assert_eq!(p, single.predict(&x_in).unwrap());
        for (i, (&got, &r)) in p.mean.iter().zip(&f.gmr_mean[n]).enumerate() {
            assert!(
                (got - r).abs() <= 1e-8 * r.abs().max(1e-3),
                "query {n} mean {i}: {got} vs {r}"
            );
        }
        let c = &f.gmr_cov[n];
        let k = baked::A_DIM;
        for (i, &got) in p.cov.as_flattened().iter().enumerate() {
            let (a, b) = (i / k, i % k);
            let tol = 1e-8 * (c[a * k + a] * c[b * k + b]).sqrt();
            assert!(
                (got - c[i]).abs() <= tol,
                "query {n} cov {i}: {got} vs {}",
                c[i]
            );
        }
    }
}

#[test]
fn core_bakes_one_task_per_gmm_b_file_in_models() {
    // Core's mobile iiwa14 bank comes from `models/gmm/mobile_iiwa14/` (no model file there:
    // then it is empty, with the default sizes). Not checked when the build is pointed
    // elsewhere.
    if option_env!("GMLMPC_MODELS_DIR").is_some() {
        return;
    }
    let dir = Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../models/gmm/mobile_iiwa14"
    ));
    let files: Vec<_> = std::fs::read_dir(dir)
        .map(|d| {
            d.filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|p| p.extension().is_some_and(|x| x == "json"))
                .collect()
        })
        .unwrap_or_default();
    let gmm_b = files
        .iter()
        .filter(|p| {
            gmlmpc_codegen::gmm_file::GmmFile::load(p).unwrap().role
                == gmlmpc_codegen::gmm_file::Role::GmmB
        })
        .count();
    assert_eq!(gmlmpc_core::gmm::baked::mobile_iiwa14::TASKS.len(), gmm_b);
    if files.is_empty() {
        assert!(gmlmpc_core::gmm::baked::mobile_iiwa14::SINGLE.is_none());
        assert_eq!(
            (
                gmlmpc_core::gmm::baked::EX_DIM,
                gmlmpc_core::gmm::baked::A_DIM
            ),
            (24, 7)
        );
    }
}
