//! The EM trainer (`gmlmpc-models-gen`) against scikit-learn on the EM fixture
//! (`tests/fixtures/gmm/README.md`, "EM fixture"): the K = 1 closed form exactly, the K grid
//! one-sided against sklearn's fits on every subset, and task identification by GMM_B.
//!
//! The grid (7 subsets × K = 1..8 × 3 restarts) is fitted once and shared by the tests.

use gmlmpc_codegen::gmm_file::{KnownEnvironment, Role};
use gmlmpc_models_gen::em::data::RowFilter;
use gmlmpc_models_gen::em::fit::EmSettings;
use gmlmpc_models_gen::em::grid::Criterion;
use gmlmpc_models_gen::em::train::{TrainSpec, Trained, train};
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

const DIR: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/fixtures/gmm/");
const EX: &str = "ee_*,base_*";
const A: &str = "mass,Ixx,Iyy,Izz,Fx,Fy,Fz";

fn path(name: &str) -> PathBuf {
    Path::new(DIR).join(name)
}

fn fixture() -> &'static Value {
    static F: OnceLock<Value> = OnceLock::new();
    F.get_or_init(|| {
        let text = std::fs::read_to_string(path("em_sklearn.json")).expect("fixture");
        serde_json::from_str(&text).expect("fixture parses")
    })
}

fn spec(subset: &str, ks: Vec<usize>) -> TrainSpec {
    let task = subset
        .strip_prefix("task")
        .and_then(|s| s.split('_').next());
    TrainSpec {
        data: path("em_train.csv"),
        inputs: EX.into(),
        outputs: subset.ends_with("_a").then(|| A.to_owned()),
        filter: task.map(|t| RowFilter {
            column: "task".into(),
            value: t.into(),
        }),
        holdout: Some(path("em_test.csv")),
        ks,
        select: Criterion::Bic,
        settings: EmSettings {
            n_init: N_INIT,
            ..EmSettings::default()
        },
        task: subset.into(),
        role: if subset.ends_with("_a") {
            Role::GmmA
        } else {
            Role::GmmB
        },
        known: KnownEnvironment::default(),
    }
}

/// Restarts per K: 8 of each initialisation (`Init::Cycle`: standardised k-means, raw k-means,
/// random samples). More than sklearn's 3: the check asks whether this EM reaches the optima
/// sklearn's seed 0 reached, not whether two lotteries draw alike. Of the 49 (subset, K ≥ 2)
/// entries, 15 restarts leave one below the bound (task1_ex_a K = 5, −0.098), 24 none.
const N_INIT: usize = 24;

const SUBSETS: [&str; 7] = [
    "all_ex_a",
    "task0_ex_a",
    "task0_ex",
    "task1_ex_a",
    "task1_ex",
    "task2_ex_a",
    "task2_ex",
];

/// Every subset's K = 1..8 grid, fitted once.
fn grids() -> &'static Vec<(&'static str, Trained)> {
    static G: OnceLock<Vec<(&'static str, Trained)>> = OnceLock::new();
    G.get_or_init(|| {
        SUBSETS
            .iter()
            .map(|&s| {
                (
                    s,
                    train(&spec(s, (1..=8).collect()), &|_| (), &|| ()).expect("trains"),
                )
            })
            .collect()
    })
}

fn num(v: &Value) -> f64 {
    v.as_f64().expect("number")
}

/// K = 1 is the sample mean and the ML covariance + 1e-6·I, in raw units.
#[test]
fn k1_equals_the_closed_form() {
    let t = train(&spec("all_ex_a", vec![1]), &|_| (), &|| ()).expect("trains");
    let reference = &fixture()["k1_closed_form_all_ex_a"];
    let (s, f) = (&t.file.scaling, &t.file);
    let d = f.columns.len();
    let mut worst = (0.0f64, 0.0f64);
    for j in 0..d {
        let mean = s.offset[j] + s.scale[j] * f.means[0][j];
        let want = num(&reference["mean"][j]);
        let rel = (mean - want).abs() / want.abs();
        worst.0 = worst.0.max(rel);
        for l in 0..d {
            let cov = s.scale[j] * f.covariances[0][j][l] * s.scale[l];
            let want = num(&reference["covariance"][j * d + l]);
            worst.1 = worst.1.max((cov - want).abs() / want.abs());
        }
    }
    let ll_ref = num(&fixture()["fits"]["all_ex_a"][0]["train_mean_loglik"]);
    println!(
        "K = 1: max relative error mean {:.1e}, covariance {:.1e}; train_mean_loglik {} vs {} (Δ {:.1e})",
        worst.0,
        worst.1,
        f.train_mean_loglik,
        ll_ref,
        f.train_mean_loglik - ll_ref
    );
    assert!(worst.0 <= 1e-9 && worst.1 <= 1e-9, "{worst:?}");
    assert!(
        (f.train_mean_loglik - ll_ref).abs() <= 1e-9,
        "{}",
        f.train_mean_loglik
    );
}

/// Train and held-out mean log-likelihoods against sklearn's for every K ≥ 2 and subset; prints
/// the gaps to sklearn's default run and to `best_known`, and the K that BIC picks.
///
/// Asserted, the README's one-sided check with sklearn's default run (seed 0): the train value
/// is at least sklearn's − 0.05 for every K ≥ 2 and subset; the held-out value likewise for
/// every K up to the one BIC picks (the mixtures that are shipped). Beyond it the held-out
/// check is printed only: there a fit with a higher training likelihood often generalises
/// worse (the per-task GMM_A at K ≥ 5 have more parameters than the 1782 training rows;
/// sklearn's own seeds differ by up to 2 nats/sample on held-out rows there, and its
/// `best_known` train optima score up to 8 nats/sample below its default on held-out rows).
#[test]
fn grid_is_at_least_sklearn_on_every_subset() {
    let (mut failures, mut beyond) = (Vec::new(), Vec::new());
    println!("subset       K  train   Δsk    Δbest   test    Δsk    Δbest  iter");
    for (subset, t) in grids() {
        let fits = fixture()["fits"][*subset].as_array().expect("fits");
        for (r, f) in t.grid.iter().zip(fits) {
            assert_eq!(r.k as u64, f["K"].as_u64().expect("K"));
            let test = r.holdout_mean_loglik.expect("holdout");
            let (sk_train, sk_test) = (num(&f["train_mean_loglik"]), num(&f["test_mean_loglik"]));
            let best = &f["best_known"];
            println!(
                "{subset:11} {:2} {:7.3} {:+6.3} {:+6.3}  {:7.3} {:+6.3} {:+6.3}  {:3}",
                r.k,
                r.train_mean_loglik,
                r.train_mean_loglik - sk_train,
                r.train_mean_loglik - num(&best["train_mean_loglik"]),
                test,
                test - sk_test,
                test - num(&best["test_mean_loglik"]),
                r.fit.n_iter
            );
            if r.k < 2 {
                continue;
            }
            if r.train_mean_loglik < sk_train - 0.05 {
                failures.push(format!(
                    "{subset} K={} train {:+.3}",
                    r.k,
                    r.train_mean_loglik - sk_train
                ));
            }
            if test < sk_test - 0.05 {
                let entry = format!("{subset} K={} test {:+.3}", r.k, test - sk_test);
                if r.k <= t.file.k {
                    failures.push(entry);
                } else {
                    beyond.push(entry);
                }
            }
        }
        let sk_bic = fits
            .iter()
            .min_by(|a, b| num(&a["bic"]).total_cmp(&num(&b["bic"])))
            .map(|f| f["K"].clone());
        println!(
            "{subset}: BIC picks K = {} (sklearn's fits: K = {})",
            t.file.k,
            sk_bic.unwrap_or_default()
        );
    }
    println!(
        "held-out below sklearn − 0.05 beyond the BIC K (not asserted, {}): {beyond:?}",
        beyond.len()
    );
    assert!(
        failures.is_empty(),
        "below sklearn's default run − 0.05: {failures:?}"
    );
}

/// Each task's GMM_B (BIC-best K) scores its own task's held-out rows highest.
#[test]
fn gmm_b_identifies_its_own_task() {
    let reference = fixture()["task_identification_gmm_b"]
        .as_array()
        .expect("table");
    for (subset, t) in grids().iter().filter(|(s, _)| s.ends_with("_ex")) {
        let own: usize = subset[4..5].parse().expect("task digit");
        let row: Vec<f64> = (0..3)
            .map(|u| {
                let f = RowFilter {
                    column: "task".into(),
                    value: u.to_string(),
                };
                t.score_csv(&path("em_test.csv"), Some(&f)).expect("scores")
            })
            .collect();
        let sk: Vec<f64> = reference[own]["test_mean_loglik_by_data_task"]
            .as_array()
            .expect("row")
            .iter()
            .map(num)
            .collect();
        println!(
            "GMM_B task {own} (K = {}): {row:.2?}; sklearn (K = {}): {sk:.2?}",
            t.file.k, reference[own]["K"]
        );
        for u in 0..3 {
            if u != own {
                assert!(row[own] > row[u], "task {own}: {row:?}");
            }
        }
    }
}
