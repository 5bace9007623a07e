//! `models-gen train` end to end: a model file on good input, one error line and a non-zero
//! exit on every kind of bad input.

use gmlmpc_codegen::gmm_file::{Factorised, GmmFile, Role};
use gmlmpc_core::gmm::kernel::ConditionTerms;
use gmlmpc_models_gen::gmm_fixture::{InverseForm, regression_ref};
use std::path::PathBuf;
use std::process::Command;

/// A scratch directory per test.
fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("gmlmpc-train-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("scratch dir");
    dir
}

/// Two noisy clusters in (x, y) with an output u, plus a label column; `n` rows.
fn csv(n: usize) -> String {
    let mut s = String::from("label,x,y,u\n");
    for i in 0..n {
        let c = (i % 2) as f64;
        let e = ((i * 7919) % 101) as f64 / 101.0 - 0.5;
        let f = ((i * 104_729) % 97) as f64 / 97.0 - 0.5;
        s += &format!(
            "t{},{},{},{}\n",
            i % 3,
            5.0 * c + e,
            -3.0 * c + f + 0.3 * e,
            2.0 * c + 0.1 * f
        );
    }
    s
}

fn run(args: &[&str]) -> (bool, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_models-gen"))
        .arg("train")
        .args(args)
        .output()
        .expect("runs");
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// Runs with `data` as the training file and checks for exactly one error line containing `want`.
fn fails_with(name: &str, data: &str, extra: &[&str], want: &str) {
    let dir = scratch(name);
    let file = dir.join("data.csv");
    std::fs::write(&file, data).expect("write");
    let out = dir.join("m.json");
    let mut args = vec![
        file.to_str().expect("utf-8"),
        "--inputs",
        "x,y",
        "--task",
        "t",
        "--out",
    ];
    args.push(out.to_str().expect("utf-8"));
    args.extend(extra);
    let (ok, err) = run(&args);
    assert!(!ok, "{name}: should fail");
    assert_eq!(err.lines().count(), 1, "{name}: one line, got {err:?}");
    assert!(
        err.starts_with("error: ") && err.contains(want),
        "{name}: {err:?}"
    );
    assert!(!out.exists(), "{name}: no model written");
}

#[test]
fn trains_writes_and_reproduces() {
    let dir = scratch("ok");
    let (data, hold) = (dir.join("train.csv"), dir.join("test.csv"));
    std::fs::write(&data, csv(400)).expect("write");
    std::fs::write(&hold, csv(101)).expect("write");
    let paths = |m: &str| dir.join(m).to_str().expect("utf-8").to_owned();
    let d = data.to_str().expect("utf-8");
    let h = hold.to_str().expect("utf-8");
    let (a, b, g) = (paths("a.json"), paths("b.json"), paths("g.json"));
    let common = [
        "--inputs",
        "x,y",
        "--outputs",
        "u",
        "--task",
        "demo",
        "--k",
        "1..3",
        "-q",
    ];
    for out in [&a, &b] {
        let mut args = vec![d];
        args.extend(common);
        args.extend(["--holdout", h, "--out", out]);
        let (ok, err) = run(&args);
        assert!(ok, "{err}");
    }
    let text = std::fs::read_to_string(&a).expect("model");
    assert_eq!(
        text,
        std::fs::read_to_string(&b).expect("model"),
        "deterministic"
    );
    let m: GmmFile = serde_json::from_str(&text).expect("parses");
    assert_eq!((m.role, m.k), (Role::GmmA, 2), "two clusters");
    assert_eq!(m.columns, ["x", "y", "u"]);
    assert_eq!((m.inputs.len(), m.outputs.len()), (2, 1));
    assert!(m.holdout_mean_loglik.is_some_and(f64::is_finite));
    assert!(m.train_mean_loglik.is_finite() && m.bic.is_finite());
    assert_eq!(m.data.rows, 400);
    assert!(m.data.hash.starts_with("fnv1a64:") && m.data.hash.len() == 24);
    // GMM_B: the same call without outputs, on a filtered subset, K by held-out likelihood.
    let (ok, err) = run(&[
        d,
        "--inputs",
        "?",
        "--filter",
        "label=t1",
        "--task",
        "demo",
        "--k",
        "2",
        "--select",
        "holdout",
        "--holdout",
        h,
        "-q",
        "--out",
        &g,
    ]);
    assert!(ok, "{err}");
    let m: GmmFile =
        serde_json::from_str(&std::fs::read_to_string(&g).expect("model")).expect("parses");
    assert_eq!((m.role, m.k, m.data.rows), (Role::GmmB, 2, 133));
    assert!(m.outputs.is_empty() && m.columns == ["x", "y", "u"]);
}

#[test]
fn missing_column_is_named() {
    fails_with(
        "missing",
        &csv(50),
        &["--outputs", "v"],
        "no column named 'v' in the header",
    );
}

#[test]
fn empty_glob_is_named() {
    fails_with(
        "glob",
        &csv(50),
        &["--outputs", "z*"],
        "the pattern 'z*' matches no column",
    );
}

#[test]
fn non_numeric_cell_names_line_and_column() {
    let data = csv(50).replacen("t1,", "t1,oops", 1);
    fails_with("text", &data, &[], "line 3, column 'x': 'oops");
}

#[test]
fn non_finite_cells_are_rejected() {
    for (cell, name) in [("NaN,1", "nan"), ("1,inf", "inf"), ("-inf,2", "-inf")] {
        let data = csv(50) + "t0," + cell + ",0\n" + &csv(5)[12..];
        let (col, bad) = if cell.starts_with('1') {
            ("y", "inf")
        } else {
            ("x", cell.split(',').next().unwrap_or_default())
        };
        fails_with(
            name,
            &data,
            &[],
            &format!("line 52, column '{col}': '{bad}' is not finite"),
        );
    }
}

#[test]
fn too_few_rows_is_an_error() {
    fails_with(
        "rows",
        &csv(4),
        &["--k", "1"],
        "4 rows are too few for K = 1 over 2 columns: need at least 5",
    );
    fails_with(
        "rows-k",
        &csv(20),
        &["--k", "1..8"],
        "20 rows are too few for K = 7 over 2 columns: need at least 21",
    );
}

#[test]
fn constant_column_is_an_error() {
    let mut data = String::from("x,y\n");
    for i in 0..30 {
        data += &format!("{i},0.25\n");
    }
    fails_with("const", &data, &[], "column 'y' is constant (0.25)");
    // An input stays refused when constant outputs are kept.
    fails_with(
        "const-keep",
        &data,
        &["--constant-outputs", "keep"],
        "column 'y' is constant (0.25)",
    );
}

/// `csv(n)` with an output column `c` that is 0.75 in every row.
fn with_constant_output(n: usize) -> String {
    csv(n)
        .lines()
        .enumerate()
        .map(|(i, line)| format!("{line},{}\n", if i == 0 { "c" } else { "0.75" }))
        .collect()
}

/// A constant output is refused by default, the error naming it; with `--constant-outputs
/// keep` it is stored with offset 0.75 and scale 1 and GMR predicts exactly 0.75 anywhere.
#[test]
fn constant_output_is_refused_unless_kept() {
    let data = with_constant_output(400);
    let outputs = ["--outputs", "u,c"];
    fails_with(
        "const-out",
        &data,
        &outputs,
        "output column 'c' is constant (0.75) over the training rows; drop it or pass --constant-outputs keep",
    );
    let dir = scratch("const-out-keep");
    let (file, out) = (dir.join("data.csv"), dir.join("m.json"));
    std::fs::write(&file, &data).expect("write");
    let (ok, err) = run(&[
        file.to_str().expect("utf-8"),
        "--inputs",
        "x,y",
        "--outputs",
        "u,c",
        "--constant-outputs",
        "keep",
        "--k",
        "1..3",
        "--task",
        "t",
        "-q",
        "--out",
        out.to_str().expect("utf-8"),
    ]);
    assert!(ok, "{err}");
    let m = GmmFile::load(&out).expect("model");
    assert_eq!(m.k, 2, "two clusters");
    assert_eq!((m.scaling.offset[3], m.scaling.scale[3]), (0.75, 1.0));
    assert!(m.means.iter().all(|mu| mu[3] == 0.0));
    let Factorised::Regression(gmr) = m.factorise().expect("factorises") else {
        panic!("a gmm_a file factorises to a regression");
    };
    let inverse = InverseForm::new(&gmr).expect("inverse form");
    let r = regression_ref(&gmr, &inverse).expect("regression");
    let (k, q, p) = (m.k, 2, 2);
    let (mut point, mut whitened) = (vec![0.0; q], vec![0.0; k * q]);
    let (mut log_weights, mut weights) = (vec![0.0; k], vec![0.0; k]);
    let (mut comp_means, mut mean, mut cov) = (vec![0.0; k * p], vec![0.0; p], vec![0.0; p * p]);
    for x in [[0.0, 0.0], [5.0, -3.0], [2.5, -1.5], [-40.0, 70.0]] {
        let terms = ConditionTerms {
            point: &mut point,
            whitened: &mut whitened,
            log_weights: &mut log_weights,
            weights: &mut weights,
            comp_means: &mut comp_means,
        };
        r.condition(&x, terms, &mut mean, Some(&mut cov))
            .expect("conditions");
        assert_eq!(mean[1], 0.75, "at {x:?}");
        assert!(mean[0].is_finite());
    }
}

#[test]
fn bad_settings_are_one_line() {
    fails_with("k", &csv(50), &["--k", "3..1"], "--k '3..1'");
    fails_with(
        "sel",
        &csv(50),
        &["--select", "holdout"],
        "--select holdout needs --holdout",
    );
    fails_with(
        "reg",
        &csv(50),
        &["--reg-covar=-1"],
        "--reg-covar -1 must be finite",
    );
    fails_with(
        "dup",
        &csv(50),
        &["--outputs", "y"],
        "column 'y' is selected more than once",
    );
    fails_with(
        "nofile",
        &csv(50),
        &["--holdout", "/nonexistent/h.csv"],
        "/nonexistent/h.csv: cannot read",
    );
    fails_with("empty", "x,y\n", &[], "no data rows");
    fails_with("ragged", "x,y\n1,2\n3\n", &[], "malformed CSV");
}
