//! Bakes model files with the same codegen as core's build, into `$OUT_DIR/gmm_baked.rs`:
//!
//! - derived from evaluator fixture (i) (d = 31 = 24 + 7, K = 4), so `tests/gmm_baked.rs` can
//!   check the baked statics against the fixture's 40-digit references: a GMM_A, its e_x
//!   marginal as GMM_B, and the same GMM_A as the `single` mixture. The scales are powers of
//!   two, so the scaled files describe exactly the fixture's mixture in raw units;
//! - trained here by the EM trainer (models-gen's library) on task 0 of `em_train.csv` with a
//!   fixed seed, so `tests/gmm_round_trip.rs` can check that train → write → bake → evaluate
//!   gives the trainer's own numbers.

use gmlmpc_codegen::gmm_bake::bake_mixtures;
use gmlmpc_codegen::gmm_file::{
    DataSource, FORMAT, GmmFile, KnownEnvironment, RegUnits, Role, Scaling,
};
use gmlmpc_models_gen::em::data::RowFilter;
use gmlmpc_models_gen::em::fit::EmSettings;
use gmlmpc_models_gen::em::grid::Criterion;
use gmlmpc_models_gen::em::scaling::ConstantOutputs;
use gmlmpc_models_gen::em::train::{TrainSpec, train};
use serde_json::Value;
use std::path::PathBuf;

const EX: usize = 24;

/// The power-of-two scale of feature i.
fn scale(i: usize) -> f64 {
    2f64.powi(i as i32 % 5 - 2)
}

fn floats(v: &Value) -> Vec<f64> {
    v.as_array()
        .expect("array")
        .iter()
        .map(|x| x.as_f64().expect("number"))
        .collect()
}

/// Trains task 0's GMM_A (outputs given) or GMM_B at K = 2, seed 7, one restart.
fn trained(fixtures: &std::path::Path, outputs: Option<&str>, role: Role) -> GmmFile {
    let spec = TrainSpec {
        data: fixtures.join("em_train.csv"),
        inputs: "ee_*,base_*".to_string(),
        outputs: outputs.map(str::to_string),
        constant_outputs: ConstantOutputs::Refuse,
        filter: Some(RowFilter::parse("task=0").unwrap()),
        holdout: Some(fixtures.join("em_test.csv")),
        ks: vec![2],
        select: Criterion::Bic,
        settings: EmSettings {
            n_init: 1,
            seed: 7,
            ..EmSettings::default()
        },
        task: "task0".to_string(),
        role,
        known: KnownEnvironment {
            damping: 40.0,
            stiffness: 0.0,
        },
    };
    train(&spec, &|_| {}, &|| {}).unwrap().file
}

fn main() {
    let fixtures = PathBuf::from(std::env::var_os("CARGO_MANIFEST_DIR").unwrap())
        .join("../tests/fixtures/gmm");
    let fixture = fixtures.join("eval_i_d31_K4.json");
    println!("cargo::rerun-if-changed={}", fixtures.display());
    let gmm_a = trained(&fixtures, Some("mass,Ixx,Iyy,Izz,Fx,Fy,Fz"), Role::GmmA);
    let gmm_b = trained(&fixtures, None, Role::GmmB);
    let f: Value = serde_json::from_str(&std::fs::read_to_string(&fixture).unwrap()).unwrap();
    let d = f["d"].as_u64().unwrap() as usize;
    let weights = floats(&f["weights"]);
    let means: Vec<Vec<f64>> = f["means"].as_array().unwrap().iter().map(floats).collect();
    let covs: Vec<Vec<f64>> = f["covariances"]
        .as_array()
        .unwrap()
        .iter()
        .map(floats)
        .collect();
    // The trained files' column names, so that all files agree.
    let names = gmm_a.columns.clone();
    assert_eq!((names.len(), gmm_a.inputs.len()), (d, EX));

    let file = |role: Role, task: &str, dims: usize| GmmFile {
        format: FORMAT.to_string(),
        task: task.to_string(),
        role,
        columns: names[..dims].to_vec(),
        inputs: names[..EX].to_vec(),
        outputs: names[EX..dims].to_vec(),
        scaling: Scaling {
            offset: vec![0.0; dims],
            scale: (0..dims).map(scale).collect(),
        },
        k: weights.len(),
        weights: weights.clone(),
        means: means
            .iter()
            .map(|m| (0..dims).map(|i| m[i] / scale(i)).collect())
            .collect(),
        covariances: covs
            .iter()
            .map(|c| {
                (0..dims)
                    .map(|i| {
                        (0..dims)
                            .map(|j| c[i * d + j] / (scale(i) * scale(j)))
                            .collect()
                    })
                    .collect()
            })
            .collect(),
        reg_covar: 0.0,
        reg_units: RegUnits::Raw,
        train_mean_loglik: 0.0,
        bic: 0.0,
        holdout_mean_loglik: None,
        known: KnownEnvironment {
            damping: 12.5,
            stiffness: 3.0,
        },
        data: DataSource {
            path: fixture.display().to_string(),
            rows: 0,
            hash: "fnv1a64:0000000000000000".to_string(),
        },
    };
    let out = PathBuf::from(std::env::var_os("OUT_DIR").unwrap());
    let gmm_dir = out.join("models/gmm");
    std::fs::create_dir_all(&gmm_dir).unwrap();
    for (name, f) in [
        ("fixture_i_a.json", file(Role::GmmA, "fixture_i", d)),
        ("fixture_i_b.json", file(Role::GmmB, "fixture_i", EX)),
        ("all.json", file(Role::Single, "all", d)),
        ("task0_a.json", gmm_a),
        ("task0_b.json", gmm_b),
    ] {
        std::fs::write(
            gmm_dir.join(name),
            serde_json::to_string_pretty(&f).unwrap(),
        )
        .unwrap();
    }
    if let Err(e) = bake_mixtures(&gmm_dir, &out) {
        eprintln!("error: {e}");
        std::process::exit(1);
    }
}
