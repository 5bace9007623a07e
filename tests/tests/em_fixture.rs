//! The EM trainer (`gmlmpc-models-gen`) against scikit-learn on the EM fixture
//! (`tests/fixtures/gmm/README.md`, "EM fixture"): the K = 1 closed form exactly, the K grid
//! one-sided against sklearn's fits on every subset, and task identification by GMM_B.
//!
//! The grid (7 subsets × K = 1..8 × [`N_INIT`] restarts) is fitted once and shared by the tests.

use gmlmpc_models_gen::em::data::RowFilter;
use gmlmpc_models_gen::em::fit::EmSettings;
use gmlmpc_models_gen::em::train::{TrainSpec, Trained, train};
use gmlmpc_models_gen::em_fixture::{Reference, SUBSETS};
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

const DIR: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/fixtures/gmm/");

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
    let settings = EmSettings {
        n_init: N_INIT,
        ..EmSettings::default()
    };
    gmlmpc_models_gen::em_fixture::spec(Path::new(DIR), subset, ks, settings)
}

/// Restarts per K: 8 of each initialisation (`Init::Cycle`: standardised k-means, raw k-means,
/// random samples). More than sklearn's 3: the check asks whether this EM reaches the optima
/// sklearn's seed 0 reached, not whether two lotteries draw alike. Of the 49 (subset, K ≥ 2)
/// entries, 15 restarts leave one below the bound (task1_ex_a K = 5, −0.098), 24 none.
const N_INIT: usize = 24;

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
/// check is printed only, because no initialisation meets it everywhere while keeping the best
/// training likelihood (`examples/em_restarts.rs`, table in `docs/em-init.md`): there a fit
/// with a higher training likelihood often generalises worse. The per-task GMM_A at K ≥ 4 have
/// more parameters than their 1782 training rows, and the held-out rows are whole unseen
/// episodes; scikit-learn's own `best_known` train optima miss its default's held-out value by
/// more than 0.05 on 15 of the 49 entries (by up to 8.3 nats/sample).
#[test]
fn grid_is_at_least_sklearn_on_every_subset() {
    let (mut failures, mut beyond) = (Vec::new(), Vec::new());
    println!("subset       K  train   Δsk    Δbest   test    Δsk    Δbest  iter");
    for (subset, t) in grids() {
        let fits = fixture()["fits"][*subset].as_array().expect("fits");
        for (r, f) in t.grid.iter().zip(fits) {
            let sk = Reference::of(fixture(), subset, r.k).expect("sklearn's record");
            let test = r.holdout_mean_loglik.expect("holdout");
            let best = &f["best_known"];
            println!(
                "{subset:11} {:2} {:7.3} {:+6.3} {:+6.3}  {:7.3} {:+6.3} {:+6.3}  {:3}",
                r.k,
                r.train_mean_loglik,
                r.train_mean_loglik - sk.train,
                r.train_mean_loglik - num(&best["train_mean_loglik"]),
                test,
                test - sk.test,
                test - num(&best["test_mean_loglik"]),
                r.fit.n_iter
            );
            if r.k < 2 {
                continue;
            }
            if !sk.train_ok(r.train_mean_loglik) {
                failures.push(format!(
                    "{subset} K={} train {:+.3}",
                    r.k,
                    r.train_mean_loglik - sk.train
                ));
            }
            if !sk.test_ok(test) {
                let entry = format!("{subset} K={} test {:+.3}", r.k, test - sk.test);
                if r.k <= t.file.k {
                    failures.push(entry);
                } else {
                    beyond.push(entry);
                }
            }
        }
        let sk_bic = (1..=fits.len())
            .filter_map(|k| Reference::of(fixture(), subset, k).map(|r| (k, r.bic)))
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .map_or("-".to_owned(), |(k, _)| k.to_string());
        println!(
            "{subset}: BIC picks K = {} (sklearn's fits: K = {sk_bic})",
            t.file.k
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
