//! The run-time mixture evaluator on fixture (i) (d = 31 = 24 + 7, K = 4): one log-likelihood
//! and one GMR prediction (24 → 7: mean and covariance, and the mean alone that eq. 8 uses),
//! beside the machine's rate on the solve's inner loop; and one tick of the gmL-MPC estimator
//! over 10 tasks (the paper's carry, push and eight door variants) built from the same mixture:
//! 10 GMM_B log-likelihoods (the 24-D marginal) and one GMR mean.
//!
//! Arithmetic lower bound: K forward triangular solves of size d cost K·d² flops (d²/2 multiply
//! and subtract pairs each). `machine/axpy_1024` runs the solve's inner loop, y −= l·w, over 1024
//! values in L1 (2048 flops a call), which gives the flop rate the bound is taken at.

use criterion::{Criterion, criterion_group, criterion_main};
use gmlmpc_codegen::gmm_factor::MixtureSpec;
use gmlmpc_core::adapt::{
    Bounds, EeMotion, Estimator, GmlMpc, GmlMpcConfig, Observation, ParamMap, Prediction,
    Selection, Switch, Task, Update,
};
use gmlmpc_core::gmm::baked::KnownEnvironment;
use gmlmpc_core::gmm::{Gmm, Gmr};
use gmlmpc_models_gen::gmm_fixture::{InverseForm, mixture_ref, regression_ref};
use serde_json::Value;
use std::hint::black_box;

fn floats(v: &Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

fn fixture() -> (MixtureSpec, Vec<Vec<f64>>) {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../tests/fixtures/gmm/eval_i_d31_K4.json"
    );
    let f: Value = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    let d = f["d"].as_u64().unwrap() as usize;
    let spec = MixtureSpec {
        weights: floats(&f["weights"]),
        means: f["means"].as_array().unwrap().iter().map(floats).collect(),
        covariances: f["covariances"]
            .as_array()
            .unwrap()
            .iter()
            .map(floats)
            .collect(),
        offset: vec![0.0; d],
        scale: vec![1.0; d],
    };
    (
        spec,
        f["queries"]
            .as_array()
            .unwrap()
            .iter()
            .map(floats)
            .collect(),
    )
}

fn bench(c: &mut Criterion) {
    let (spec, queries) = fixture();
    let g = spec.factorise().unwrap();
    let m = mixture_ref(&g).unwrap();
    let gmm = Box::new(Gmm::<31, 4>::from_mixture_ref(&m).unwrap());
    let r = spec
        .regression(&(0..24).collect::<Vec<_>>(), &(24..31).collect::<Vec<_>>())
        .unwrap();
    let inverse = InverseForm::new(&r).unwrap();
    let rr = regression_ref(&r, &inverse).unwrap();
    let gmr = Box::new(Gmr::<24, 7, 4>::from_regression_ref(&rr).unwrap());
    let x: [f64; 31] = queries[0].clone().try_into().unwrap();
    let x_in: [f64; 24] = x[..24].try_into().unwrap();

    c.bench_function("gmm/log_density_d31_k4", |b| {
        b.iter(|| gmm.log_density(black_box(&x)))
    });
    c.bench_function("gmm/gmr_predict_24_to_7_k4", |b| {
        b.iter(|| gmr.predict(black_box(&x_in)))
    });
    c.bench_function("gmm/gmr_predict_mean_24_to_7_k4", |b| {
        b.iter(|| gmr.predict_mean(black_box(&x_in)))
    });

    let marginal = spec.marginal(&(0..24).collect::<Vec<_>>()).unwrap();
    let gmm_b = Box::new(Gmm::<24, 4>::from_mixture_ref(&mixture_ref(&marginal).unwrap()).unwrap());
    let tasks: Vec<Task<'_, 24, 7>> = (0..10)
        .map(|j| Task {
            gmm_a: &*gmr,
            gmm_b: &*gmm_b,
            known: KnownEnvironment {
                damping: j as f64,
                stiffness: 2.0 * j as f64,
            },
            task: "door",
        })
        .collect();
    let config = GmlMpcConfig {
        map: ParamMap::A,
        bounds: Bounds::DEFAULT,
        update: Update::Filter { tau: 0.1 },
        selection: Selection {
            consecutive: 1,
            margin: 0.0,
            by_task: false,
            switch: Switch {
                margin: 0.0,
                consecutive: 1,
                restart: false,
                held_below: f64::INFINITY,
            },
        },
        prediction: Prediction::MostLikelyModel,
        static_offset: Default::default(),
    };
    let mut est = Box::new(GmlMpc::<_, 24, 7, 50>::new(&tasks, config).unwrap());
    let obs = Observation {
        e_x: x_in,
        ee: EeMotion::ZERO,
    };
    for _ in 0..60 {
        est.update(&obs, 1.0 / 150.0).unwrap();
    }
    // Equal scores, margin 0: the first task is selected and its GMR runs every tick.
    assert_eq!(est.estimate().status.task, Some(0));
    c.bench_function("adapt/gml_mpc_update_10_tasks_24d_k4", |b| {
        b.iter(|| est.update(black_box(&obs), 1.0 / 150.0))
    });
    // The ten models as variations of one task, eq. (8) from all their GMRs by eq. (7)'s
    // weights (`GmlMpcConfig::RESIDUAL`'s selection and prediction).
    let averaged = GmlMpcConfig {
        selection: Selection {
            by_task: true,
            ..config.selection
        },
        prediction: Prediction::TaskAverage,
        ..config
    };
    let mut est = Box::new(GmlMpc::<_, 24, 7, 50>::new(&tasks, averaged).unwrap());
    for _ in 0..60 {
        est.update(&obs, 1.0 / 150.0).unwrap();
    }
    assert_eq!(est.estimate().status.task, Some(0));
    c.bench_function("adapt/gml_mpc_update_10_tasks_24d_k4/task_average", |b| {
        b.iter(|| est.update(black_box(&obs), 1.0 / 150.0))
    });

    let l: Vec<f64> = (0..1024).map(|i| 1.0 + 1e-3 * i as f64).collect();
    let mut y = vec![1.0; 1024];
    c.bench_function("machine/axpy_1024", |b| {
        b.iter(|| {
            let w = black_box(1e-9);
            for (yi, &li) in y.iter_mut().zip(&l) {
                *yi -= li * w;
            }
            black_box(&mut y);
        })
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
