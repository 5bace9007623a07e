//! Every EM restart on the EM fixture, scored on the training and the held-out rows next to
//! scikit-learn's fit: the data behind the held-out check of issue 3.
//!
//! ```sh
//! # all 7 subsets, K = 2..8, every initialisation, 3 and 24 restarts
//! cargo run --release -p gmlmpc-models-gen --example em_restarts
//! # task 1's GMM_A with raw k-means only, printing every restart
//! cargo run --release -p gmlmpc-models-gen --example em_restarts -- task1_ex_a --init raw --restarts
//! ```
//!
//! For each subset and K it runs restarts `r = 0..N` of each initialisation kind needed, with
//! the trainer's seeds ([`restart_seed`]), so that `--init I --n-init n` of the trainer keeps
//! exactly the restart selected here: for `cycle`, restart `r` is kind `r mod 3`'s run `r`.
//! Per initialisation and restart count it tabulates the kept restart (best lower bound, as
//! the trainer keeps) against `train ≥ sklearn − 0.05` and `test ≥ sklearn − 0.05`, how many
//! of the restarts reach both, and which entries fail.

use clap::{Parser, ValueEnum};
use gmlmpc_models_gen::em::estep::log_likelihood;
use gmlmpc_models_gen::em::fit::{
    EmSettings, Init, KMeansMetrics, StartKind, best_index, fit_once, restart_seed,
};
use gmlmpc_models_gen::em::scaling::{log_jacobian, scaled_reg};
use gmlmpc_models_gen::em::train::prepare;
use gmlmpc_models_gen::em_fixture::{Reference, SUBSETS, spec};
use indicatif::{ProgressBar, ProgressStyle};
use rayon::prelude::*;
use serde_json::Value;
use std::path::Path;

const DIR: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../tests/fixtures/gmm/");

/// `--init`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
enum InitArg {
    /// k-means on standardised features.
    Standardised,
    /// k-means on raw features (scikit-learn's `init_params='kmeans'`).
    Raw,
    /// K random samples as means.
    Points,
    /// The trainer's default: standardised, raw, points by turns.
    Cycle,
    /// All four.
    All,
}

/// EM restarts on the EM fixture against scikit-learn.
#[derive(Parser, Debug)]
struct Args {
    /// Subsets (default: all seven).
    subsets: Vec<String>,
    /// Initialisation(s) to tabulate.
    #[arg(long, value_enum, default_value_t = InitArg::All)]
    init: InitArg,
    /// Restart counts to tabulate (comma-separated; the largest is run).
    #[arg(long, value_delimiter = ',', default_value = "3,24")]
    n_init: Vec<usize>,
    /// Smallest K.
    #[arg(long, default_value_t = 2)]
    k_min: usize,
    /// Largest K.
    #[arg(long, default_value_t = 8)]
    k_max: usize,
    /// Print every restart.
    #[arg(long)]
    restarts: bool,
}

/// One restart's scores (raw units).
#[derive(Clone, Copy, Debug)]
struct Run {
    lower_bound: f64,
    train: f64,
    test: f64,
}

/// Every run of one subset at one K: `runs[kind][r]` (`None`: not positive definite).
struct Entry {
    subset: String,
    k: usize,
    reference: Reference,
    runs: Vec<Vec<Option<Run>>>,
}

const KINDS: [StartKind; 3] = [StartKind::Standardised, StartKind::Raw, StartKind::Points];

fn kind_index(kind: StartKind) -> usize {
    KINDS.iter().position(|&k| k == kind).unwrap_or(0)
}

fn main() -> Result<(), String> {
    let args = Args::parse();
    let dir = Path::new(DIR);
    let fixture: Value = serde_json::from_str(
        &std::fs::read_to_string(dir.join("em_sklearn.json")).map_err(|e| e.to_string())?,
    )
    .map_err(|e| e.to_string())?;
    let subsets: Vec<String> = if args.subsets.is_empty() {
        SUBSETS.iter().map(|s| s.to_string()).collect()
    } else {
        args.subsets.clone()
    };
    let inits: Vec<(&str, Init)> = [
        ("standardised", Init::Standardised),
        ("raw", Init::Raw),
        ("points", Init::Points),
        ("cycle", Init::Cycle),
    ]
    .into_iter()
    .filter(|(name, _)| {
        args.init == InitArg::All || InitArg::from_str(name, true).is_ok_and(|i| i == args.init)
    })
    .collect();
    let restarts = args.n_init.iter().copied().max().unwrap_or(0);
    if restarts == 0 || args.k_min < 2 || args.k_min > args.k_max {
        return Err("need --n-init ≥ 1 and 2 ≤ --k-min ≤ --k-max".into());
    }
    let kinds: Vec<StartKind> = KINDS
        .into_iter()
        .filter(|&kind| {
            inits
                .iter()
                .any(|(_, init)| (0..restarts).any(|r| init.start(r) == kind))
        })
        .collect();
    let ks: Vec<usize> = (args.k_min..=args.k_max).collect();
    let settings = EmSettings::default();
    let bar = ProgressBar::new((subsets.len() * ks.len() * kinds.len() * restarts) as u64);
    bar.set_style(
        ProgressStyle::with_template("EM fits {bar:30} {pos}/{len} [{elapsed} / {duration}]")
            .map_err(|e| e.to_string())?,
    );
    let mut entries = Vec::new();
    for subset in &subsets {
        let prepared =
            prepare(&spec(dir, subset, ks.clone(), settings)).map_err(|e| e.to_string())?;
        let (samples, scaling) = (&prepared.samples, &prepared.scaling);
        let held_out = prepared.holdout.as_ref().ok_or("no held-out rows")?;
        let reg = scaled_reg(settings.reg_covar, settings.reg_units, scaling);
        let jacobian = log_jacobian(scaling);
        let metrics = KMeansMetrics::new(scaling);
        let jobs: Vec<(usize, StartKind, usize)> = ks
            .iter()
            .flat_map(|&k| {
                kinds
                    .iter()
                    .flat_map(move |&kind| (0..restarts).map(move |r| (k, kind, r)))
            })
            .collect();
        let mut runs: Vec<Option<Run>> = jobs
            .par_iter()
            .map(|&(k, kind, r)| {
                let seed = restart_seed(settings.seed, k, r);
                let fit = fit_once(samples, metrics.start(kind), k, &reg, &settings, seed);
                bar.inc(1);
                fit.map(|f| Run {
                    lower_bound: f.lower_bound,
                    train: f.mean_loglik - jacobian,
                    test: log_likelihood(&f.mixture, held_out) / held_out.n as f64 - jacobian,
                })
            })
            .collect();
        for &k in &ks {
            let reference =
                Reference::of(&fixture, subset, k).ok_or(format!("no {subset} K = {k} record"))?;
            let mut by_kind = vec![Vec::new(); KINDS.len()];
            for &kind in &kinds {
                by_kind[kind_index(kind)] = runs.drain(..restarts).collect();
            }
            entries.push(Entry {
                subset: subset.clone(),
                k,
                reference,
                runs: by_kind,
            });
        }
    }
    bar.finish_and_clear();
    if args.restarts {
        for e in &entries {
            let sk = e.reference;
            println!(
                "{} K = {}: scikit-learn train {:.3}, test {:.3}",
                e.subset, e.k, sk.train, sk.test
            );
            for &kind in &kinds {
                for (r, run) in e.runs[kind_index(kind)].iter().enumerate() {
                    match run {
                        Some(run) => println!(
                            "  {kind:?} {r:2}: train {:.3}, test {:.3}{}",
                            run.train,
                            run.test,
                            if sk.train_ok(run.train) && sk.test_ok(run.test) {
                                "  both"
                            } else {
                                ""
                            }
                        ),
                        None => println!("  {kind:?} {r:2}: not positive definite"),
                    }
                }
            }
        }
    }
    for (name, init) in &inits {
        for &n in &args.n_init {
            table(&entries, name, *init, n);
        }
    }
    Ok(())
}

/// The kept restart of `init` with `n` restarts at every entry, and the entries that fail.
fn table(entries: &[Entry], name: &str, init: Init, n: usize) {
    println!("\n--init {name} --n-init {n}: kept restart (best lower bound) against scikit-learn");
    println!("subset       K   sk train  ours    Δ       sk test   ours    Δ      both/{n}");
    let mut failures = Vec::new();
    for e in entries {
        let runs: Vec<Option<Run>> = (0..n)
            .map(|r| e.runs[kind_index(init.start(r))][r])
            .collect();
        let sk = e.reference;
        let both = runs
            .iter()
            .flatten()
            .filter(|r| sk.train_ok(r.train) && sk.test_ok(r.test))
            .count();
        let Some(kept) = best_index(runs.iter().map(|r| r.map(|r| r.lower_bound))) else {
            println!("{:11} {:2}  no restart positive definite", e.subset, e.k);
            failures.push(format!("{} K={} no fit", e.subset, e.k));
            continue;
        };
        let Some(run) = runs[kept] else { continue };
        let (dtrain, dtest) = (run.train - sk.train, run.test - sk.test);
        let mut bad = Vec::new();
        if !sk.train_ok(run.train) {
            bad.push(format!("train {dtrain:+.3}"));
        }
        if !sk.test_ok(run.test) {
            bad.push(format!("test {dtest:+.3}"));
        }
        println!(
            "{:11} {:2}  {:8.3} {:8.3} {:+7.3}  {:8.3} {:8.3} {:+7.3}  {both:3}  {}",
            e.subset,
            e.k,
            sk.train,
            run.train,
            dtrain,
            sk.test,
            run.test,
            dtest,
            bad.join(", ")
        );
        if !bad.is_empty() {
            failures.push(format!("{} K={} {}", e.subset, e.k, bad.join(" ")));
        }
    }
    println!(
        "--init {name} --n-init {n}: {} of {} entries meet both bounds; failing: {failures:?}",
        entries.len() - failures.len(),
        entries.len()
    );
}
