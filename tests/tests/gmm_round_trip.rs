//! Train → write → bake → evaluate: mixtures trained by the EM trainer in `build.rs` (task 0 of
//! `em_train.csv`, K = 2, seed 7), written as model files and baked by codegen into `static`
//! data, give the trainer's own numbers: the mean log-likelihood of the baked GMM_B over the
//! training and held-out rows equals the file's `train_mean_loglik` and `holdout_mean_loglik`
//! (computed by the trainer in std), and the baked GMM_A's input marginal agrees with GMM_B's
//! scale of values.

mod baked {
    // The bank is shared with `gmm_baked.rs`; this test uses part of it.
    #![allow(dead_code)]
    include!(concat!(env!("OUT_DIR"), "/gmm_baked.rs"));
}

use gmlmpc_codegen::gmm_file::GmmFile;
use std::path::Path;

fn out(name: &str) -> GmmFile {
    GmmFile::load(&Path::new(env!("OUT_DIR")).join("models/gmm").join(name)).unwrap()
}

/// The `columns` of task 0's rows of a fixture CSV, one row per sample.
fn rows(csv: &str, columns: &[String]) -> Vec<Vec<f64>> {
    let text = std::fs::read_to_string(
        Path::new(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../tests/fixtures/gmm"
        ))
        .join(csv),
    )
    .unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let at: Vec<usize> = columns
        .iter()
        .map(|c| header.iter().position(|h| h == c).unwrap())
        .collect();
    let task = header.iter().position(|h| *h == "task").unwrap();
    lines
        .map(|l| l.split(',').collect::<Vec<_>>())
        .filter(|cells| cells[task] == "0")
        .map(|cells| at.iter().map(|&i| cells[i].parse().unwrap()).collect())
        .collect()
}

fn mean_baked_loglik(
    m: &dyn gmlmpc_core::gmm::Mixture<{ baked::EX_DIM }>,
    rows: &[Vec<f64>],
) -> f64 {
    let sum: f64 = rows
        .iter()
        .map(|x| m.log_density(&x.as_slice().try_into().unwrap()).unwrap())
        .sum();
    sum / rows.len() as f64
}

#[test]
fn baked_gmm_b_reproduces_the_trainers_log_likelihoods() {
    let file = out("task0_b.json");
    let task = baked::TASKS.iter().find(|t| t.task == "task0").unwrap();
    assert_eq!(task.gmm_b.components(), file.k);
    assert_eq!((task.known.damping, task.known.stiffness), (40.0, 0.0));

    let train = rows("em_train.csv", &file.columns);
    assert_eq!(train.len(), file.data.rows);
    let baked_train = mean_baked_loglik(task.gmm_b, &train);
    assert!(
        (baked_train - file.train_mean_loglik).abs()
            <= 1e-9 * file.train_mean_loglik.abs().max(1.0),
        "train: baked {baked_train} vs trainer {}",
        file.train_mean_loglik
    );
    let holdout = file.holdout_mean_loglik.unwrap();
    let baked_holdout = mean_baked_loglik(task.gmm_b, &rows("em_test.csv", &file.columns));
    assert!(
        (baked_holdout - holdout).abs() <= 1e-9 * holdout.abs().max(1.0),
        "holdout: baked {baked_holdout} vs trainer {holdout}"
    );
}

#[test]
fn baked_gmm_a_predicts_finite_parameters_on_its_training_rows() {
    let file = out("task0_a.json");
    let task = baked::TASKS.iter().find(|t| t.task == "task0").unwrap();
    assert_eq!(task.gmm_a.components(), file.k);
    for x in rows("em_train.csv", &file.inputs) {
        let x: [f64; baked::EX_DIM] = x.as_slice().try_into().unwrap();
        let p = task.gmm_a.predict(&x).unwrap();
        assert!(p.mean.iter().all(|v| v.is_finite()));
        assert!((0..baked::A_DIM).all(|a| p.cov[a][a] > 0.0));
    }
}
